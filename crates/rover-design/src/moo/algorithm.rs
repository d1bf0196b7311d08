//! The NSGA-II loop (Deb et al. 2002) with the operators of pymoo 0.6: see `docs/nsga2.md`.

use super::checkpoint::float;
use super::operators::{Competitor, SbxSettings, polynomial_mutation, sbx, tournament, tournament_pairs};
use super::params::Nsga2Params;
use super::problem::{Evaluation, Problem, validate_problem};
use super::rng::{Op, Streams};
use super::survival::rank_and_crowding;
use crate::error::{DesignError, Result};
use rand::RngExt;
use rover_physics::error::short_num;
use serde::{Deserialize, Serialize};

/// One member of the population.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Individual {
    /// Variables (length n), within the bounds.
    #[serde(with = "float::vec")]
    pub x: Vec<f64>,
    /// Objectives (length m), minimised.
    #[serde(with = "float::vec")]
    pub f: Vec<f64>,
    /// Constraints (length k), feasible when ≤ 0.
    #[serde(with = "float::vec")]
    pub g: Vec<f64>,
    /// Constraint violation CV = Σ max(0, gj); +∞ when an objective or a constraint is NaN.
    #[serde(with = "float")]
    pub cv: f64,
    /// Front index after the last survival (0 = non-dominated); `None` when infeasible.
    pub rank: Option<usize>,
    /// Crowding distance after the last survival (0 when infeasible).
    #[serde(with = "float")]
    pub crowding: f64,
}

impl Individual {
    /// Whether CV ≤ 0.
    pub fn is_feasible(&self) -> bool {
        self.cv <= 0.0
    }
}

/// The whole state of a run after a generation: enough to continue it bit-identically.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nsga2State {
    /// Problem name.
    pub problem: String,
    /// Number of variables.
    pub n_var: usize,
    /// Number of objectives.
    pub n_obj: usize,
    /// Number of constraints.
    pub n_constr: usize,
    /// The parameters of the run.
    pub params: Nsga2Params,
    /// The seed of the run.
    pub seed: u64,
    /// Generations done; the initial population is generation 1.
    pub generation: usize,
    /// Evaluations made so far.
    pub n_eval: usize,
    /// The population, after survival.
    pub population: Vec<Individual>,
    /// Whether a non-finite evaluation has already been reported.
    #[serde(default)]
    pub nan_warned: bool,
}

impl Nsga2State {
    /// Whether two states are equal bit for bit (NaN included), the warning flag aside.
    pub fn bit_eq(&self, other: &Self) -> bool {
        let same =
            |a: &[f64], b: &[f64]| a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        self.problem == other.problem
            && self.params == other.params
            && self.seed == other.seed
            && self.generation == other.generation
            && self.n_eval == other.n_eval
            && self.population.len() == other.population.len()
            && self.population.iter().zip(&other.population).all(|(a, b)| {
                same(&a.x, &b.x)
                    && same(&a.f, &b.f)
                    && same(&a.g, &b.g)
                    && a.cv.to_bits() == b.cv.to_bits()
                    && a.rank == b.rank
                    && a.crowding.to_bits() == b.crowding.to_bits()
            })
    }

    /// The feasible members of rank 0: the run's approximation of the Pareto front.
    pub fn front(&self) -> Vec<&Individual> {
        self.population.iter().filter(|i| i.rank == Some(0)).collect()
    }

    /// The objective vectors of the feasible members, in population order: what a quality
    /// indicator scores.
    pub fn feasible_objectives(&self) -> Vec<Vec<f64>> {
        self.population
            .iter()
            .filter(|m| m.is_feasible())
            .map(|m| m.f.clone())
            .collect()
    }
}

/// What an observer tells the loop after a generation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Control {
    /// Go on.
    Continue,
    /// Stop after this generation; the state returned is this one.
    Stop,
}

/// A per-generation callback, for progress bars, logs and checkpoints. It is called after the
/// initial population (generation 1) and after every generation.
pub trait Observer {
    /// Called with the state after a generation.
    fn observe(&mut self, state: &Nsga2State) -> Control;
}

impl<F: FnMut(&Nsga2State) -> Control> Observer for F {
    fn observe(&mut self, state: &Nsga2State) -> Control {
        self(state)
    }
}

/// An observer that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    fn observe(&mut self, _: &Nsga2State) -> Control {
        Control::Continue
    }
}

/// NSGA-II with validated parameters.
#[derive(Debug, Clone)]
pub struct Nsga2 {
    params: Nsga2Params,
}

impl Nsga2 {
    /// Validate the parameters.
    pub fn new(params: Nsga2Params) -> Result<Self> {
        params.validate()?;
        Ok(Self { params })
    }

    /// The parameters.
    pub fn params(&self) -> &Nsga2Params {
        &self.params
    }

    /// Run from scratch with `seed` until `n_gen` generations are done or the observer stops.
    pub fn run<P: Problem + ?Sized>(&self, problem: &P, seed: u64, observer: &mut dyn Observer) -> Result<Nsga2State> {
        let state = self.initialize(problem, seed)?;
        if observer.observe(&state) == Control::Stop {
            return Ok(state);
        }
        self.resume(problem, state, observer)
    }

    /// Continue `state` (from a checkpoint) until `n_gen` generations are done or the
    /// observer stops. The operators of `state.params` must equal this optimizer's; only
    /// `n_gen` may differ.
    pub fn resume<P: Problem + ?Sized>(
        &self,
        problem: &P,
        mut state: Nsga2State,
        observer: &mut dyn Observer,
    ) -> Result<Nsga2State> {
        self.check_state(problem, &state)?;
        state.params.n_gen = self.params.n_gen;
        while state.generation < self.params.n_gen {
            self.next_generation(problem, &mut state)?;
            if observer.observe(&state) == Control::Stop {
                break;
            }
        }
        Ok(state)
    }

    /// Generation 1: a uniform sample of the box, evaluated, then one survival so that every
    /// member has a rank and a crowding distance.
    pub fn initialize<P: Problem + ?Sized>(&self, problem: &P, seed: u64) -> Result<Nsga2State> {
        let xs = self.initial_points(problem, seed)?;
        let evals = problem.evaluate_batch(&xs);
        self.start(problem, seed, xs, evals)
    }

    /// Ask for generation 1: the uniform sample of the box that [`initialize`](Self::initialize)
    /// evaluates, to be evaluated elsewhere and handed to [`start`](Self::start).
    pub fn initial_points<P: Problem + ?Sized>(&self, problem: &P, seed: u64) -> Result<Vec<Vec<f64>>> {
        validate_problem(problem)?;
        let streams = Streams::new(seed);
        let (xl, xu) = (problem.lower(), problem.upper());
        Ok((0..self.params.pop_size)
            .map(|i| {
                let mut r = streams.stream(1, 0, Op::Init, i);
                xl.iter()
                    .zip(xu)
                    .map(|(&l, &u)| l + r.random::<f64>() * (u - l))
                    .collect()
            })
            .collect())
    }

    /// Tell generation 1: the points of [`initial_points`](Self::initial_points) with their
    /// evaluations, in the same order. The state equals [`initialize`](Self::initialize)'s
    /// bit for bit when the evaluations are the problem's.
    pub fn start<P: Problem + ?Sized>(
        &self,
        problem: &P,
        seed: u64,
        xs: Vec<Vec<f64>>,
        evals: Vec<Evaluation>,
    ) -> Result<Nsga2State> {
        validate_problem(problem)?;
        let streams = Streams::new(seed);
        let mut state = Nsga2State {
            problem: problem.name().to_string(),
            n_var: problem.n_var(),
            n_obj: problem.n_obj(),
            n_constr: problem.n_constr(),
            params: self.params.clone(),
            seed,
            generation: 1,
            n_eval: 0,
            population: Vec::new(),
            nan_warned: false,
        };
        let pop = individuals(problem, xs, evals, &mut state)?;
        state.population = survive(pop, self.params.pop_size, &mut streams.stream(1, 0, Op::Survival, 0));
        Ok(state)
    }

    /// One generation: pop_size offspring by tournament, SBX and polynomial mutation (with
    /// duplicate elimination), evaluated, merged with the parents and truncated by survival.
    pub fn next_generation<P: Problem + ?Sized>(&self, problem: &P, state: &mut Nsga2State) -> Result<()> {
        let off = self.offspring(problem, state);
        let evals = problem.evaluate_batch(&off);
        self.advance(problem, state, off, evals)
    }

    /// Ask for the next generation: the offspring of `state` that
    /// [`next_generation`](Self::next_generation) evaluates, to be evaluated elsewhere and
    /// handed to [`advance`](Self::advance).
    pub fn offspring<P: Problem + ?Sized>(&self, problem: &P, state: &Nsga2State) -> Vec<Vec<f64>> {
        let gen_no = state.generation + 1;
        let p = &self.params;
        let streams = Streams::new(state.seed);
        let (xl, xu) = (problem.lower(), problem.upper());
        let n = p.pop_size;
        let pop = &state.population;
        let sbx_s = SbxSettings {
            prob: p.sbx_prob,
            eta: p.sbx_eta,
            prob_var: p.sbx_prob_var,
            prob_swap: p.sbx_prob_swap,
        };
        let pm_prob = p.pm_prob_var_for(problem.n_var());
        let eps2 = p.duplicate_eps * p.duplicate_eps;
        let rounds = if p.eliminate_duplicates { p.max_mating_rounds } else { 1 };
        let mut off: Vec<Vec<f64>> = Vec::with_capacity(n);
        for round in 0..rounds {
            let remaining = n - off.len();
            let n_pairs = remaining.div_ceil(2);
            let mut sel = streams.stream(gen_no, round, Op::Select, 0);
            let comp = |i: usize| Competitor {
                f: &pop[i].f,
                cv: pop[i].cv,
                crowding: pop[i].crowding,
            };
            let winners: Vec<usize> = tournament_pairs(pop.len(), 2 * n_pairs, &mut sel)
                .into_iter()
                .map(|(a, b)| if tournament(comp(a), comp(b), &mut sel) { a } else { b })
                .collect();
            let mut children = Vec::with_capacity(2 * n_pairs);
            for j in 0..n_pairs {
                let (a, b) = (&pop[winners[2 * j]].x, &pop[winners[2 * j + 1]].x);
                let (c1, c2) = sbx(
                    a,
                    b,
                    xl,
                    xu,
                    sbx_s,
                    &mut streams.stream(gen_no, round, Op::Crossover, j),
                );
                children.push(c1);
                children.push(c2);
            }
            for (c, child) in children.iter_mut().enumerate() {
                let mut r = streams.stream(gen_no, round, Op::Mutation, c);
                polynomial_mutation(child, xl, xu, p.pm_eta, pm_prob, &mut r);
            }
            for child in children {
                if off.len() == n {
                    break;
                }
                if p.eliminate_duplicates
                    && (pop.iter().any(|m| is_duplicate(&m.x, &child, eps2))
                        || off.iter().any(|o| is_duplicate(o, &child, eps2)))
                {
                    continue;
                }
                off.push(child);
            }
            if off.len() == n {
                break;
            }
        }
        if off.len() < n {
            tracing::debug!(
                generation = gen_no,
                offspring = off.len(),
                "duplicate elimination left fewer offspring than pop_size after {rounds} mating rounds"
            );
        }
        off
    }

    /// Tell the next generation: the points of [`offspring`](Self::offspring) with their
    /// evaluations, in the same order; merges them with the parents and truncates by
    /// survival. The state equals [`next_generation`](Self::next_generation)'s bit for bit
    /// when the evaluations are the problem's.
    pub fn advance<P: Problem + ?Sized>(
        &self,
        problem: &P,
        state: &mut Nsga2State,
        off: Vec<Vec<f64>>,
        evals: Vec<Evaluation>,
    ) -> Result<()> {
        let gen_no = state.generation + 1;
        let streams = Streams::new(state.seed);
        let mut merged = std::mem::take(&mut state.population);
        merged.extend(individuals(problem, off, evals, state)?);
        state.population = survive(
            merged,
            self.params.pop_size,
            &mut streams.stream(gen_no, 0, Op::Survival, 0),
        );
        state.generation = gen_no;
        Ok(())
    }

    /// Whether `s` may be continued on `problem` by this optimizer (as
    /// [`resume`](Self::resume) checks it): the problem's name and shape, the operators (all
    /// but `n_gen`), the population's size and every member inside the bounds with a valid
    /// rank, CV and crowding distance.
    pub fn check_state<P: Problem + ?Sized>(&self, problem: &P, s: &Nsga2State) -> Result<()> {
        let bad = |reason: String| {
            Err(DesignError::Inconsistent {
                field: "checkpoint".into(),
                reason,
            })
        };
        if s.problem != problem.name()
            || s.n_var != problem.n_var()
            || s.n_obj != problem.n_obj()
            || s.n_constr != problem.n_constr()
        {
            return bad(format!(
                "state is of problem '{}' ({} variables, {} objectives, {} constraints), not '{}' ({}, {}, {})",
                s.problem,
                s.n_var,
                s.n_obj,
                s.n_constr,
                problem.name(),
                problem.n_var(),
                problem.n_obj(),
                problem.n_constr()
            ));
        }
        if !self.params.same_operators(&s.params) {
            return bad(format!(
                "state was made with other operator parameters ({:?}) than these ({:?}); only n_gen may change",
                s.params, self.params
            ));
        }
        if s.population.len() != self.params.pop_size || s.generation < 1 {
            return bad(format!(
                "state has {} members at generation {}; expected {} members at generation ≥ 1",
                s.population.len(),
                s.generation,
                self.params.pop_size
            ));
        }
        let (xl, xu) = (problem.lower(), problem.upper());
        let n = s.population.len();
        for (i, m) in s.population.iter().enumerate() {
            if m.x.len() != s.n_var || m.f.len() != s.n_obj || m.g.len() != s.n_constr {
                return bad(format!("member {i} has vectors of the wrong length"));
            }
            // A state the loop wrote has every variable in the box, a rank below the
            // population size and a non-negative CV and crowding distance; anything else
            // was edited or damaged.
            for (j, &x) in m.x.iter().enumerate() {
                if !(x >= xl[j] && x <= xu[j]) {
                    return bad(format!(
                        "member {i}: x{} = {} lies outside the bounds [{}, {}]",
                        j + 1,
                        short_num(x),
                        short_num(xl[j]),
                        short_num(xu[j])
                    ));
                }
            }
            if let Some(r) = m.rank
                && r >= n
            {
                return bad(format!(
                    "member {i}: rank {r} is out of range: valid range is [0, {}]",
                    n - 1
                ));
            }
            if m.cv.is_nan() || m.cv < 0.0 || m.crowding.is_nan() || m.crowding < 0.0 {
                return bad(format!(
                    "member {i}: cv = {} and crowding = {} must be ≥ 0",
                    short_num(m.cv),
                    short_num(m.crowding)
                ));
            }
        }
        if s.n_eval < n || s.generation > rover_physics::limits::MAX_GENERATIONS {
            return bad(format!(
                "{} evaluations at generation {}: not a state this loop writes",
                s.n_eval, s.generation
            ));
        }
        Ok(())
    }
}

/// Euclidean distance ≤ eps, leaving early once it is exceeded.
#[inline]
fn is_duplicate(a: &[f64], b: &[f64], eps2: f64) -> bool {
    let d0 = a[0] - b[0];
    if d0 * d0 > eps2 {
        return false;
    }
    let mut s = 0.0;
    for (x, y) in a.iter().zip(b) {
        s += (x - y) * (x - y);
        if s > eps2 {
            return false;
        }
    }
    true
}

/// The members of an evaluated batch: CV computed, non-finite results marked infeasible
/// (warned once).
fn individuals<P: Problem + ?Sized>(
    problem: &P,
    xs: Vec<Vec<f64>>,
    evals: Vec<Evaluation>,
    state: &mut Nsga2State,
) -> Result<Vec<Individual>> {
    if evals.len() != xs.len() {
        return Err(DesignError::Inconsistent {
            field: "evaluate_batch".into(),
            reason: format!(
                "problem '{}' returned {} results for {} points",
                problem.name(),
                evals.len(),
                xs.len()
            ),
        });
    }
    state.n_eval += xs.len();
    let (m, k) = (problem.n_obj(), problem.n_constr());
    let mut out = Vec::with_capacity(xs.len());
    for (x, e) in xs.into_iter().zip(evals) {
        if e.f.len() != m || e.g.len() != k {
            return Err(DesignError::Inconsistent {
                field: "evaluate".into(),
                reason: format!(
                    "problem '{}' gave {} objectives and {} constraints, expected {m} and {k}",
                    problem.name(),
                    e.f.len(),
                    e.g.len()
                ),
            });
        }
        let broken = e.f.iter().any(|v| !v.is_finite()) || e.g.iter().any(|v| v.is_nan());
        let cv = if broken {
            if !state.nan_warned {
                state.nan_warned = true;
                tracing::warn!(
                    "problem '{}': evaluation at x = {:?} gave f = {:?}, g = {:?}; points with a NaN or infinite \
                     objective or a NaN constraint are treated as infeasible (reported once per run)",
                    problem.name(),
                    x,
                    e.f,
                    e.g
                );
            }
            f64::INFINITY
        } else {
            e.g.iter().map(|&g| g.max(0.0)).sum()
        };
        out.push(Individual {
            x,
            f: e.f,
            g: e.g,
            cv,
            rank: None,
            crowding: 0.0,
        });
    }
    Ok(out)
}

/// Rank-and-crowding survival of `cand` down to `n` members.
fn survive<R: RngExt + ?Sized>(cand: Vec<Individual>, n: usize, rng: &mut R) -> Vec<Individual> {
    let f: Vec<&[f64]> = cand.iter().map(|c| &c.f[..]).collect();
    let cv: Vec<f64> = cand.iter().map(|c| c.cv).collect();
    let keep = rank_and_crowding(&f, &cv, n.min(cand.len()), rng);
    let mut slots: Vec<Option<Individual>> = cand.into_iter().map(Some).collect();
    keep.into_iter()
        .map(|s| {
            let mut ind = slots[s.index].take().expect("each survivor once");
            ind.rank = s.rank;
            ind.crowding = s.crowding;
            ind
        })
        .collect()
}
