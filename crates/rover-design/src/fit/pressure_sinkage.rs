//! Pressure–sinkage fits: lumped, Bekker and Reece (docs/model.md §2, seed §2.2.1).

use super::FitReport;
use super::lm::{Param, Transform, fit, require_points};
use crate::error::{DesignError, Result};
use rover_physics::soil::PressureSinkage;

/// One bevameter reading: plate width b \[m\], sinkage z \[m\], pressure σ \[Pa\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlatePoint {
    /// Plate width b (the smaller dimension of a rectangular plate, or the radius of a
    /// circular plate, as Bekker uses it) \[m\], > 0.
    pub width_m: f64,
    /// Sinkage z \[m\], ≥ 0.
    pub sinkage_m: f64,
    /// Pressure σ \[Pa\], ≥ 0.
    pub pressure_pa: f64,
}

/// A fitted pressure–sinkage law with its report.
#[derive(Debug, Clone, PartialEq)]
pub struct PressureSinkageFit {
    /// The law with the fitted values.
    pub law: PressureSinkage,
    /// Values, standard errors and goodness of fit.
    pub report: FitReport,
}

/// The distinct plate widths of the data \[m\], ascending.
pub fn plate_widths(points: &[PlatePoint]) -> Vec<f64> {
    let mut w: Vec<f64> = points.iter().map(|p| p.width_m).collect();
    w.sort_by(f64::total_cmp);
    w.dedup();
    w
}

fn validate(what: &str, points: &[PlatePoint]) -> Result<()> {
    for (i, p) in points.iter().enumerate() {
        let bad = |field: &str, value: f64, reason: &str| DesignError::BadValue {
            what: format!("{what}, point {}", i + 1),
            field: field.into(),
            value,
            reason: reason.into(),
        };
        if !(p.width_m.is_finite() && p.width_m > 0.0) {
            return Err(bad("plate_width_m", p.width_m, "must be finite and > 0"));
        }
        if !(p.sinkage_m.is_finite() && p.sinkage_m >= 0.0) {
            return Err(bad("sinkage_m", p.sinkage_m, "must be finite and ≥ 0"));
        }
        if !(p.pressure_pa.is_finite() && p.pressure_pa >= 0.0) {
            return Err(bad("pressure_pa", p.pressure_pa, "must be finite and ≥ 0"));
        }
    }
    Ok(())
}

fn require_widths(what: &str, law: &str, points: &[PlatePoint]) -> Result<Vec<f64>> {
    let w = plate_widths(points);
    if w.len() < 2 {
        return Err(DesignError::Unidentifiable {
            what: what.into(),
            reason: format!(
                "all {} points have plate_width_m = {} m; the {law} law needs two or more plate widths \
                 to separate its cohesive and frictional moduli (fit the lumped law to a single plate)",
                points.len(),
                w.first().copied().unwrap_or(f64::NAN)
            ),
        });
    }
    Ok(w)
}

/// Least-squares line y = a + b x; `None` with fewer than two distinct x.
fn line(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len() as f64;
    if x.len() < 2 {
        return None;
    }
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    (sxx > 0.0).then(|| {
        let b = sxy / sxx;
        (my - b * mx, b)
    })
}

/// Starting values from the log–log line ln σ = ln k + n ln z over the points with z, σ > 0.
fn loglog(points: &[PlatePoint]) -> Option<(f64, f64)> {
    let (x, y): (Vec<f64>, Vec<f64>) = points
        .iter()
        .filter(|p| p.sinkage_m > 0.0 && p.pressure_pa > 0.0)
        .map(|p| (p.sinkage_m.ln(), p.pressure_pa.ln()))
        .unzip();
    line(&x, &y).filter(|(_, n)| *n > 0.0).map(|(a, n)| (a.exp(), n))
}

/// Starting exponent n over all plates and the modulus k_b of each plate at that exponent
/// (k_b = exp(mean(ln σ − n ln z))).
fn per_plate_moduli(points: &[PlatePoint], widths: &[f64]) -> (f64, Vec<f64>) {
    let ns: Vec<f64> = widths
        .iter()
        .filter_map(|&b| {
            let pts: Vec<PlatePoint> = points.iter().copied().filter(|p| p.width_m == b).collect();
            loglog(&pts).map(|(_, n)| n)
        })
        .collect();
    let n0 = if ns.is_empty() {
        1.0
    } else {
        (ns.iter().sum::<f64>() / ns.len() as f64).clamp(0.05, 2.95)
    };
    let ks = widths
        .iter()
        .map(|&b| {
            let v: Vec<f64> = points
                .iter()
                .filter(|p| p.width_m == b && p.sinkage_m > 0.0 && p.pressure_pa > 0.0)
                .map(|p| p.pressure_pa.ln() - n0 * p.sinkage_m.ln())
                .collect();
            if v.is_empty() {
                f64::NAN
            } else {
                (v.iter().sum::<f64>() / v.len() as f64).exp()
            }
        })
        .collect();
    (n0, ks)
}

/// z^n and ln z, with z^n ln z → 0 as z → 0 (n > 0).
#[inline]
fn pow_ln(z: f64, n: f64) -> (f64, f64) {
    if z > 0.0 { (z.powf(n), z.ln()) } else { (0.0, 0.0) }
}

/// Fit the lumped law σ = keq zⁿ (seed eq. 5, read as the KLS-1 preset reads it) by
/// Levenberg–Marquardt on the pressure residuals.
///
/// Parameters: keq > 0 \[N m^-(n+2)\] and n > 0 \[-\], both through a log transform. The law
/// has no width term, so points of several plates are pooled. Starting values: the log–log
/// line through the points with z, σ > 0. Needs at least 3 points.
pub fn fit_lumped(points: &[PlatePoint]) -> Result<PressureSinkageFit> {
    let what = "pressure-sinkage (lumped)";
    validate(what, points)?;
    require_points(what, points.len(), 2)?;
    let (k0, n0) = loglog(points).unwrap_or_else(|| {
        let zmax = points.iter().fold(0.0_f64, |m, p| m.max(p.sinkage_m)).max(1e-3);
        let smax = points.iter().fold(0.0_f64, |m, p| m.max(p.pressure_pa)).max(1.0);
        (smax / zmax, 1.0)
    });
    let params = [
        param("keq", "N m^-(n+2)", Transform::Log),
        param("n", "-", Transform::Log),
    ];
    let y: Vec<f64> = points.iter().map(|p| p.pressure_pa).collect();
    let model = |t: &[f64], i: usize, g: &mut [f64]| {
        let (zn, lnz) = pow_ln(points[i].sinkage_m, t[1]);
        g[0] = zn;
        g[1] = t[0] * zn * lnz;
        t[0] * zn
    };
    let report = fit(what, &params, &[k0, n0.min(2.9)], &y, &model)?;
    let law = PressureSinkage::Lumped {
        keq: report.params[0].value,
        n: report.params[1].value,
    };
    Ok(PressureSinkageFit { law, report })
}

/// Fit the Bekker law σ = (kc/b + kφ) zⁿ to plates of two or more widths by
/// Levenberg–Marquardt on the pressure residuals (Bekker, *Introduction to Terrain–Vehicle
/// Systems*, 1969; Wong, *Theory of Ground Vehicles*, 4th ed., §2.4.1).
///
/// Parameters: kc \[N m^-(n+1)\] untransformed (it may come out negative, docs/model.md §2),
/// kφ > 0 \[N m^-(n+2)\] and n > 0 \[-\] through a log transform. Starting values: the
/// classical two-step method (a log–log line per plate for n and k_b, then the line
/// k_b = kc/b + kφ). With a single width kc and kφ can't be separated, and this refuses.
pub fn fit_bekker(points: &[PlatePoint]) -> Result<PressureSinkageFit> {
    let what = "pressure-sinkage (bekker)";
    validate(what, points)?;
    let widths = require_widths(what, "Bekker", points)?;
    require_points(what, points.len(), 3)?;
    let (n0, ks) = per_plate_moduli(points, &widths);
    let (inv_b, kb): (Vec<f64>, Vec<f64>) = widths
        .iter()
        .zip(&ks)
        .filter(|(_, k)| k.is_finite())
        .map(|(b, k)| (1.0 / b, *k))
        .unzip();
    let b_mean = widths.iter().sum::<f64>() / widths.len() as f64;
    let (mut kphi0, mut kc0) = line(&inv_b, &kb).unwrap_or((f64::NAN, 0.0));
    if kphi0.is_nan() || kphi0 <= 0.0 {
        kphi0 = kb.iter().sum::<f64>() / kb.len().max(1) as f64;
        kc0 = 0.0;
    }
    if kphi0.is_nan() || kphi0 <= 0.0 {
        kphi0 = 1e6;
    }
    if kc0 == 0.0 {
        // A scale for the solver's kc variable: 1 % of the frictional term, in kc's units.
        kc0 = 1e-2 * kphi0 * b_mean;
    }
    let params = [
        param("kc", "N m^-(n+1)", Transform::Linear),
        param("kphi", "N m^-(n+2)", Transform::Log),
        param("n", "-", Transform::Log),
    ];
    let y: Vec<f64> = points.iter().map(|p| p.pressure_pa).collect();
    let model = |t: &[f64], i: usize, g: &mut [f64]| {
        let p = points[i];
        let (zn, lnz) = pow_ln(p.sinkage_m, t[2]);
        let k = t[0] / p.width_m + t[1];
        g[0] = zn / p.width_m;
        g[1] = zn;
        g[2] = k * zn * lnz;
        k * zn
    };
    let report = fit(what, &params, &[kc0, kphi0, n0], &y, &model)?;
    let law = PressureSinkage::Bekker {
        kc: report.params[0].value,
        kphi: report.params[1].value,
        n: report.params[2].value,
    };
    Ok(PressureSinkageFit { law, report })
}

/// Fit the Reece law σ = (c k'c + γ b k'φ)(z/b)ⁿ to plates of two or more widths, for a
/// known cohesion c \[Pa\] > 0 and unit weight γ = ρ g \[N m⁻³\] > 0 (Reece, Proc. IMechE
/// 180(2A), 1965; Wong, *Theory of Ground Vehicles*, 4th ed., eq. 2.56).
///
/// Parameters: k'c > 0, k'φ > 0 and n > 0 \[-\], all through a log transform. Starting
/// values: a log–log line per plate for n, then the line k_b bⁿ = c k'c + γ k'φ b. Like
/// Bekker's, the two moduli can only be separated with two or more widths; with c = 0 k'c
/// has no effect and this refuses.
pub fn fit_reece(points: &[PlatePoint], cohesion_pa: f64, unit_weight_n_m3: f64) -> Result<PressureSinkageFit> {
    let what = "pressure-sinkage (reece)";
    for (field, v) in [("cohesion_pa", cohesion_pa), ("unit_weight_n_m3", unit_weight_n_m3)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(DesignError::BadValue {
                what: what.into(),
                field: field.into(),
                value: v,
                reason: "must be finite and > 0 for the Reece law to separate k'c and k'φ".into(),
            });
        }
    }
    validate(what, points)?;
    let widths = require_widths(what, "Reece", points)?;
    require_points(what, points.len(), 3)?;
    let (n0, ks) = per_plate_moduli(points, &widths);
    let (b, kbn): (Vec<f64>, Vec<f64>) = widths
        .iter()
        .zip(&ks)
        .filter(|(_, k)| k.is_finite())
        .map(|(&b, &k)| (b, k * b.powf(n0)))
        .unzip();
    let mean = kbn.iter().sum::<f64>() / kbn.len().max(1) as f64;
    let (a, s) = line(&b, &kbn).unwrap_or((f64::NAN, f64::NAN));
    // Log-transformed parameters need positive starts; where the line gives a non-positive
    // term, start it at a tenth of the mean modulus (the solver moves it from there).
    let b_mean = widths.iter().sum::<f64>() / widths.len() as f64;
    let a0 = if a > 0.0 { a } else { 0.1 * mean.max(1.0) };
    let s0 = if s > 0.0 { s } else { 0.1 * mean.max(1.0) / b_mean };
    let params = [
        param("kc_prime", "-", Transform::Log),
        param("kphi_prime", "-", Transform::Log),
        param("n", "-", Transform::Log),
    ];
    let y: Vec<f64> = points.iter().map(|p| p.pressure_pa).collect();
    let (c, gamma) = (cohesion_pa, unit_weight_n_m3);
    let model = |t: &[f64], i: usize, g: &mut [f64]| {
        let p = points[i];
        let (zbn, ln_zb) = pow_ln(p.sinkage_m / p.width_m, t[2]);
        let k = c * t[0] + gamma * p.width_m * t[1];
        g[0] = c * zbn;
        g[1] = gamma * p.width_m * zbn;
        g[2] = k * zbn * ln_zb;
        k * zbn
    };
    let report = fit(what, &params, &[a0 / c, s0 / gamma, n0], &y, &model)?;
    let law = PressureSinkage::Reece {
        kc_prime: report.params[0].value,
        kphi_prime: report.params[1].value,
        n: report.params[2].value,
    };
    Ok(PressureSinkageFit { law, report })
}

fn param(name: &str, unit: &'static str, transform: Transform) -> Param {
    Param {
        name: name.into(),
        unit,
        transform,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact(law: PressureSinkage, widths: &[f64], c: f64, gamma: f64) -> Vec<PlatePoint> {
        let mut v = Vec::new();
        for &b in widths {
            for i in 1..=20 {
                let z = i as f64 * 1.5e-3;
                v.push(PlatePoint {
                    width_m: b,
                    sinkage_m: z,
                    pressure_pa: law.pressure(z, b, c, gamma),
                });
            }
        }
        v
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    // Noise-free data must be reproduced to solver precision: a tolerance of 1e-6 relative
    // is far above the LM termination tolerance (~1e-8 relative in the parameters).
    #[test]
    fn exact_lumped_data_are_recovered() {
        let law = PressureSinkage::Lumped {
            keq: 1.1453e6,
            n: 0.5425,
        };
        let f = fit_lumped(&exact(law, &[0.1], 0.0, 0.0)).unwrap();
        let PressureSinkage::Lumped { keq, n } = f.law else {
            panic!()
        };
        assert!(close(keq, 1.1453e6, 1e-6) && close(n, 0.5425, 1e-6), "{f:?}");
        assert!(f.report.rmse < 1e-3 && f.report.r_squared > 1.0 - 1e-12);
        assert_eq!((f.report.n_points, f.report.dof), (20, 18));
    }

    #[test]
    fn exact_bekker_data_with_negative_kc_are_recovered() {
        let law = PressureSinkage::Bekker {
            kc: -44.06e3,
            kphi: 3581.8e3,
            n: 1.2594,
        };
        let f = fit_bekker(&exact(law, &[0.03, 0.06, 0.1], 0.0, 0.0)).unwrap();
        let PressureSinkage::Bekker { kc, kphi, n } = f.law else {
            panic!()
        };
        assert!(
            close(kc, -44.06e3, 1e-6) && close(kphi, 3581.8e3, 1e-6) && close(n, 1.2594, 1e-6),
            "{f:?}"
        );
    }

    #[test]
    fn exact_reece_data_are_recovered() {
        let law = PressureSinkage::Reece {
            kc_prime: 8.2,
            kphi_prime: 55.0,
            n: 0.9,
        };
        let (c, g) = (170.0, 1520.0 * 9.81);
        let f = fit_reece(&exact(law, &[0.03, 0.06, 0.1], c, g), c, g).unwrap();
        let PressureSinkage::Reece {
            kc_prime,
            kphi_prime,
            n,
        } = f.law
        else {
            panic!()
        };
        assert!(
            close(kc_prime, 8.2, 1e-6) && close(kphi_prime, 55.0, 1e-6) && close(n, 0.9, 1e-6),
            "{f:?}"
        );
    }

    #[test]
    fn a_single_plate_width_is_refused_for_bekker_and_reece() {
        let law = PressureSinkage::Lumped { keq: 1e6, n: 1.0 };
        let pts = exact(law, &[0.1], 0.0, 0.0);
        let e = fit_bekker(&pts).unwrap_err().to_string();
        assert!(e.contains("plate_width_m = 0.1") && e.contains("two or more"), "{e}");
        assert!(
            fit_reece(&pts, 100.0, 1e4)
                .unwrap_err()
                .to_string()
                .contains("two or more")
        );
    }

    #[test]
    fn fewer_points_than_parameters_plus_one_are_refused() {
        let pts = [
            PlatePoint {
                width_m: 0.1,
                sinkage_m: 0.01,
                pressure_pa: 1e4,
            },
            PlatePoint {
                width_m: 0.05,
                sinkage_m: 0.02,
                pressure_pa: 2e4,
            },
        ];
        let e = fit_bekker(&pts).unwrap_err().to_string();
        assert!(e.contains("2 data points for 3 parameters"), "{e}");
        let e = fit_lumped(&pts).unwrap_err().to_string();
        assert!(e.contains("2 data points for 2 parameters"), "{e}");
    }

    #[test]
    fn negative_pressure_is_refused_with_the_point() {
        let mut pts = exact(PressureSinkage::Lumped { keq: 1e6, n: 1.0 }, &[0.1], 0.0, 0.0);
        pts[4].pressure_pa = -3.0;
        let e = fit_lumped(&pts).unwrap_err().to_string();
        assert!(e.contains("point 5") && e.contains("pressure_pa = -3"), "{e}");
    }

    #[test]
    fn reece_needs_a_positive_cohesion() {
        let pts = exact(PressureSinkage::Lumped { keq: 1e6, n: 1.0 }, &[0.05, 0.1], 0.0, 0.0);
        let e = fit_reece(&pts, 0.0, 1e4).unwrap_err().to_string();
        assert!(e.contains("cohesion_pa = 0"), "{e}");
    }
}
