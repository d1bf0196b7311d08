//! Shear fits: Mohr–Coulomb (c, φ) and Janosi–Hanamoto K (docs/model.md §2, seed §2.2.2).

use super::lm::{Param, Transform, fit, require_points};
use super::{FitReport, FittedParam};
use crate::error::{DesignError, Result};
use nalgebra::{DMatrix, DVector};

/// One shear-box (or annular shear) test: peak shear strength τmax \[Pa\] at normal stress
/// σ \[Pa\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearPeakPoint {
    /// Normal stress σ \[Pa\], ≥ 0.
    pub normal_stress_pa: f64,
    /// Peak shear strength τmax \[Pa\], ≥ 0.
    pub shear_strength_pa: f64,
}

/// One reading of a shear stress–displacement curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearCurvePoint {
    /// Normal stress σ of the test \[Pa\], ≥ 0; it identifies the curve.
    pub normal_stress_pa: f64,
    /// Shear displacement j \[m\], ≥ 0.
    pub displacement_m: f64,
    /// Shear stress τ \[Pa\].
    pub shear_stress_pa: f64,
}

/// A fitted Mohr–Coulomb envelope.
#[derive(Debug, Clone, PartialEq)]
pub struct MohrCoulombFit {
    /// Cohesion c \[Pa\], ≥ 0.
    pub cohesion_pa: f64,
    /// Friction angle φ \[rad\], in (0, π/2).
    pub friction_angle_rad: f64,
    /// Whether c was fixed at 0 because the free fit gave c < 0 (see [`fit_mohr_coulomb`]).
    pub cohesion_fixed_at_zero: bool,
    /// Values, standard errors and goodness of fit: `cohesion_pa` \[Pa\] (absent when fixed)
    /// and `friction_angle_rad` \[rad\].
    pub report: FitReport,
}

/// The plateau of one shear curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShearCurve {
    /// Normal stress σ \[Pa\].
    pub normal_stress_pa: f64,
    /// Fitted shear strength τmax of this curve \[Pa\].
    pub shear_strength_pa: f64,
    /// Its standard error \[Pa\].
    pub std_error_pa: f64,
    /// Points on this curve.
    pub n_points: usize,
}

/// A fitted Janosi–Hanamoto modulus.
#[derive(Debug, Clone, PartialEq)]
pub struct JanosiFit {
    /// Shear deformation modulus K \[m\].
    pub modulus_m: f64,
    /// The fitted plateau of each curve, by ascending normal stress.
    pub curves: Vec<ShearCurve>,
    /// Values, standard errors and goodness of fit: `shear_modulus_m` \[m\] and one
    /// `shear_strength_pa@<σ>` \[Pa\] per curve.
    pub report: FitReport,
}

fn bad(what: &str, i: usize, field: &str, value: f64, reason: &str) -> DesignError {
    DesignError::BadValue {
        what: format!("{what}, point {}", i + 1),
        field: field.into(),
        value,
        reason: reason.into(),
    }
}

/// `value` of point `i` must be finite and ≥ 0.
fn non_negative(what: &str, i: usize, field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(bad(what, i, field, value, "must be finite and ≥ 0"))
    }
}

/// Sum of squared residuals of the line τ = c + t σ through the points (σ, τ).
fn line_ssr(normal_stress_pa: &[f64], strength_pa: &[f64], c: f64, t: f64) -> f64 {
    normal_stress_pa
        .iter()
        .zip(strength_pa)
        .map(|(s, v)| (v - c - t * s).powi(2))
        .sum()
}

/// The friction angle φ = atan t of a fitted slope t = tan φ, or an error naming the slope
/// and `reason` when it is not positive and finite.
fn friction_angle(what: &str, tan_friction: f64, reason: &str) -> Result<f64> {
    if tan_friction > 0.0 && tan_friction.is_finite() {
        Ok(tan_friction.atan())
    } else {
        Err(DesignError::BadValue {
            what: what.into(),
            field: "tan_friction".into(),
            value: tan_friction,
            reason: reason.into(),
        })
    }
}

/// The fitted friction angle from its slope t = tan φ and the slope's standard error:
/// dφ/dt = 1/(1 + t²).
fn friction_param(tan_friction: f64, std_error_tan: f64) -> FittedParam {
    FittedParam {
        name: "friction_angle_rad".into(),
        unit: "rad".into(),
        value: tan_friction.atan(),
        std_error: std_error_tan / (1.0 + tan_friction * tan_friction),
    }
}

/// Fit the Mohr–Coulomb envelope τmax = c + σ tan φ (seed eq. 6) by linear least squares of
/// the peak shear strength on the normal stress.
///
/// Standard errors: s² (XᵀX)⁻¹ with X = \[1, σ\] and s² = Σr²/(n − 2); φ = atan(tan φ) with
/// se(φ) = se(tan φ)/(1 + tan² φ) (delta method). Cohesion can't be negative, so when the
/// free line crosses the τ axis below zero the fit is redone through the origin (the
/// constrained least-squares optimum for c ≥ 0, since the problem is convex), c is fixed at
/// 0 and a note records the free fit. Needs at least 3 points at 2 or more normal stresses,
/// and a positive slope (φ > 0).
pub fn fit_mohr_coulomb(points: &[ShearPeakPoint]) -> Result<MohrCoulombFit> {
    let what = "shear strength (mohr-coulomb)";
    for (i, p) in points.iter().enumerate() {
        non_negative(what, i, "normal_stress_pa", p.normal_stress_pa)?;
        non_negative(what, i, "shear_strength_pa", p.shear_strength_pa)?;
    }
    require_points(what, points.len(), 2)?;
    let n = points.len() as f64;
    let x: Vec<f64> = points.iter().map(|p| p.normal_stress_pa).collect();
    let y: Vec<f64> = points.iter().map(|p| p.shear_strength_pa).collect();
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return Err(DesignError::Unidentifiable {
            what: what.into(),
            reason: format!(
                "all {} points have normal_stress_pa = {mx}; c and φ need tests at two or more normal stresses",
                points.len()
            ),
        });
    }
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ssr_of = |c: f64, t: f64| line_ssr(&x, &y, c, t);
    let phi_of = |t: f64| {
        friction_angle(
            what,
            t,
            "the shear strength does not rise with normal stress, so there is no friction angle in (0, 90°)",
        )
    };
    if intercept >= 0.0 {
        let ssr = ssr_of(intercept, slope);
        let s2 = ssr / (n - 2.0);
        let se_t = (s2 / sxx).sqrt();
        let se_c = (s2 * (1.0 / n + mx * mx / sxx)).sqrt();
        let phi = phi_of(slope)?;
        // corr(c, tan φ) = −x̄ / √(x̄² + sxx/n) for a straight line; the sign is unchanged by
        // the monotone map tan φ → φ.
        let r = -mx / (mx * mx + sxx / n).sqrt();
        let params = vec![
            FittedParam {
                name: "cohesion_pa".into(),
                unit: "Pa".into(),
                value: intercept,
                std_error: se_c,
            },
            friction_param(slope, se_t),
        ];
        let report = FitReport::new(
            what,
            params,
            &y,
            ssr,
            0,
            DMatrix::from_row_slice(2, 2, &[1.0, r, r, 1.0]),
        );
        Ok(MohrCoulombFit {
            cohesion_pa: intercept,
            friction_angle_rad: phi,
            cohesion_fixed_at_zero: false,
            report,
        })
    } else {
        let sxx0: f64 = x.iter().map(|v| v * v).sum();
        let t = x.iter().zip(&y).map(|(a, b)| a * b).sum::<f64>() / sxx0;
        let ssr = ssr_of(0.0, t);
        let se_t = (ssr / (n - 1.0) / sxx0).sqrt();
        let phi = phi_of(t)?;
        let mut report = FitReport::new(what, vec![friction_param(t, se_t)], &y, ssr, 0, DMatrix::identity(1, 1));
        report.notes.push(format!(
            "the free line gave cohesion_pa = {intercept:.4} < 0; cohesion fixed at 0 and the line refitted through the origin"
        ));
        Ok(MohrCoulombFit {
            cohesion_pa: 0.0,
            friction_angle_rad: phi,
            cohesion_fixed_at_zero: true,
            report,
        })
    }
}

/// Fit the Janosi–Hanamoto law τ = τmax,i (1 − e^(−j/K)) (seed eq. 7) to shear
/// stress–displacement curves at one or more normal stresses σᵢ, by Levenberg–Marquardt.
///
/// Parameters: one modulus K > 0 \[m\] shared by all curves, and one plateau τmax,i > 0
/// \[Pa\] per curve, all through a log transform. The plateaus are fitted per curve rather
/// than taken from a Mohr–Coulomb line: each curve's plateau is measured in that very test,
/// and taking it from a separate peak-strength fit would carry that fit's error into K
/// without showing it in K's standard error. The fitted plateaus against σᵢ give a
/// Mohr–Coulomb envelope in their own right ([`JanosiFit::mohr_coulomb`]). Curves are told
/// apart by their exact normal stress. Starting values: τmax,i = the largest stress of the
/// curve; K = the mean displacement at which each curve first reaches 63.2 % of it.
pub fn fit_janosi_hanamoto(points: &[ShearCurvePoint]) -> Result<JanosiFit> {
    let what = "shear stress-displacement (janosi-hanamoto)";
    for (i, p) in points.iter().enumerate() {
        non_negative(what, i, "normal_stress_pa", p.normal_stress_pa)?;
        non_negative(what, i, "displacement_m", p.displacement_m)?;
        if !p.shear_stress_pa.is_finite() {
            return Err(bad(what, i, "shear_stress_pa", p.shear_stress_pa, "must be finite"));
        }
    }
    let mut sigmas: Vec<f64> = points.iter().map(|p| p.normal_stress_pa).collect();
    sigmas.sort_by(f64::total_cmp);
    sigmas.dedup();
    require_points(what, points.len(), 1 + sigmas.len())?;
    let curve_of: Vec<usize> = points
        .iter()
        .map(|p| sigmas.partition_point(|&s| s < p.normal_stress_pa))
        .collect();
    let mut tau0 = Vec::with_capacity(sigmas.len());
    let mut k_starts = Vec::new();
    for (ci, &s) in sigmas.iter().enumerate() {
        let mut pts: Vec<&ShearCurvePoint> = points
            .iter()
            .zip(&curve_of)
            .filter(|(_, c)| **c == ci)
            .map(|(p, _)| p)
            .collect();
        pts.sort_by(|a, b| a.displacement_m.total_cmp(&b.displacement_m));
        let tmax = pts.iter().fold(0.0_f64, |m, p| m.max(p.shear_stress_pa));
        if tmax.is_nan() || tmax <= 0.0 {
            return Err(DesignError::Unidentifiable {
                what: what.into(),
                reason: format!("the curve at normal_stress_pa = {s} has no positive shear stress"),
            });
        }
        tau0.push(tmax);
        if let Some(p) = pts
            .iter()
            .find(|p| p.shear_stress_pa >= 0.632 * tmax && p.displacement_m > 0.0)
        {
            k_starts.push(p.displacement_m);
        }
    }
    let jmax = points.iter().fold(0.0_f64, |m, p| m.max(p.displacement_m));
    let k0 = if k_starts.is_empty() {
        0.2 * jmax.max(1e-3)
    } else {
        k_starts.iter().sum::<f64>() / k_starts.len() as f64
    };
    let mut params = vec![Param {
        name: "shear_modulus_m".into(),
        unit: "m",
        transform: Transform::Log,
    }];
    params.extend(sigmas.iter().map(|s| Param {
        name: format!("shear_strength_pa@{s}"),
        unit: "Pa",
        transform: Transform::Log,
    }));
    let mut theta0 = vec![k0];
    theta0.extend(&tau0);
    let y: Vec<f64> = points.iter().map(|p| p.shear_stress_pa).collect();
    let model = |t: &[f64], i: usize, g: &mut [f64]| {
        let (j, c) = (points[i].displacement_m, curve_of[i]);
        let (k, tm) = (t[0], t[1 + c]);
        let e = (-j / k).exp();
        g.fill(0.0);
        g[0] = -tm * e * j / (k * k);
        g[1 + c] = 1.0 - e;
        tm * (1.0 - e)
    };
    let report = fit(what, &params, &theta0, &y, &model)?;
    let curves = sigmas
        .iter()
        .enumerate()
        .map(|(ci, &s)| ShearCurve {
            normal_stress_pa: s,
            shear_strength_pa: report.params[1 + ci].value,
            std_error_pa: report.params[1 + ci].std_error,
            n_points: curve_of.iter().filter(|&&c| c == ci).count(),
        })
        .collect();
    Ok(JanosiFit {
        modulus_m: report.params[0].value,
        curves,
        report,
    })
}

impl JanosiFit {
    /// The Mohr–Coulomb envelope τmax = c + σ tan φ of the fitted plateaus (σᵢ, τmax,i), by
    /// generalised least squares with the plateaus' covariance V from this fit:
    /// β = (XᵀV⁻¹X)⁻¹XᵀV⁻¹τ, Cov(β) = (XᵀV⁻¹X)⁻¹ (Aitken; Bates & Watts 1988, §1.2). The
    /// plateaus are estimates with known errors, so the standard errors are propagated
    /// from them rather than from the scatter of a handful of points. As in
    /// [`fit_mohr_coulomb`], a negative intercept fixes c at 0. Needs three or more curves
    /// (the degrees of freedom left are reported).
    pub fn mohr_coulomb(&self) -> Result<MohrCoulombFit> {
        let what = "shear strength (mohr-coulomb, from the shear-curve plateaus)";
        let m = self.curves.len();
        require_points(what, m, 2)?;
        let x: Vec<f64> = self.curves.iter().map(|c| c.normal_stress_pa).collect();
        let y: Vec<f64> = self.curves.iter().map(|c| c.shear_strength_pa).collect();
        let v = DMatrix::from_fn(m, m, |a, b| {
            self.report.correlation[(1 + a, 1 + b)] * self.curves[a].std_error_pa * self.curves[b].std_error_pa
        });
        let w = v.try_inverse().ok_or_else(|| DesignError::Unidentifiable {
            what: what.into(),
            reason: "the plateaus' covariance is singular".into(),
        })?;
        let gls = |cols: usize| -> Option<(DVector<f64>, DMatrix<f64>)> {
            let xm = DMatrix::from_fn(m, cols, |i, k| if cols == 2 && k == 0 { 1.0 } else { x[i] });
            let a = xm.transpose() * &w * &xm;
            let ai = a.try_inverse()?;
            let beta = &ai * xm.transpose() * &w * DVector::from_column_slice(&y);
            Some((beta, ai))
        };
        let (beta, cov) = gls(2).ok_or_else(|| DesignError::Unidentifiable {
            what: what.into(),
            reason: format!(
                "all curves are at normal_stress_pa = {}; c and φ need two or more",
                x[0]
            ),
        })?;
        let phi_of = |t: f64| friction_angle(what, t, "the plateaus do not rise with normal stress");
        let ssr_of = |c: f64, t: f64| line_ssr(&x, &y, c, t);
        let note = "standard errors propagated from the plateaus' covariance (generalised least squares)".to_string();
        if beta[0] >= 0.0 {
            let (c, t) = (beta[0], beta[1]);
            let phi = phi_of(t)?;
            let r = cov[(0, 1)] / (cov[(0, 0)] * cov[(1, 1)]).sqrt();
            let params = vec![
                FittedParam {
                    name: "cohesion_pa".into(),
                    unit: "Pa".into(),
                    value: c,
                    std_error: cov[(0, 0)].sqrt(),
                },
                friction_param(t, cov[(1, 1)].sqrt()),
            ];
            let mut report = FitReport::new(
                what,
                params,
                &y,
                ssr_of(c, t),
                0,
                DMatrix::from_row_slice(2, 2, &[1.0, r, r, 1.0]),
            );
            report.notes.push(note);
            Ok(MohrCoulombFit {
                cohesion_pa: c,
                friction_angle_rad: phi,
                cohesion_fixed_at_zero: false,
                report,
            })
        } else {
            let free_c = beta[0];
            let (beta, cov) = gls(1).ok_or_else(|| DesignError::Unidentifiable {
                what: what.into(),
                reason: "all curves are at zero normal stress".into(),
            })?;
            let t = beta[0];
            let phi = phi_of(t)?;
            let mut report = FitReport::new(
                what,
                vec![friction_param(t, cov[(0, 0)].sqrt())],
                &y,
                ssr_of(0.0, t),
                0,
                DMatrix::identity(1, 1),
            );
            report.notes.push(note);
            report.notes.push(format!(
                "the free line gave cohesion_pa = {free_c:.4} < 0; cohesion fixed at 0 and the line refitted through the origin"
            ));
            Ok(MohrCoulombFit {
                cohesion_pa: 0.0,
                friction_angle_rad: phi,
                cohesion_fixed_at_zero: true,
                report,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_mohr_coulomb_line_is_recovered() {
        let (c, phi) = (1999.99_f64, 41.55_f64.to_radians());
        let pts: Vec<ShearPeakPoint> = (1..=6)
            .map(|i| {
                let s = i as f64 * 5e3;
                ShearPeakPoint {
                    normal_stress_pa: s,
                    shear_strength_pa: c + s * phi.tan(),
                }
            })
            .collect();
        let f = fit_mohr_coulomb(&pts).unwrap();
        assert!(
            (f.cohesion_pa - c).abs() < 1e-6 && (f.friction_angle_rad - phi).abs() < 1e-12,
            "{f:?}"
        );
        assert!(!f.cohesion_fixed_at_zero);
    }

    #[test]
    fn negative_intercept_fixes_cohesion_at_zero() {
        // τ = 0.7 σ − 100 Pa: the free line has c < 0; the constrained fit goes through 0.
        let pts: Vec<ShearPeakPoint> = (1..=5)
            .map(|i| ShearPeakPoint {
                normal_stress_pa: i as f64 * 1e3,
                shear_strength_pa: 0.7 * i as f64 * 1e3 - 100.0,
            })
            .collect();
        let f = fit_mohr_coulomb(&pts).unwrap();
        assert!(f.cohesion_fixed_at_zero && f.cohesion_pa == 0.0);
        assert_eq!(f.report.params.len(), 1);
        assert!(f.report.notes[0].contains("cohesion fixed at 0"));
        // Through-origin slope Σστ/Σσ² = 0.7 − 100·15e3/55e6.
        let t: f64 = 0.7 - 100.0 * 15e3 / 55e6;
        assert!((f.friction_angle_rad - t.atan()).abs() < 1e-12);
    }

    #[test]
    fn one_normal_stress_is_unidentifiable() {
        let pts = vec![
            ShearPeakPoint {
                normal_stress_pa: 1e4,
                shear_strength_pa: 9e3,
            };
            4
        ];
        let e = fit_mohr_coulomb(&pts).unwrap_err().to_string();
        assert!(e.contains("two or more normal stresses"), "{e}");
    }

    #[test]
    fn exact_janosi_curves_are_recovered() {
        let k = 0.0017;
        let mut pts = Vec::new();
        for s in [5e3, 1e4, 2e4] {
            let tm = 2000.0 + s * 0.886;
            for i in 0..=30 {
                let j = i as f64 * 5e-4;
                pts.push(ShearCurvePoint {
                    normal_stress_pa: s,
                    displacement_m: j,
                    shear_stress_pa: tm * (1.0 - (-j / k).exp()),
                });
            }
        }
        let f = fit_janosi_hanamoto(&pts).unwrap();
        assert!((f.modulus_m - k).abs() < 1e-9, "{f:?}");
        assert_eq!(f.curves.len(), 3);
        assert!((f.curves[2].shear_strength_pa - (2000.0 + 2e4 * 0.886)).abs() < 1e-4);
        let mc = f.mohr_coulomb().unwrap();
        assert!((mc.cohesion_pa - 2000.0).abs() < 1e-3, "{mc:?}");
    }

    #[test]
    fn negative_displacement_is_refused() {
        let pts = [ShearCurvePoint {
            normal_stress_pa: 1e4,
            displacement_m: -1e-3,
            shear_stress_pa: 10.0,
        }; 4];
        let e = fit_janosi_hanamoto(&pts).unwrap_err().to_string();
        assert!(e.contains("displacement_m = -0.001"), "{e}");
    }
}
