//! Sensitivity of the drawbar pull and the power consumed to the wheel's geometry
//! (seed §4.2, Fig. 10; docs/model.md §5): one-at-a-time sweeps and local rates of change, as the
//! seed does, plus Morris elementary effects (Morris 1991; μ* of Campolongo et al. 2007).
//!
//! A design that can't carry its load in a state (a buried wheel) is recorded as such and
//! left out of the statistics, never fatal.

use super::evaluate::EvalContext;
use super::platform::WheelDesign;
use crate::error::{DesignError, Result};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rover_physics::wheel::Grousers;

/// A geometric parameter of the wheel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SensParam {
    /// Rim radius r \[m\].
    Radius,
    /// Width b \[m\].
    Width,
    /// Lug (grouser) height h \[m\].
    LugHeight,
    /// Lug width (grouser thickness) tg \[m\].
    LugWidth,
    /// Angle between lugs \[rad\]; the count is round(2π / spacing).
    LugSpacing,
}

impl SensParam {
    /// All five, in the seed's order.
    pub const ALL: [SensParam; 5] = [
        SensParam::Radius,
        SensParam::Width,
        SensParam::LugHeight,
        SensParam::LugWidth,
        SensParam::LugSpacing,
    ];

    /// Name in tables.
    pub fn name(self) -> &'static str {
        match self {
            SensParam::Radius => "radius_m",
            SensParam::Width => "width_m",
            SensParam::LugHeight => "lug_height_m",
            SensParam::LugWidth => "lug_width_m",
            SensParam::LugSpacing => "lug_spacing_deg",
        }
    }

    /// Parse a table name.
    pub fn parse(s: &str) -> Option<SensParam> {
        SensParam::ALL.into_iter().find(|p| p.name() == s)
    }

    /// The value in `design` (SI; radians for the spacing).
    pub fn get(self, d: &WheelDesign) -> f64 {
        match self {
            SensParam::Radius => d.radius_m,
            SensParam::Width => d.width_m,
            SensParam::LugHeight => d.grousers.height_m,
            SensParam::LugWidth => d.grousers.thickness_m,
            SensParam::LugSpacing => std::f64::consts::TAU / f64::from(d.grousers.count.max(1)),
        }
    }

    /// `design` with this parameter set to `v` (SI; radians for the spacing).
    pub fn set(self, d: &WheelDesign, v: f64) -> WheelDesign {
        let mut out = *d;
        match self {
            SensParam::Radius => out.radius_m = v,
            SensParam::Width => out.width_m = v,
            SensParam::LugHeight => out.grousers.height_m = v,
            SensParam::LugWidth => out.grousers.thickness_m = v,
            SensParam::LugSpacing => out.grousers.count = (std::f64::consts::TAU / v).round().max(1.0) as u32,
        }
        out
    }

    /// Value in table units (degrees for the spacing).
    pub fn to_table(self, v: f64) -> f64 {
        if self == SensParam::LugSpacing {
            v.to_degrees()
        } else {
            v
        }
    }
}

/// The range over which a parameter is varied.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensRange {
    /// The parameter.
    pub param: SensParam,
    /// Lower bound (SI; radians for the spacing).
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl SensRange {
    /// The seed's ranges (§4.2): radius 0.0005–0.5 m, width 0.001–1 m, lug height
    /// 0.001–0.1 m, lug width 0.001–0.1 m, spacing 0–90°. A spacing of 0° means infinitely
    /// many lugs, so the lower bound here is 2° (180 lugs, a closed tread for any lug width).
    pub fn seed_ranges() -> Vec<SensRange> {
        let r = |param, lo, hi| SensRange { param, lo, hi };
        vec![
            r(SensParam::Radius, 0.0005, 0.5),
            r(SensParam::Width, 0.001, 1.0),
            r(SensParam::LugHeight, 0.001, 0.1),
            r(SensParam::LugWidth, 0.001, 0.1),
            r(SensParam::LugSpacing, 2f64.to_radians(), 90f64.to_radians()),
        ]
    }

    /// Position t ∈ [0, 1] to a value, on a log scale (the ranges span decades).
    pub fn at(&self, t: f64) -> f64 {
        (self.lo.ln() + t * (self.hi.ln() - self.lo.ln())).exp()
    }

    fn validate(&self) -> Result<()> {
        if !(self.lo > 0.0 && self.hi > self.lo && self.hi.is_finite()) {
            // The spacing is held in radians and written in degrees.
            let unit = if self.param == SensParam::LugSpacing {
                super::platform::rounded_degrees
            } else {
                std::convert::identity
            };
            return Err(DesignError::Inconsistent {
                field: self.param.name().into(),
                reason: format!(
                    "[{}, {}] must be [min, max] with 0 < min < max",
                    unit(self.lo),
                    unit(self.hi)
                ),
            });
        }
        Ok(())
    }
}

/// Responses of one design: drawbar pull and power consumed per state, or `None` where the
/// design is infeasible in that state.
#[derive(Debug, Clone, PartialEq)]
pub struct Responses {
    /// Total drawbar pull per state \[N\].
    pub drawbar_pull_n: Vec<Option<f64>>,
    /// Power consumed per state \[W\].
    pub power_used_w: Vec<Option<f64>>,
}

fn responses(ctx: &EvalContext, d: &WheelDesign) -> Responses {
    let mut out = Responses {
        drawbar_pull_n: Vec::new(),
        power_used_w: Vec::new(),
    };
    for k in 0..ctx.states.len() {
        match ctx.evaluate_state(d, k) {
            Ok(s) => {
                out.drawbar_pull_n.push(Some(s.drawbar_pull_n));
                out.power_used_w.push(Some(s.power_used_w));
            }
            Err(_) => {
                out.drawbar_pull_n.push(None);
                out.power_used_w.push(None);
            }
        }
    }
    out
}

/// One point of a one-at-a-time sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// The parameter varied.
    pub param: SensParam,
    /// Its value (SI; radians for the spacing).
    pub value: f64,
    /// The responses there.
    pub responses: Responses,
}

/// Local rate of change of a response at the baseline: the elasticity
/// (∂Y/Y)/(∂x/x) by central differences of ±δ, per state.
#[derive(Debug, Clone, PartialEq)]
pub struct Elasticity {
    /// The parameter.
    pub param: SensParam,
    /// Of the drawbar pull, per state (`None`: infeasible near the baseline).
    pub drawbar_pull: Vec<Option<f64>>,
    /// Of the power consumed, per state.
    pub power_used: Vec<Option<f64>>,
}

/// Morris statistics of one parameter for one response, over all states.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisStat {
    /// The parameter.
    pub param: SensParam,
    /// Mean of |elementary effect| (μ*), per state, in response units per unit of the
    /// normalised (log) range; `None` where no elementary effect was feasible.
    pub drawbar_pull_mu_star: Vec<Option<f64>>,
    /// Standard deviation of the elementary effects, per state.
    pub drawbar_pull_sigma: Vec<Option<f64>>,
    /// μ* of the power consumed, per state.
    pub power_used_mu_star: Vec<Option<f64>>,
    /// σ of the power consumed, per state.
    pub power_used_sigma: Vec<Option<f64>>,
    /// Elementary effects left out because a design was infeasible.
    pub infeasible: usize,
}

/// Settings of the analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivitySettings {
    /// Baseline design.
    pub baseline: WheelDesign,
    /// Ranges.
    pub ranges: Vec<SensRange>,
    /// Points per one-at-a-time sweep (≥ 2).
    pub sweep_points: usize,
    /// Relative step δ of the local rates of change.
    pub relative_step: f64,
    /// Morris trajectories r (0: no Morris analysis).
    pub morris_trajectories: usize,
    /// Morris grid levels p (even, ≥ 2).
    pub morris_levels: usize,
    /// Seed of the Morris trajectories.
    pub seed: u64,
}

impl SensitivitySettings {
    /// Defaults: the seed's initial wheel (r 0.045 m, b 0.06 m) with 16 lugs 3 mm high and
    /// 2 mm wide (an assumption: the seed gives no lug dimensions), the seed's ranges,
    /// 21 sweep points, δ = 5 %, Morris with r = 20 trajectories on p = 4 levels
    /// (Saltelli et al., *Global Sensitivity Analysis: The Primer*, 2008, §3.3).
    pub fn seed_default() -> SensitivitySettings {
        SensitivitySettings {
            baseline: WheelDesign {
                radius_m: 0.045,
                width_m: 0.06,
                grousers: Grousers {
                    count: 16,
                    height_m: 0.003,
                    thickness_m: 0.002,
                },
            },
            ranges: SensRange::seed_ranges(),
            sweep_points: 21,
            relative_step: 0.05,
            morris_trajectories: 20,
            morris_levels: 4,
            seed: 1,
        }
    }

    /// Check the ranges, named by the keys of the study file's `[sensitivity]` table.
    pub(crate) fn validate(&self) -> Result<()> {
        use crate::error::check;
        use rover_physics::error::Range;
        use rover_physics::limits::{MAX_MORRIS_LEVELS, MAX_SWEEP_POINTS};
        let g = self.baseline.grousers;
        check("baseline_grouser_height_m", g.height_m, Range::Closed(0.0, 1.0))?;
        check("baseline_grouser_thickness_m", g.thickness_m, Range::Closed(0.0, 1.0))?;
        for r in &self.ranges {
            r.validate()?;
        }
        let bad = |field: &str, value: usize, range| DesignError::OutOfRange {
            field: field.into(),
            value: value as f64,
            range,
        };
        if self.sweep_points < 2 || self.sweep_points > MAX_SWEEP_POINTS {
            return Err(bad(
                "sweep_points",
                self.sweep_points,
                Range::Closed(2.0, MAX_SWEEP_POINTS as f64),
            ));
        }
        check("relative_step", self.relative_step, Range::Open(0.0, 0.5))?;
        if self.morris_trajectories > MAX_SWEEP_POINTS {
            return Err(bad(
                "morris_trajectories",
                self.morris_trajectories,
                Range::Closed(0.0, MAX_SWEEP_POINTS as f64),
            ));
        }
        if self.morris_levels < 2 || self.morris_levels % 2 != 0 || self.morris_levels > MAX_MORRIS_LEVELS {
            return Err(DesignError::Inconsistent {
                field: "morris_levels".into(),
                reason: format!(
                    "{} is out of range: valid is an even number in [2, {MAX_MORRIS_LEVELS}]",
                    self.morris_levels
                ),
            });
        }
        Ok(())
    }
}

/// The whole analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// Responses at the baseline.
    pub baseline: Responses,
    /// One-at-a-time sweeps, parameter by parameter.
    pub sweeps: Vec<SweepPoint>,
    /// Local rates of change at the baseline.
    pub elasticities: Vec<Elasticity>,
    /// Morris statistics (empty without trajectories).
    pub morris: Vec<MorrisStat>,
    /// Designs evaluated.
    pub evaluations: usize,
    /// Design–state pairs that were infeasible (buried wheels) in the sweeps.
    pub infeasible_points: usize,
}

impl Sensitivity {
    /// Parameters ranked by the mean |elasticity| over states and both responses, largest
    /// first, with that score.
    pub fn ranking(&self) -> Vec<(SensParam, f64)> {
        let mut v: Vec<(SensParam, f64)> = self
            .elasticities
            .iter()
            .map(|e| {
                let vals: Vec<f64> = e
                    .drawbar_pull
                    .iter()
                    .chain(&e.power_used)
                    .flatten()
                    .map(|x| x.abs())
                    .collect();
                let score = if vals.is_empty() {
                    0.0
                } else {
                    vals.iter().sum::<f64>() / vals.len() as f64
                };
                (e.param, score)
            })
            .collect();
        v.sort_by(|a, b| b.1.total_cmp(&a.1));
        v
    }
}

fn elasticity(y0: &[Option<f64>], yp: &[Option<f64>], ym: &[Option<f64>], delta: f64) -> Vec<Option<f64>> {
    y0.iter()
        .zip(yp)
        .zip(ym)
        .map(|((a, b), c)| match (a, b, c) {
            (Some(a), Some(b), Some(c)) if *a != 0.0 => Some((b - c) / (2.0 * delta * a)),
            _ => None,
        })
        .collect()
}

/// Run the analysis. Evaluations run in parallel; results are in a fixed order and do not
/// depend on the thread count.
pub fn analyse(ctx: &EvalContext, s: &SensitivitySettings) -> Result<Sensitivity> {
    s.validate()?;
    let n_states = ctx.states.len();
    let baseline = responses(ctx, &s.baseline);
    // One-at-a-time sweeps.
    let mut jobs: Vec<(SensParam, f64)> = Vec::new();
    for r in &s.ranges {
        for i in 0..s.sweep_points {
            jobs.push((r.param, r.at(i as f64 / (s.sweep_points - 1) as f64)));
        }
    }
    let sweeps: Vec<SweepPoint> = jobs
        .par_iter()
        .map(|&(param, value)| SweepPoint {
            param,
            value,
            responses: responses(ctx, &param.set(&s.baseline, value)),
        })
        .collect();
    let infeasible_points = sweeps
        .iter()
        .map(|p| p.responses.drawbar_pull_n.iter().filter(|v| v.is_none()).count())
        .sum();
    // Local rates of change.
    let elasticities: Vec<Elasticity> = s
        .ranges
        .par_iter()
        .map(|r| {
            let x0 = r.param.get(&s.baseline);
            let up = responses(ctx, &r.param.set(&s.baseline, x0 * (1.0 + s.relative_step)));
            let dn = responses(ctx, &r.param.set(&s.baseline, x0 * (1.0 - s.relative_step)));
            Elasticity {
                param: r.param,
                drawbar_pull: elasticity(
                    &baseline.drawbar_pull_n,
                    &up.drawbar_pull_n,
                    &dn.drawbar_pull_n,
                    s.relative_step,
                ),
                power_used: elasticity(
                    &baseline.power_used_w,
                    &up.power_used_w,
                    &dn.power_used_w,
                    s.relative_step,
                ),
            }
        })
        .collect();
    // Morris elementary effects on the normalised (log) ranges.
    let k = s.ranges.len();
    let p = s.morris_levels as f64;
    let delta = p / (2.0 * (p - 1.0));
    let trajectories: Vec<(Vec<f64>, Vec<usize>)> = (0..s.morris_trajectories)
        .map(|t| {
            let mut rng = ChaCha8Rng::seed_from_u64(s.seed);
            rng.set_stream(t as u64);
            // Base point on the levels that keep x + Δ inside [0, 1].
            let lower_levels = s.morris_levels / 2;
            let x: Vec<f64> = (0..k)
                .map(|_| rng.random_range(0..lower_levels) as f64 / (p - 1.0))
                .collect();
            let mut order: Vec<usize> = (0..k).collect();
            for i in (1..k).rev() {
                let j = rng.random_range(0..=i);
                order.swap(i, j);
            }
            (x, order)
        })
        .collect();
    /// One elementary effect: the parameter stepped and the effect per state (None where a
    /// design was infeasible).
    struct ElementaryEffect {
        param: usize,
        drawbar_pull: Vec<Option<f64>>,
        power_used: Vec<Option<f64>>,
    }
    let design_at = |x: &[f64]| -> WheelDesign {
        s.ranges
            .iter()
            .zip(x)
            .fold(s.baseline, |d, (r, &t)| r.param.set(&d, r.at(t)))
    };
    let effects: Vec<Vec<ElementaryEffect>> = trajectories
        .par_iter()
        .map(|(x0, order)| {
            let mut x = x0.clone();
            let mut y = responses(ctx, &design_at(&x));
            let mut out = Vec::new();
            for &i in order {
                x[i] += delta;
                let y1 = responses(ctx, &design_at(&x));
                let ee = |a: &[Option<f64>], b: &[Option<f64>]| -> Vec<Option<f64>> {
                    a.iter()
                        .zip(b)
                        .map(|(a, b)| match (a, b) {
                            (Some(a), Some(b)) => Some((b - a) / delta),
                            _ => None,
                        })
                        .collect()
                };
                out.push(ElementaryEffect {
                    param: i,
                    drawbar_pull: ee(&y.drawbar_pull_n, &y1.drawbar_pull_n),
                    power_used: ee(&y.power_used_w, &y1.power_used_w),
                });
                y = y1;
            }
            out
        })
        .collect();
    let stats = |vals: &[f64]| -> (Option<f64>, Option<f64>) {
        if vals.is_empty() {
            return (None, None);
        }
        let n = vals.len() as f64;
        let mu_star = vals.iter().map(|v| v.abs()).sum::<f64>() / n;
        let mean = vals.iter().sum::<f64>() / n;
        let var = if vals.len() > 1 {
            vals.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        (Some(mu_star), Some(var.sqrt()))
    };
    let morris = if s.morris_trajectories == 0 {
        Vec::new()
    } else {
        s.ranges
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let mut stat = MorrisStat {
                    param: r.param,
                    drawbar_pull_mu_star: Vec::new(),
                    drawbar_pull_sigma: Vec::new(),
                    power_used_mu_star: Vec::new(),
                    power_used_sigma: Vec::new(),
                    infeasible: 0,
                };
                for st in 0..n_states {
                    let mut dp = Vec::new();
                    let mut pw = Vec::new();
                    for traj in &effects {
                        for e in traj {
                            if e.param == i {
                                match (e.drawbar_pull[st], e.power_used[st]) {
                                    (Some(a), Some(b)) => {
                                        dp.push(a);
                                        pw.push(b);
                                    }
                                    _ => stat.infeasible += 1,
                                }
                            }
                        }
                    }
                    let (m, sd) = stats(&dp);
                    stat.drawbar_pull_mu_star.push(m);
                    stat.drawbar_pull_sigma.push(sd);
                    let (m, sd) = stats(&pw);
                    stat.power_used_mu_star.push(m);
                    stat.power_used_sigma.push(sd);
                }
                stat
            })
            .collect()
    };
    let evaluations = 1 + sweeps.len() + 2 * elasticities.len() + s.morris_trajectories * (k + 1);
    Ok(Sensitivity {
        baseline,
        sweeps,
        elasticities,
        morris,
        evaluations,
        infeasible_points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ctx() -> EvalContext {
        crate::study::evaluate::tests::context_with_power(17.0)
    }

    #[test]
    fn buried_designs_are_reported_not_fatal_and_results_are_thread_independent() {
        let s = SensitivitySettings {
            sweep_points: 9,
            morris_trajectories: 4,
            ..SensitivitySettings::seed_default()
        };
        // A heavy rover under Earth gravity (about 490 N per wheel), so that the small end of
        // the radius range buries the wheel.
        let mut c = ctx();
        c.platform.mass_kg = 200.0;
        c.platform.gravity_m_s2 = 9.81;
        let a = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| analyse(&c, &s).unwrap());
        let b = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap()
            .install(|| analyse(&c, &s).unwrap());
        assert_eq!(a, b);
        // A 0.5 mm radius wheel can't carry 490 N: the radius sweep starts buried.
        assert!(a.infeasible_points > 0);
        let r0 = &a.sweeps[0];
        assert_eq!(r0.param, SensParam::Radius);
        assert!(r0.responses.drawbar_pull_n.iter().all(Option::is_none));
        assert_eq!(a.ranking().len(), 5);
        assert_eq!(a.morris.len(), 5);
    }

    #[test]
    fn a_wider_wheel_sinks_less_and_pulls_more_at_the_baseline() {
        let c = ctx();
        let s = SensitivitySettings::seed_default();
        let r = analyse(
            &c,
            &SensitivitySettings {
                morris_trajectories: 0,
                sweep_points: 2,
                ..s
            },
        )
        .unwrap();
        let width = r.elasticities.iter().find(|e| e.param == SensParam::Width).unwrap();
        assert!(width.drawbar_pull[0].unwrap() > 0.0);
        let spacing = SensParam::LugSpacing;
        let d = spacing.set(&SensitivitySettings::seed_default().baseline, 22.5f64.to_radians());
        assert_eq!(d.grousers.count, 16);
    }
}
