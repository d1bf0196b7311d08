//! NSGA-II parameters with their published defaults, validated once.

use crate::error::{DesignError, Result, check};
use rover_physics::error::Range;
use serde::{Deserialize, Serialize};

/// Every parameter of [`Nsga2`](super::Nsga2). The defaults are those of pymoo 0.6's
/// `NSGA2()` (Deb et al. 2002; SBX η = 15, p = 0.9; PM η = 20, p = 1/n) with pop 100 and
/// 250 generations; [`Nsga2Params::seed_paper`] gives the settings of Kim & Yu (2020) §4.3.3.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Nsga2Params {
    /// Population size N (even, ≥ 4). Default 100 (pymoo).
    pub pop_size: usize,
    /// Number of generations, the initial population counting as generation 1, so a run
    /// makes `pop_size × n_gen` evaluations. Default 250.
    pub n_gen: usize,
    /// Probability that a mating pair is crossed by SBX; an uncrossed pair yields copies of
    /// both parents. Default 0.9 (Deb et al. 2002; pymoo `SBX(prob=0.9)`).
    pub sbx_prob: f64,
    /// SBX distribution index η_c ≥ 0. Default 15 (pymoo).
    pub sbx_eta: f64,
    /// Probability that a variable of a crossed pair is crossed. Default 0.5 (pymoo
    /// `prob_var`, nsga2r.c).
    pub sbx_prob_var: f64,
    /// Probability that the two children's values of a crossed variable are swapped.
    /// Default 0.5 (pymoo `prob_bin`, nsga2r.c).
    pub sbx_prob_swap: f64,
    /// Polynomial-mutation distribution index η_m ≥ 0. Default 20 (pymoo).
    pub pm_eta: f64,
    /// Polynomial-mutation probability per variable; `None` means 1/n. Default 1/n.
    pub pm_prob_var: Option<f64>,
    /// Drop offspring that duplicate another offspring or a population member. Default on.
    pub eliminate_duplicates: bool,
    /// Euclidean distance in x at or below which two points are duplicates. Default 1e-16
    /// (pymoo `DefaultDuplicateElimination`).
    pub duplicate_eps: f64,
    /// Most mating rounds per generation while duplicates are being replaced. Default 100
    /// (pymoo `n_max_iterations`).
    pub max_mating_rounds: usize,
}

impl Default for Nsga2Params {
    fn default() -> Self {
        Self {
            pop_size: 100,
            n_gen: 250,
            sbx_prob: 0.9,
            sbx_eta: 15.0,
            sbx_prob_var: 0.5,
            sbx_prob_swap: 0.5,
            pm_eta: 20.0,
            pm_prob_var: None,
            eliminate_duplicates: true,
            duplicate_eps: 1e-16,
            max_mating_rounds: 100,
        }
    }
}

/// Names of the parameter presets, for [`Nsga2Params::preset`].
pub const PRESET_NAMES: [&str; 2] = ["pymoo", "seed"];

impl Nsga2Params {
    /// pymoo 0.6 defaults: pop 100, 250 generations, SBX p 0.9 η 15, PM η 20 p 1/n.
    pub fn pymoo() -> Self {
        Self::default()
    }

    /// The seed paper's settings (Kim & Yu, Energies 2020, 13, 6652, §4.3.3): population 50,
    /// 10 generations, SBX probability 0.9 with η 25, mutation probability 0.04 per variable
    /// with η 25.
    pub fn seed_paper() -> Self {
        Self {
            pop_size: 50,
            n_gen: 10,
            sbx_prob: 0.9,
            sbx_eta: 25.0,
            pm_eta: 25.0,
            pm_prob_var: Some(0.04),
            ..Self::default()
        }
    }

    /// A preset by name (`pymoo`, `seed`).
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "pymoo" | "default" => Some(Self::pymoo()),
            "seed" => Some(Self::seed_paper()),
            _ => None,
        }
    }

    /// The mutation probability per variable for `n_var` variables.
    pub fn pm_prob_var_for(&self, n_var: usize) -> f64 {
        self.pm_prob_var.unwrap_or(1.0 / n_var.max(1) as f64)
    }

    /// Check every parameter; the message names the parameter, its value and the valid range.
    pub fn validate(&self) -> Result<()> {
        if self.pop_size < 4 {
            return Err(DesignError::OutOfRange {
                field: "pop_size".into(),
                value: self.pop_size as f64,
                range: Range::Closed(4.0, f64::INFINITY),
            });
        }
        if self.pop_size % 2 != 0 {
            return Err(DesignError::Inconsistent {
                field: "pop_size".into(),
                reason: format!(
                    "pop_size = {} must be even: the tournament pairs the winners for SBX, two children per pair",
                    self.pop_size
                ),
            });
        }
        if self.n_gen < 1 {
            return Err(DesignError::OutOfRange {
                field: "n_gen".into(),
                value: self.n_gen as f64,
                range: Range::Closed(1.0, f64::INFINITY),
            });
        }
        use rover_physics::limits::{MAX_EVALUATIONS, MAX_GENERATIONS, MAX_POP_SIZE, within_budget};
        if self.pop_size > MAX_POP_SIZE {
            return Err(DesignError::OutOfRange {
                field: "pop_size".into(),
                value: self.pop_size as f64,
                range: Range::Closed(4.0, MAX_POP_SIZE as f64),
            });
        }
        if self.n_gen > MAX_GENERATIONS {
            return Err(DesignError::OutOfRange {
                field: "n_gen".into(),
                value: self.n_gen as f64,
                range: Range::Closed(1.0, MAX_GENERATIONS as f64),
            });
        }
        within_budget(
            "pop_size, n_gen",
            "evaluations pop_size × n_gen",
            self.pop_size as f64 * self.n_gen as f64,
            MAX_EVALUATIONS,
        )?;
        let unit = Range::Closed(0.0, 1.0);
        check("sbx_prob", self.sbx_prob, unit)?;
        check("sbx_prob_var", self.sbx_prob_var, unit)?;
        check("sbx_prob_swap", self.sbx_prob_swap, unit)?;
        if let Some(p) = self.pm_prob_var {
            check("pm_prob_var", p, unit)?;
        }
        let eta = Range::ClosedOpen(0.0, 1e4);
        check("sbx_eta", self.sbx_eta, eta)?;
        check("pm_eta", self.pm_eta, eta)?;
        check(
            "duplicate_eps",
            self.duplicate_eps,
            Range::ClosedOpen(0.0, f64::INFINITY),
        )?;
        if self.max_mating_rounds < 1 {
            return Err(DesignError::OutOfRange {
                field: "max_mating_rounds".into(),
                value: self.max_mating_rounds as f64,
                range: Range::Closed(1.0, f64::INFINITY),
            });
        }
        Ok(())
    }

    /// Whether `other` has the same operators (everything but `n_gen`).
    pub fn same_operators(&self, other: &Self) -> bool {
        let mut a = self.clone();
        a.n_gen = other.n_gen;
        a == *other
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_match_pymoo() {
        let p = Nsga2Params::default();
        p.validate().unwrap();
        assert_eq!((p.pop_size, p.sbx_prob, p.sbx_eta, p.pm_eta), (100, 0.9, 15.0, 20.0));
        assert_eq!(p.pm_prob_var_for(30), 1.0 / 30.0);
        Nsga2Params::seed_paper().validate().unwrap();
        assert_eq!(Nsga2Params::seed_paper().pm_prob_var_for(2), 0.04);
    }

    #[test]
    fn bad_parameters_are_named() {
        let bad = |f: fn(&mut Nsga2Params)| {
            let mut p = Nsga2Params::default();
            f(&mut p);
            p.validate().unwrap_err().to_string()
        };
        assert!(bad(|p| p.pop_size = 2).contains("pop_size = 2"));
        assert!(bad(|p| p.pop_size = 51).contains("must be even"));
        assert!(bad(|p| p.sbx_prob = 1.5).contains("sbx_prob = 1.5"));
        assert!(bad(|p| p.sbx_prob_var = -0.1).contains("[0, 1]"));
        assert!(bad(|p| p.pm_prob_var = Some(2.0)).contains("pm_prob_var"));
        assert!(bad(|p| p.sbx_eta = -1.0).contains("sbx_eta = -1"));
        assert!(bad(|p| p.pm_eta = f64::NAN).contains("pm_eta"));
        assert!(bad(|p| p.n_gen = 0).contains("n_gen"));
    }
}
