//! Standard test problems with known Pareto fronts: ZDT1–3 (Zitzler, Deb & Thiele, Evol.
//! Comput. 8(2), 2000), BNH (Binh & Korn 1997), TNK (Tanaka et al. 1995), SRN (Srinivas &
//! Deb 1994) and OSY (Osyczka & Kundu 1995), in the forms of Deb (2001), *Multi-Objective
//! Optimization using Evolutionary Algorithms*, and pymoo 0.6.

use super::indicators::{hypervolume, ideal_nadir, igd, non_dominated, normalize};
use super::problem::{Evaluation, Problem};
use std::f64::consts::PI;

/// Names of the shipped test problems.
pub const TEST_PROBLEM_NAMES: [&str; 7] = ["zdt1", "zdt2", "zdt3", "bnh", "tnk", "srn", "osy"];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Zdt1,
    Zdt2,
    Zdt3,
    Bnh,
    Tnk,
    Srn,
    Osy,
}

/// One of the shipped test problems.
#[derive(Debug, Clone)]
pub struct TestProblem {
    kind: Kind,
    name: &'static str,
    xl: Vec<f64>,
    xu: Vec<f64>,
    n_constr: usize,
}

/// Points per piece of a sampled true front: dense enough that the sampled front's
/// normalised hypervolume is within 1e-5 of the continuous one.
pub const TRUE_FRONT_POINTS: usize = 20_000;

impl TestProblem {
    /// The problem by name (`zdt1`, `zdt2`, `zdt3`, `bnh`, `tnk`, `srn`, `osy`), ZDT with 30
    /// variables.
    pub fn new(name: &str) -> Option<Self> {
        let (kind, name, xl, xu, k) = match name.to_ascii_lowercase().as_str() {
            "zdt1" => (Kind::Zdt1, "zdt1", vec![0.0; 30], vec![1.0; 30], 0),
            "zdt2" => (Kind::Zdt2, "zdt2", vec![0.0; 30], vec![1.0; 30], 0),
            "zdt3" => (Kind::Zdt3, "zdt3", vec![0.0; 30], vec![1.0; 30], 0),
            "bnh" => (Kind::Bnh, "bnh", vec![0.0, 0.0], vec![5.0, 3.0], 2),
            "tnk" => (Kind::Tnk, "tnk", vec![0.0, 0.0], vec![PI, PI], 2),
            "srn" => (Kind::Srn, "srn", vec![-20.0, -20.0], vec![20.0, 20.0], 2),
            "osy" => (
                Kind::Osy,
                "osy",
                vec![0.0, 0.0, 1.0, 0.0, 1.0, 0.0],
                vec![10.0, 10.0, 5.0, 6.0, 5.0, 10.0],
                6,
            ),
            _ => return None,
        };
        Some(Self {
            kind,
            name,
            xl,
            xu,
            n_constr: k,
        })
    }

    /// The normalised hypervolume of the true front with reference point (1.1, 1.1), as
    /// published in docs/nsga2.md (5 decimals); `None` for OSY, which it does not list.
    pub fn published_true_hv(&self) -> Option<f64> {
        match self.kind {
            Kind::Zdt1 => Some(0.87667),
            Kind::Zdt2 => Some(0.54333),
            Kind::Zdt3 => Some(0.72745),
            Kind::Bnh => Some(1.02543),
            Kind::Tnk => Some(0.51888),
            Kind::Srn => Some(0.75076),
            Kind::Osy => None,
        }
    }

    /// The true Pareto front, sampled densely and filtered to its non-dominated points.
    pub fn true_front(&self) -> Vec<Vec<f64>> {
        self.tagged_front().into_iter().map(|(f, _)| f).collect()
    }

    /// The true front with each point tagged by (piece, sample index) of its sample.
    fn tagged_front(&self) -> Vec<(Vec<f64>, (usize, usize))> {
        let n = TRUE_FRONT_POINTS;
        let lin = |a: f64, b: f64, i: usize, n: usize| a + (b - a) * i as f64 / (n - 1) as f64;
        let mut xs: Vec<(Vec<f64>, (usize, usize))> = Vec::new();
        match self.kind {
            Kind::Zdt1 | Kind::Zdt2 | Kind::Zdt3 => {
                // Pareto set: x1 ∈ [0, 1], x2..xn = 0 (g = 1); ZDT3's front is the
                // non-dominated part of that curve, five pieces.
                for i in 0..n {
                    let mut x = vec![0.0; 30];
                    x[0] = lin(0.0, 1.0, i, n);
                    xs.push((x, (0, i)));
                }
            }
            Kind::Bnh => {
                // Pareto set: x1 = x2 ∈ [0, 3], then x1 ∈ [3, 5] with x2 = 3 (Deb 2001, §14).
                for i in 0..n {
                    let x1 = lin(0.0, 5.0, i, n);
                    xs.push((vec![x1, x1.min(3.0)], (0, i)));
                }
            }
            Kind::Tnk => {
                // The front lies on g1 = 0: x1 = r sin θ, x2 = r cos θ with r² = 1 + 0.1 cos 16θ.
                for i in 0..n {
                    let t = lin(0.0, PI / 2.0, i, n);
                    let r = (1.0 + 0.1 * (16.0 * t).cos()).sqrt();
                    xs.push((vec![r * t.sin(), r * t.cos()], (0, i)));
                }
            }
            Kind::Srn => {
                // Three pieces: the line x1 = −2.5 (where ∇f1 ∥ −∇f2), the constraint line
                // x1 = 3 x2 − 10 below it down to min f1 at x2 = 3.7, and the circle
                // x1² + x2² = 225 beyond it; sample them widely and let the filter cut them.
                for i in 0..n {
                    let x2 = lin(2.5, 225.0f64.sqrt(), i, n);
                    xs.push((vec![-2.5, x2], (0, i)));
                    let x2 = lin(2.0, 5.0, i, n);
                    xs.push((vec![3.0 * x2 - 10.0, x2], (1, i)));
                    let t = lin(PI / 2.0, PI, i, n);
                    xs.push((vec![15.0 * t.cos(), 15.0 * t.sin()], (2, i)));
                }
            }
            Kind::Osy => {
                // Five pieces (Deb 2001, Table 30; Osyczka & Kundu 1995), x4 = x6 = 0.
                for i in 0..n {
                    let t = i as f64 / (n - 1) as f64;
                    xs.push((vec![5.0, 1.0, 1.0 + 4.0 * t, 0.0, 5.0, 0.0], (0, i)));
                    xs.push((vec![5.0, 1.0, 1.0 + 4.0 * t, 0.0, 1.0, 0.0], (1, i)));
                    let x1 = 4.056 + (5.0 - 4.056) * t;
                    xs.push((vec![x1, (x1 - 2.0) / 3.0, 1.0, 0.0, 1.0, 0.0], (2, i)));
                    xs.push((vec![0.0, 2.0, 1.0 + 2.732 * t, 0.0, 1.0, 0.0], (3, i)));
                    xs.push((vec![t, 2.0 - t, 1.0, 0.0, 1.0, 0.0], (4, i)));
                }
            }
        }
        let mut f = vec![0.0; 2];
        let mut g = vec![0.0; self.n_constr];
        let pts: Vec<(Vec<f64>, (usize, usize))> = xs
            .iter()
            .filter_map(|(x, tag)| {
                self.evaluate(x, &mut f, &mut g);
                // The pieces lie on constraint boundaries: allow rounding.
                g.iter().all(|&v| v <= 1e-9).then(|| (f.clone(), *tag))
            })
            .collect();
        let fs: Vec<Vec<f64>> = pts.iter().map(|p| p.0.clone()).collect();
        non_dominated(&fs).into_iter().map(|i| pts[i].clone()).collect()
    }

    /// A scorer holding the true front and its normalisation. Its true hypervolume is that of
    /// the continuous front: the staircase of the samples plus, between neighbouring samples
    /// of one piece, the trapezoid under the curve (error O(Δ²) instead of O(Δ)).
    pub fn scorer(&self) -> Scorer {
        let tagged = self.tagged_front();
        let front: Vec<Vec<f64>> = tagged.iter().map(|(f, _)| f.clone()).collect();
        let mut s = Scorer::new(front);
        let mut norm: Vec<(Vec<f64>, (usize, usize))> = tagged
            .iter()
            .map(|(f, t)| (normalize(std::slice::from_ref(f), &s.ideal, &s.nadir).remove(0), *t))
            .collect();
        norm.sort_by(|a, b| a.0[0].total_cmp(&b.0[0]));
        let extra: f64 = norm
            .windows(2)
            .filter(|w| w[0].1.0 == w[1].1.0 && w[0].1.1.abs_diff(w[1].1.1) == 1)
            .map(|w| 0.5 * (w[1].0[0] - w[0].0[0]) * (w[0].0[1] - w[1].0[1]))
            .sum();
        s.true_hv += extra;
        s
    }
}

/// Scores a set of objective vectors against a true front: normalised by the front's ideal
/// and nadir points, hypervolume with reference point 1.1 in every objective (docs/nsga2.md).
#[derive(Debug, Clone)]
pub struct Scorer {
    /// The true front.
    pub front: Vec<Vec<f64>>,
    /// Its ideal point (componentwise minimum).
    pub ideal: Vec<f64>,
    /// Its nadir point (componentwise maximum).
    pub nadir: Vec<f64>,
    /// The reference point in the normalised space.
    pub reference: Vec<f64>,
    /// The true front's normalised hypervolume.
    pub true_hv: f64,
    /// At most [`IGD_POINTS`] points of the front, evenly spread in f1 order, for IGD.
    pub igd_front: Vec<Vec<f64>>,
}

/// Size of the reference set of IGD.
pub const IGD_POINTS: usize = 1000;

/// The score of one set of objective vectors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    /// Normalised hypervolume.
    pub hv: f64,
    /// `hv` over the true front's.
    pub hv_ratio: f64,
    /// IGD in the raw objective space (pymoo `IGD(pf)`), against [`Scorer::igd_front`].
    pub igd: f64,
    /// IGD in the normalised space.
    pub igd_normalized: f64,
}

impl Scorer {
    /// A scorer of the (non-empty) true front `front`.
    pub fn new(front: Vec<Vec<f64>>) -> Self {
        let (ideal, nadir) = ideal_nadir(&front);
        let reference = vec![1.1; ideal.len()];
        let true_hv = hypervolume(&normalize(&front, &ideal, &nadir), &reference);
        let mut sorted = front.clone();
        sorted.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let igd_front = if sorted.len() <= IGD_POINTS {
            sorted
        } else {
            (0..IGD_POINTS)
                .map(|i| sorted[i * (sorted.len() - 1) / (IGD_POINTS - 1)].clone())
                .collect()
        };
        Self {
            igd_front,
            front,
            ideal,
            nadir,
            reference,
            true_hv,
        }
    }

    /// Score the feasible objective vectors `f`.
    pub fn score(&self, f: &[Vec<f64>]) -> Score {
        let nd: Vec<Vec<f64>> = non_dominated(f).into_iter().map(|i| f[i].clone()).collect();
        let norm = normalize(&nd, &self.ideal, &self.nadir);
        let hv = hypervolume(&norm, &self.reference);
        Score {
            hv,
            hv_ratio: hv / self.true_hv,
            igd: igd(&nd, &self.igd_front),
            igd_normalized: igd(&norm, &normalize(&self.igd_front, &self.ideal, &self.nadir)),
        }
    }
}

impl Problem for TestProblem {
    fn name(&self) -> &str {
        self.name
    }
    fn n_var(&self) -> usize {
        self.xl.len()
    }
    fn n_obj(&self) -> usize {
        2
    }
    fn n_constr(&self) -> usize {
        self.n_constr
    }
    fn lower(&self) -> &[f64] {
        &self.xl
    }
    fn upper(&self) -> &[f64] {
        &self.xu
    }

    /// Sequential: one evaluation costs tens of nanoseconds, far below what handing work to
    /// another thread costs, so the test problems time the optimizer itself.
    fn evaluate_batch(&self, xs: &[Vec<f64>]) -> Vec<Evaluation> {
        xs.iter()
            .map(|x| {
                let mut e = Evaluation::zeros(2, self.n_constr);
                self.evaluate(x, &mut e.f, &mut e.g);
                e
            })
            .collect()
    }

    fn evaluate(&self, x: &[f64], f: &mut [f64], g: &mut [f64]) {
        match self.kind {
            Kind::Zdt1 | Kind::Zdt2 | Kind::Zdt3 => {
                // f1 = x1, h = 1 + 9 Σ_{i≥2} xi/(n − 1), f2 = h·φ(f1/h).
                let n = x.len();
                let h = 1.0 + 9.0 * x[1..].iter().sum::<f64>() / (n - 1) as f64;
                let r = x[0] / h;
                f[0] = x[0];
                f[1] = h * match self.kind {
                    Kind::Zdt1 => 1.0 - r.sqrt(),
                    Kind::Zdt2 => 1.0 - r * r,
                    _ => 1.0 - r.sqrt() - r * (10.0 * PI * x[0]).sin(),
                };
            }
            Kind::Bnh => {
                let (a, b) = (x[0], x[1]);
                f[0] = 4.0 * a * a + 4.0 * b * b;
                f[1] = (a - 5.0).powi(2) + (b - 5.0).powi(2);
                g[0] = (a - 5.0).powi(2) + b * b - 25.0;
                g[1] = 7.7 - (a - 8.0).powi(2) - (b + 3.0).powi(2);
            }
            Kind::Tnk => {
                let (a, b) = (x[0], x[1]);
                f[0] = a;
                f[1] = b;
                // atan(x1/x2), with x2 = 0 taken as π/2.
                g[0] = -(a * a + b * b - 1.0 - 0.1 * (16.0 * a.atan2(b)).cos());
                g[1] = (a - 0.5).powi(2) + (b - 0.5).powi(2) - 0.5;
            }
            Kind::Srn => {
                let (a, b) = (x[0], x[1]);
                f[0] = 2.0 + (a - 2.0).powi(2) + (b - 1.0).powi(2);
                f[1] = 9.0 * a - (b - 1.0).powi(2);
                g[0] = a * a + b * b - 225.0;
                g[1] = a - 3.0 * b + 10.0;
            }
            Kind::Osy => {
                let s = |v: f64| v * v;
                f[0] = -(25.0 * s(x[0] - 2.0) + s(x[1] - 2.0) + s(x[2] - 1.0) + s(x[3] - 4.0) + s(x[4] - 1.0));
                f[1] = x.iter().map(|v| v * v).sum();
                g[0] = 2.0 - x[0] - x[1];
                g[1] = x[0] + x[1] - 6.0;
                g[2] = x[1] - x[0] - 2.0;
                g[3] = x[0] - 3.0 * x[1] - 2.0;
                g[4] = s(x[2] - 3.0) + x[3] - 4.0;
                g[5] = 4.0 - s(x[4] - 3.0) - x[5];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sampled true fronts reproduce the normalised hypervolumes of docs/nsga2.md, which are
    /// given to 5 decimals: agreement within 1e-5 (rounding plus sampling error).
    #[test]
    fn true_fronts_reproduce_the_published_hypervolumes() {
        for name in TEST_PROBLEM_NAMES {
            let p = TestProblem::new(name).unwrap();
            let s = p.scorer();
            if let Some(hv) = p.published_true_hv() {
                assert!((s.true_hv - hv).abs() < 1e-5, "{name}: {} vs {hv}", s.true_hv);
            }
            // The samples themselves score within the staircase error of 1 (IGD on a thinned copy).
            let own = s.score(&s.front);
            assert!(
                own.hv_ratio <= 1.0 && own.hv_ratio > 1.0 - 1e-4,
                "{name}: {}",
                own.hv_ratio
            );
            println!("{name}: true hv {:.6}, {} points", s.true_hv, s.front.len());
        }
    }

    /// SRN's front has three pieces; the x1 = −2.5 line alone gives a lower ideal f1.
    #[test]
    fn srn_front_spans_three_pieces() {
        let s = TestProblem::new("srn").unwrap().scorer();
        // min f1 = 2 + 8.1 on the constraint line at x2 = 3.7; max f2 there is 2.61.
        assert!((s.ideal[0] - 10.1).abs() < 1e-6, "{:?}", s.ideal);
        assert!((s.nadir[1] - 2.61).abs() < 1e-3, "{:?}", s.nadir);
    }
}
