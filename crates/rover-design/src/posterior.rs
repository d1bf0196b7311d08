//! Bayesian calibration of the wheel model: posterior samples of the fitted parameters by
//! the affine-invariant ensemble sampler of Goodman & Weare (Comm. Appl. Math. Comput. Sci.
//! 5:65, 2010), the stretch move, in its parallel form (Foreman-Mackey et al., PASP
//! 125:306, 2013, §3): the walkers are split in two halves and each half moves against the
//! other.
//!
//! Model: each measurement of quantity q (sinkage, drawbar pull, torque) is the model value
//! plus independent Gaussian noise of standard deviation σq, one σq per quantity, sampled
//! with the parameters (Jeffreys prior, uniform in ln σq over [10⁻³, 1] times the rms of
//! the quantity's measurements). The parameters have uniform priors over their plausible
//! ranges ([`CalibParam::plausible`]) within their valid ranges.
//!
//! Determinism: every random number of step s, half h and walker k comes from the ChaCha8
//! stream (2s + h) at word 2³² k of the run's seed; proposals are drawn before the
//! log-densities are evaluated in parallel, so a seed fixes the samples whatever the number
//! of threads.

use crate::calibrate::{CalibParam, Calibration, Quantity, TestPoint, predict};
use crate::error::{DesignError, Result};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rover_physics::soil::Soil;

/// The stretch-move scale a (Goodman & Weare 2010: a = 2).
pub const STRETCH: f64 = 2.0;

/// An ensemble run: the samples after burn-in, walker by walker within each step.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    /// Dimension of the space.
    pub dim: usize,
    /// The samples, `dim` values each, step by step, walker by walker.
    pub samples: Vec<Vec<f64>>,
    /// Log-density of each sample.
    pub log_prob: Vec<f64>,
    /// Fraction of proposals accepted after burn-in.
    pub acceptance: f64,
}

fn stream(seed: u64, step: usize, half: usize, walker: usize) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream((2 * step + half) as u64);
    r.set_word_pos((walker as u128) << 32);
    r
}

/// Sample `log_prob` with the ensemble started at `init` (one point per walker, at least
/// 2 dim walkers and an even number), for `burn_in` steps then `steps` steps whose
/// positions are kept. A log-density of −∞ (outside the prior) is never accepted.
pub fn ensemble_sample(
    log_prob: &(dyn Fn(&[f64]) -> f64 + Sync),
    init: Vec<Vec<f64>>,
    burn_in: usize,
    steps: usize,
    seed: u64,
) -> Result<Chain> {
    let l = init.len();
    let dim = init.first().map_or(0, Vec::len);
    if dim == 0 || l < 2 * dim || l % 2 == 1 || init.iter().any(|w| w.len() != dim) {
        return Err(DesignError::BadValue {
            what: "posterior".into(),
            field: "walkers".into(),
            value: l as f64,
            reason: format!("need an even number of at least 2 × {dim} walkers of dimension {dim}"),
        });
    }
    let mut x = init;
    let mut lp: Vec<f64> = x.par_iter().map(|w| log_prob(w)).collect();
    if lp.iter().all(|v| !v.is_finite()) {
        return Err(DesignError::NoConvergence {
            what: "posterior".into(),
            reason: "every starting walker has zero probability".into(),
        });
    }
    let half = l / 2;
    let mut chain = Chain {
        dim,
        samples: Vec::with_capacity(steps * l),
        log_prob: Vec::with_capacity(steps * l),
        acceptance: 0.0,
    };
    let mut accepted = 0usize;
    for step in 0..burn_in + steps {
        for h in 0..2 {
            let (mine, other) = if h == 0 { (0..half, half..l) } else { (half..l, 0..half) };
            // Proposals and acceptance draws first, serially, from the walkers' streams.
            let props: Vec<(usize, Vec<f64>, f64, f64)> = mine
                .clone()
                .map(|k| {
                    let mut rng = stream(seed, step, h, k);
                    let j = other.start + rng.random_range(0..other.len());
                    let u: f64 = rng.random();
                    let z = ((STRETCH - 1.0) * u + 1.0).powi(2) / STRETCH;
                    let y: Vec<f64> = (0..dim).map(|d| x[j][d] + z * (x[k][d] - x[j][d])).collect();
                    let log_u = rng.random::<f64>().ln();
                    (k, y, z, log_u)
                })
                .collect();
            let lp_new: Vec<f64> = props.par_iter().map(|(_, y, _, _)| log_prob(y)).collect();
            for ((k, y, z, log_u), lpy) in props.into_iter().zip(lp_new) {
                let q = (dim as f64 - 1.0) * z.ln() + lpy - lp[k];
                if lpy.is_finite() && (log_u < q || !lp[k].is_finite()) {
                    x[k] = y;
                    lp[k] = lpy;
                    if step >= burn_in {
                        accepted += 1;
                    }
                }
            }
        }
        if step >= burn_in {
            chain.samples.extend(x.iter().cloned());
            chain.log_prob.extend(lp.iter().copied());
        }
    }
    chain.acceptance = if steps > 0 {
        accepted as f64 / (steps * l) as f64
    } else {
        0.0
    };
    Ok(chain)
}

/// A standard normal draw (Box–Muller).
fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Options of a posterior run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PosteriorOptions {
    /// Samples kept (after burn-in), over all walkers.
    pub samples: usize,
    /// Walkers (even, at least twice the dimension; 0: four times the dimension, at least
    /// 16).
    pub walkers: usize,
    /// Burn-in steps (0: as many as the kept steps, at least 50).
    pub burn_in: usize,
    /// Seed.
    pub seed: u64,
}

impl Default for PosteriorOptions {
    fn default() -> Self {
        PosteriorOptions {
            samples: 10_000,
            walkers: 0,
            burn_in: 0,
            seed: 1,
        }
    }
}

/// Quantiles and moments of one sampled quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Name.
    pub name: String,
    /// Unit.
    pub unit: String,
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub sd: f64,
    /// 5 % quantile.
    pub q05: f64,
    /// Median.
    pub q50: f64,
    /// 95 % quantile.
    pub q95: f64,
}

/// Posterior samples of a calibration.
#[derive(Debug, Clone)]
pub struct Posterior {
    /// The fitted parameters, then σ of each measured quantity.
    pub names: Vec<String>,
    /// Their units.
    pub units: Vec<String>,
    /// Number of model parameters (the first entries of each sample).
    pub params: usize,
    /// The chain; each sample holds the parameters in report units, then σq.
    pub chain: Chain,
    /// Summaries, in the order of `names`.
    pub summaries: Vec<Summary>,
    /// The prior box of the parameters, (lo, hi) in report units.
    pub prior: Vec<(f64, f64)>,
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let pos = q * (sorted.len() - 1) as f64;
    let (i, f) = (pos.floor() as usize, pos.fract());
    if i + 1 < sorted.len() {
        sorted[i] * (1.0 - f) + sorted[i + 1] * f
    } else {
        sorted[i]
    }
}

fn summarize(name: &str, unit: &str, mut v: Vec<f64>) -> Summary {
    let n = v.len().max(1) as f64;
    let mean = v.iter().sum::<f64>() / n;
    let sd = (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    v.sort_by(f64::total_cmp);
    Summary {
        name: name.into(),
        unit: unit.into(),
        mean,
        sd,
        q05: quantile(&v, 0.05),
        q50: quantile(&v, 0.5),
        q95: quantile(&v, 0.95),
    }
}

impl Calibration {
    /// Draw posterior samples of `params` given the measurements in `points` (see the
    /// module docs for the noise model and the priors). `start` is where the walkers
    /// start, in report units: a least-squares fit, for one; they are spread around it by
    /// 1 % of each prior's width (and moved into the prior where it lies outside).
    pub fn posterior(
        &self,
        points: &[TestPoint],
        params: &[CalibParam],
        start: &[f64],
        opts: PosteriorOptions,
    ) -> Result<Posterior> {
        if params.is_empty() || start.len() != params.len() {
            return Err(DesignError::BadValue {
                what: "posterior".into(),
                field: "--fit".into(),
                value: params.len() as f64,
                reason: "name at least one parameter, with a start for each".into(),
            });
        }
        let base_soil = self.soil.params().clone();
        let prior: Vec<(f64, f64)> = params
            .iter()
            .map(|p| {
                let pl = p.plausible(&base_soil);
                let (vlo, vhi) = p.validity(&base_soil);
                (pl.lo.max(vlo), pl.hi.min(vhi))
            })
            .collect();
        // The measured quantities and the range of their noise.
        let quantities: Vec<(usize, Quantity, f64)> = Quantity::ALL
            .iter()
            .enumerate()
            .filter_map(|(k, &q)| {
                let vals: Vec<f64> = points.iter().filter_map(|p| q.measured_value(p)).collect();
                let rms = (vals.iter().map(|v| v * v).sum::<f64>() / vals.len().max(1) as f64).sqrt();
                (!vals.is_empty() && rms > 0.0 && self.weights.of_quantity(q) > 0.0).then_some((k, q, rms))
            })
            .collect();
        let p = params.len();
        let dim = p + quantities.len();
        let build = |theta: &[f64]| -> Option<(Soil, rover_physics::wheel::ContactParams)> {
            let (mut s, mut c) = (base_soil.clone(), self.contact);
            for (par, &v) in params.iter().zip(theta) {
                par.set_value(v, &mut s, &mut c);
            }
            Soil::new(s).ok().map(|s| (s, c))
        };
        let log_prob = |x: &[f64]| -> f64 {
            for (v, (lo, hi)) in x.iter().zip(&prior) {
                if !(v >= lo && v <= hi) {
                    return f64::NEG_INFINITY;
                }
            }
            for (ls, (_, _, rms)) in x[p..].iter().zip(&quantities) {
                if !(*ls >= (1e-3 * rms).ln() && *ls <= rms.ln()) {
                    return f64::NEG_INFINITY;
                }
            }
            let Some((s, c)) = build(&x[..p]) else {
                return f64::NEG_INFINITY;
            };
            let Ok(pred) = predict(&s, &c, self.gravity_m_s2, self.grouser_thickness_m, points) else {
                return f64::NEG_INFINITY;
            };
            let mut lp = 0.0;
            for (ls, (k, q, _)) in x[p..].iter().zip(&quantities) {
                let inv = (-ls).exp();
                for (pt, m) in points.iter().zip(&pred) {
                    if let Some(y) = q.measured_value(pt) {
                        let r = (m[*k] - y) * inv;
                        lp -= ls + 0.5 * r * r;
                    }
                }
            }
            if lp.is_finite() { lp } else { f64::NEG_INFINITY }
        };
        // Start: around `start` (inside the prior), the noise at the residual rms there.
        let mut centre: Vec<f64> = start
            .iter()
            .zip(&prior)
            .map(|(&v, &(lo, hi))| v.clamp(lo + 0.02 * (hi - lo), hi - 0.02 * (hi - lo)))
            .collect();
        let pred0 =
            build(&centre).and_then(|(s, c)| predict(&s, &c, self.gravity_m_s2, self.grouser_thickness_m, points).ok());
        for (k, q, rms) in &quantities {
            let mut ss = 0.0;
            let mut n = 0usize;
            if let Some(pr) = &pred0 {
                for (pt, m) in points.iter().zip(pr) {
                    if let Some(y) = q.measured_value(pt) {
                        ss += (m[*k] - y).powi(2);
                        n += 1;
                    }
                }
            }
            let s = if n > 0 { (ss / n as f64).sqrt() } else { 0.1 * rms };
            centre.push(s.clamp(2e-3 * rms, 0.5 * rms).ln());
        }
        let walkers = if opts.walkers == 0 {
            (4 * dim).max(16)
        } else {
            opts.walkers + opts.walkers % 2
        };
        let steps = opts.samples.div_ceil(walkers).max(1);
        let burn_in = if opts.burn_in == 0 { steps.max(50) } else { opts.burn_in };
        let mut rng = stream(opts.seed, usize::MAX / 4, 0, 0);
        let spread: Vec<f64> = (0..dim)
            .map(|d| if d < p { 0.01 * (prior[d].1 - prior[d].0) } else { 0.05 })
            .collect();
        let init: Vec<Vec<f64>> = (0..walkers)
            .map(|_| {
                (0..dim)
                    .map(|d| {
                        let v = centre[d] + spread[d] * normal(&mut rng);
                        if d < p { v.clamp(prior[d].0, prior[d].1) } else { v }
                    })
                    .collect()
            })
            .collect();
        let chain = ensemble_sample(&log_prob, init, burn_in, steps, opts.seed)?;
        let mut names: Vec<String> = params.iter().map(|c| c.label(&self.soil).0.to_string()).collect();
        let mut units: Vec<String> = params.iter().map(|c| c.label(&self.soil).1.to_string()).collect();
        for (_, q, _) in &quantities {
            names.push(format!("noise_sd_{}", q.name()));
            units.push(q.unit().into());
        }
        let mut samples = chain.samples.clone();
        for s in &mut samples {
            for v in &mut s[p..] {
                *v = v.exp();
            }
        }
        let summaries = (0..dim)
            .map(|d| summarize(&names[d], &units[d], samples.iter().map(|s| s[d]).collect()))
            .collect();
        Ok(Posterior {
            names,
            units,
            params: p,
            chain: Chain { samples, ..chain },
            summaries,
            prior,
        })
    }
}

impl Posterior {
    /// The 5 %, 50 % and 95 % quantiles of the model's sinkage, drawbar pull and torque at
    /// each of `points` over `draws` samples spread evenly through the chain: the
    /// posterior's predictive band of the model (without the measurement noise).
    pub fn predictive_band(
        &self,
        cal: &Calibration,
        params: &[CalibParam],
        points: &[TestPoint],
        draws: usize,
    ) -> Vec<[[f64; 3]; 3]> {
        let n = self.chain.samples.len();
        let draws = draws.clamp(1, n.max(1));
        let picks: Vec<&Vec<f64>> = (0..draws).map(|i| &self.chain.samples[i * n / draws]).collect();
        let preds: Vec<Vec<[f64; 3]>> = picks
            .par_iter()
            .filter_map(|s| {
                let (mut soil, mut c) = (cal.soil.params().clone(), cal.contact);
                for (par, &v) in params.iter().zip(&s[..self.params]) {
                    par.set_value(v, &mut soil, &mut c);
                }
                let soil = Soil::new(soil).ok()?;
                predict(&soil, &c, cal.gravity_m_s2, cal.grouser_thickness_m, points).ok()
            })
            .collect();
        (0..points.len())
            .map(|i| {
                let mut band = [[f64::NAN; 3]; 3];
                for k in 0..3 {
                    let mut v: Vec<f64> = preds.iter().map(|p| p[i][k]).collect();
                    v.sort_by(f64::total_cmp);
                    for (qi, q) in [0.05, 0.5, 0.95].iter().enumerate() {
                        band[qi][k] = quantile(&v, *q);
                    }
                }
                band
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sampler_recovers_a_correlated_gaussian() {
        // Mean (1, −2), sd (1, 0.1), correlation 0.9: the stretch move is affine invariant,
        // so the scale difference does not slow it.
        let (m, s, rho) = ([1.0, -2.0], [1.0, 0.1], 0.9);
        let lp = |x: &[f64]| {
            let (a, b) = ((x[0] - m[0]) / s[0], (x[1] - m[1]) / s[1]);
            -0.5 * (a * a - 2.0 * rho * a * b + b * b) / (1.0 - rho * rho)
        };
        let init: Vec<Vec<f64>> = (0..16)
            .map(|i| vec![0.01 * i as f64, -2.0 + 0.001 * i as f64])
            .collect();
        let c = ensemble_sample(&lp, init, 500, 2000, 7).unwrap();
        let n = c.samples.len() as f64;
        let mean0 = c.samples.iter().map(|v| v[0]).sum::<f64>() / n;
        let mean1 = c.samples.iter().map(|v| v[1]).sum::<f64>() / n;
        let sd0 = (c.samples.iter().map(|v| (v[0] - mean0).powi(2)).sum::<f64>() / n).sqrt();
        let sd1 = (c.samples.iter().map(|v| (v[1] - mean1).powi(2)).sum::<f64>() / n).sqrt();
        // 32 000 correlated samples, an effective ~1000: the mean within 0.1 sd, the sd
        // within 10 %.
        assert!(
            (mean0 - 1.0).abs() < 0.1 && (mean1 + 2.0).abs() < 0.01,
            "{mean0} {mean1}"
        );
        assert!((sd0 - 1.0).abs() < 0.1 && (sd1 - 0.1).abs() < 0.01, "{sd0} {sd1}");
        assert!(c.acceptance > 0.2 && c.acceptance < 0.9, "{}", c.acceptance);
        // A seed fixes the run.
        let init2: Vec<Vec<f64>> = (0..16)
            .map(|i| vec![0.01 * i as f64, -2.0 + 0.001 * i as f64])
            .collect();
        let c2 = ensemble_sample(&lp, init2, 500, 2000, 7).unwrap();
        assert_eq!(c, c2);
    }
}
