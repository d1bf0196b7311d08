//! Calibration of the wheel–soil model to single-wheel test data (seed §5.2.2, docs/model.md §6).
//!
//! The seed finds that its model overpredicts drawbar pull and torque against its testbed and
//! names calibration as the remedy. Here chosen parameters of the soil and of the contact
//! model are fitted by Levenberg–Marquardt to measured sinkage, drawbar pull and torque at
//! known wheel geometry, load and slip. Each measurement is one residual,
//! wq (model − measured)/sq, where sq is the root-mean-square of the measured values of that
//! quantity (so that millimetres of sinkage and newtons of pull weigh alike) and wq the
//! user's weight. Jacobians are by forward differences on the model (each model value is one
//! load-equilibrium solve). Standard errors come from the Jacobian at the solution (see
//! [`crate::fit`]).
//!
//! Calibration must not overfit silently: it refuses more parameters than measurements
//! (one degree of freedom at least), reports the degrees of freedom, and warns when the
//! Jacobian is near-singular (a parameter the data barely determine); a singular Jacobian is
//! an error naming the parameters.

use crate::error::{DesignError, Result};
use crate::fit::FitReport;
use crate::fit::lm::{Model, Param, Transform, fit};
use nalgebra::{DMatrix, SymmetricEigen};
use rover_physics::soil::{PressureSinkage, Soil, SoilParams};
use rover_physics::wheel::{ContactParams, Grousers, WheelGeometry, WheelTerrain};

/// One single-wheel test: the wheel, the operating point and what was measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TestPoint {
    /// Rim radius \[m\].
    pub radius_m: f64,
    /// Width \[m\].
    pub width_m: f64,
    /// Grouser count.
    pub grousers: u32,
    /// Grouser height \[m\].
    pub grouser_height_m: f64,
    /// Normal load \[N\].
    pub load_n: f64,
    /// Slip ratio \[-\].
    pub slip: f64,
    /// Measured sinkage \[m\].
    pub sinkage_m: Option<f64>,
    /// Measured drawbar pull \[N\].
    pub drawbar_pull_n: Option<f64>,
    /// Measured driving torque \[N m\].
    pub torque_nm: Option<f64>,
}

/// A measured quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Sinkage \[m\].
    Sinkage,
    /// Drawbar pull \[N\].
    DrawbarPull,
    /// Driving torque \[N m\].
    Torque,
}

impl Quantity {
    /// All quantities, in table order.
    pub const ALL: [Quantity; 3] = [Quantity::Sinkage, Quantity::DrawbarPull, Quantity::Torque];

    /// Output name with unit.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Sinkage => "sinkage_m",
            Quantity::DrawbarPull => "drawbar_pull_n",
            Quantity::Torque => "torque_nm",
        }
    }

    fn measured(self, p: &TestPoint) -> Option<f64> {
        match self {
            Quantity::Sinkage => p.sinkage_m,
            Quantity::DrawbarPull => p.drawbar_pull_n,
            Quantity::Torque => p.torque_nm,
        }
    }
}

/// A model parameter that calibration can fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CalibParam {
    /// a0 of θm = (a0 + a1 λ) θf.
    A0,
    /// a1 of θm = (a0 + a1 λ) θf.
    A1,
    /// Cohesion c \[Pa\].
    Cohesion,
    /// Friction angle φ \[deg in reports, rad inside\].
    FrictionAngle,
    /// Janosi–Hanamoto K (Kx = Ky) \[m\].
    ShearModulus,
    /// Sinkage exponent n0.
    SinkageExponent,
    /// Slip-sinkage coefficient n1 of n = n0 + n1 λ (Ding et al. 2011).
    SlipSinkageN1,
    /// The pressure–sinkage modulus: keq (lumped), kφ (Bekker) or k'φ (Reece).
    Modulus,
    /// Rebound ratio κ.
    Rebound,
}

impl CalibParam {
    /// Parse a name as given to `--fit`: a0, a1, c, phi, K, n, n1, k (or keq, kphi), rebound.
    pub fn parse(name: &str) -> Result<CalibParam> {
        Ok(match name.trim() {
            "a0" => CalibParam::A0,
            "a1" => CalibParam::A1,
            "c" | "cohesion" => CalibParam::Cohesion,
            "phi" => CalibParam::FrictionAngle,
            "K" | "k_shear" => CalibParam::ShearModulus,
            "n" | "n0" => CalibParam::SinkageExponent,
            "n1" => CalibParam::SlipSinkageN1,
            "k" | "keq" | "kphi" | "kphi_prime" => CalibParam::Modulus,
            "rebound" | "kappa" => CalibParam::Rebound,
            other => {
                return Err(DesignError::Inconsistent {
                    field: "calibration: --fit".into(),
                    reason: format!(
                        "unknown parameter '{other}'; valid: a0, a1, c, phi, K, n, n1, k (keq/kphi), rebound"
                    ),
                });
            }
        })
    }

    /// Name and unit in reports.
    pub fn label(self, soil: &Soil) -> (&'static str, &'static str) {
        match self {
            CalibParam::A0 => ("a0", "-"),
            CalibParam::A1 => ("a1", "-"),
            CalibParam::Cohesion => ("cohesion_pa", "Pa"),
            CalibParam::FrictionAngle => ("friction_angle_deg", "deg"),
            CalibParam::ShearModulus => ("shear_modulus_m", "m"),
            CalibParam::SinkageExponent => ("n", "-"),
            CalibParam::SlipSinkageN1 => ("slip_sinkage_n1", "-"),
            CalibParam::Modulus => match soil.pressure_sinkage() {
                PressureSinkage::Lumped { .. } => ("keq", "N m^-(n+2)"),
                PressureSinkage::Bekker { .. } => ("kphi", "N m^-(n+2)"),
                PressureSinkage::Reece { .. } => ("kphi_prime", "-"),
            },
            CalibParam::Rebound => ("rebound_ratio", "-"),
        }
    }

    fn transform(self) -> Transform {
        match self {
            CalibParam::A1 | CalibParam::SlipSinkageN1 | CalibParam::Rebound => Transform::Linear,
            _ => Transform::Log,
        }
    }

    /// The current value in report units (degrees for φ).
    pub fn get(self, soil: &SoilParams, contact: &ContactParams) -> f64 {
        match self {
            CalibParam::A0 => contact.a0,
            CalibParam::A1 => contact.a1,
            CalibParam::Cohesion => soil.cohesion_pa,
            CalibParam::FrictionAngle => soil.friction_angle_rad.to_degrees(),
            CalibParam::ShearModulus => soil.shear_modulus_x_m,
            CalibParam::SinkageExponent => soil.pressure_sinkage.exponent(),
            CalibParam::SlipSinkageN1 => contact.slip_sinkage_n1,
            CalibParam::Modulus => match soil.pressure_sinkage {
                PressureSinkage::Lumped { keq, .. } => keq,
                PressureSinkage::Bekker { kphi, .. } => kphi,
                PressureSinkage::Reece { kphi_prime, .. } => kphi_prime,
            },
            CalibParam::Rebound => contact.rebound_ratio,
        }
    }

    fn set(self, v: f64, soil: &mut SoilParams, contact: &mut ContactParams) {
        match self {
            CalibParam::A0 => contact.a0 = v,
            CalibParam::A1 => contact.a1 = v,
            CalibParam::Cohesion => soil.cohesion_pa = v,
            CalibParam::FrictionAngle => soil.friction_angle_rad = v.to_radians(),
            CalibParam::ShearModulus => {
                soil.shear_modulus_x_m = v;
                soil.shear_modulus_y_m = v;
            }
            CalibParam::SinkageExponent => match &mut soil.pressure_sinkage {
                PressureSinkage::Lumped { n, .. }
                | PressureSinkage::Bekker { n, .. }
                | PressureSinkage::Reece { n, .. } => *n = v,
            },
            CalibParam::SlipSinkageN1 => contact.slip_sinkage_n1 = v,
            CalibParam::Modulus => match &mut soil.pressure_sinkage {
                PressureSinkage::Lumped { keq, .. } => *keq = v,
                PressureSinkage::Bekker { kphi, .. } => *kphi = v,
                PressureSinkage::Reece { kphi_prime, .. } => *kphi_prime = v,
            },
            CalibParam::Rebound => contact.rebound_ratio = v,
        }
    }
}

/// Relative weights of the measured quantities (default 1 each).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// Weight of sinkage residuals.
    pub sinkage: f64,
    /// Weight of drawbar-pull residuals.
    pub drawbar_pull: f64,
    /// Weight of torque residuals.
    pub torque: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            sinkage: 1.0,
            drawbar_pull: 1.0,
            torque: 1.0,
        }
    }
}

impl Weights {
    fn of(&self, q: Quantity) -> f64 {
        match q {
            Quantity::Sinkage => self.sinkage,
            Quantity::DrawbarPull => self.drawbar_pull,
            Quantity::Torque => self.torque,
        }
    }
}

/// The fixed part of a calibration problem.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The soil to start from.
    pub soil: Soil,
    /// The contact parameters to start from.
    pub contact: ContactParams,
    /// Gravity of the tests \[m s⁻²\].
    pub gravity_m_s2: f64,
    /// Grouser thickness for lugged test wheels \[m\] (the data file gives count and height).
    pub grouser_thickness_m: f64,
    /// Weights of the quantities.
    pub weights: Weights,
}

/// Model against measurement for one quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuantityError {
    /// The quantity.
    pub quantity: Quantity,
    /// Measurements of it.
    pub points: usize,
    /// Root-mean-square error, in the quantity's unit.
    pub rmse: f64,
    /// Mean of |model − measured| / |measured| \[-\].
    pub mean_relative_error: f64,
}

/// The outcome of a calibration.
#[derive(Debug, Clone)]
pub struct CalibrationReport {
    /// The fit: values (report units), standard errors, degrees of freedom, R².
    pub fit: FitReport,
    /// The calibrated soil.
    pub soil: Soil,
    /// The calibrated contact parameters.
    pub contact: ContactParams,
    /// Errors per quantity before calibration.
    pub before: Vec<QuantityError>,
    /// Errors per quantity after calibration.
    pub after: Vec<QuantityError>,
    /// Warnings (a near-singular Jacobian, for one).
    pub warnings: Vec<String>,
}

/// Sinkage, drawbar pull and torque predicted for each test point, or the error of a point
/// whose wheel is buried.
pub fn predict(
    soil: &Soil,
    contact: &ContactParams,
    gravity: f64,
    grouser_thickness_m: f64,
    points: &[TestPoint],
) -> Result<Vec<[f64; 3]>> {
    points
        .iter()
        .map(|p| {
            let g = WheelGeometry::new(
                p.radius_m,
                p.width_m,
                Grousers {
                    count: p.grousers,
                    height_m: p.grouser_height_m,
                    thickness_m: if p.grousers > 0 && p.grouser_height_m > 0.0 {
                        grouser_thickness_m
                    } else {
                        0.0
                    },
                },
            )?;
            let m = WheelTerrain::new(g, soil.clone(), *contact, gravity)?;
            let e = m.equilibrium(p.load_n, p.slip, 0.0, None)?;
            Ok([e.forces.sinkage_m, e.forces.fx_n, e.forces.ty_nm])
        })
        .collect()
}

fn errors(points: &[TestPoint], pred: &[[f64; 3]]) -> Vec<QuantityError> {
    Quantity::ALL
        .iter()
        .enumerate()
        .filter_map(|(k, &q)| {
            let pairs: Vec<(f64, f64)> = points
                .iter()
                .zip(pred)
                .filter_map(|(p, m)| q.measured(p).map(|y| (m[k], y)))
                .collect();
            if pairs.is_empty() {
                return None;
            }
            let n = pairs.len() as f64;
            let rmse = (pairs.iter().map(|(m, y)| (m - y) * (m - y)).sum::<f64>() / n).sqrt();
            let mre = pairs.iter().map(|(m, y)| ((m - y) / y).abs()).sum::<f64>() / n;
            Some(QuantityError {
                quantity: q,
                points: pairs.len(),
                rmse,
                mean_relative_error: mre,
            })
        })
        .collect()
}

impl Calibration {
    /// Fit `params` to the measurements in `points`.
    pub fn run(&self, points: &[TestPoint], params: &[CalibParam]) -> Result<CalibrationReport> {
        if params.is_empty() {
            return Err(DesignError::BadValue {
                what: "calibration".into(),
                field: "--fit".into(),
                value: 0.0,
                reason: "name at least one parameter".into(),
            });
        }
        for (i, a) in params.iter().enumerate() {
            if params[..i].contains(a) {
                return Err(DesignError::BadValue {
                    what: "calibration".into(),
                    field: format!("--fit {}", a.label(&self.soil).0),
                    value: f64::NAN,
                    reason: "named twice".into(),
                });
            }
        }
        // One residual per measurement, with its point, quantity and normalisation.
        let mut rows: Vec<(usize, usize, f64)> = Vec::new(); // (point, quantity index, scale)
        let mut y = Vec::new();
        for (k, &q) in Quantity::ALL.iter().enumerate() {
            let w = self.weights.of(q);
            let vals: Vec<f64> = points.iter().filter_map(|p| q.measured(p)).collect();
            if vals.is_empty() || w == 0.0 {
                continue;
            }
            let rms = (vals.iter().map(|v| v * v).sum::<f64>() / vals.len() as f64).sqrt();
            let scale = if rms > 0.0 { rms / w } else { 1.0 / w };
            for (i, p) in points.iter().enumerate() {
                if let Some(v) = q.measured(p) {
                    rows.push((i, k, scale));
                    y.push(v / scale);
                }
            }
        }
        let base_soil = self.soil.params().clone();
        let base_contact = self.contact;
        let theta0: Vec<f64> = params.iter().map(|p| p.get(&base_soil, &base_contact)).collect();
        for (p, &t) in params.iter().zip(&theta0) {
            if p.transform() == Transform::Log && (t <= 0.0 || t.is_nan()) {
                return Err(DesignError::BadValue {
                    what: "calibration".into(),
                    field: p.label(&self.soil).0.into(),
                    value: t,
                    reason: "a positive parameter can't be fitted from a starting value of zero or less".into(),
                });
            }
        }
        let before_pred = predict(
            &self.soil,
            &self.contact,
            self.gravity_m_s2,
            self.grouser_thickness_m,
            points,
        )?;
        let build = |theta: &[f64]| -> Option<(Soil, ContactParams)> {
            let (mut s, mut c) = (base_soil.clone(), base_contact);
            for (p, &v) in params.iter().zip(theta) {
                p.set(v, &mut s, &mut c);
            }
            Soil::new(s).ok().map(|s| (s, c))
        };
        let eval = |theta: &[f64]| -> Option<Vec<[f64; 3]>> {
            let (s, c) = build(theta)?;
            predict(&s, &c, self.gravity_m_s2, self.grouser_thickness_m, points).ok()
        };
        // Penalty prediction for parameters where the model has no answer (invalid
        // combination, buried wheel): the step is rejected by the increase of the residual.
        const PENALTY: f64 = 1e3;
        let labels: Vec<(&str, &str)> = params.iter().map(|p| p.label(&self.soil)).collect();
        let lm_params: Vec<Param> = params
            .iter()
            .zip(&labels)
            .map(|(p, (name, unit))| Param {
                name: (*name).into(),
                unit,
                transform: p.transform(),
            })
            .collect();
        let model = |theta: &[f64], i: usize, grad: &mut [f64]| -> f64 {
            let (pt, k, scale) = rows[i];
            let value = |th: &[f64]| eval(th).map(|pr| pr[pt][k] / scale);
            let Some(f0) = value(theta) else {
                grad.iter_mut().for_each(|g| *g = 0.0);
                return y[i] + PENALTY;
            };
            let mut th = theta.to_vec();
            for j in 0..theta.len() {
                let h = 1e-6 * theta[j].abs().max(1e-3);
                th[j] = theta[j] + h;
                grad[j] = match value(&th) {
                    Some(f1) => (f1 - f0) / h,
                    None => {
                        th[j] = theta[j] - h;
                        value(&th).map_or(0.0, |f1| (f0 - f1) / h)
                    }
                };
                th[j] = theta[j];
            }
            f0
        };
        let mut warnings = Vec::new();
        if let Some(w) = conditioning_warning(&lm_params, &theta0, &y, &model) {
            warnings.push(w);
        }
        let fit = fit("wheel-model calibration", &lm_params, &theta0, &y, &model)?;
        let theta: Vec<f64> = fit.params.iter().map(|p| p.value).collect();
        let (soil, contact) = build(&theta).ok_or_else(|| DesignError::NoConvergence {
            what: "wheel-model calibration".into(),
            reason: "the fitted parameters are outside the model's valid range".into(),
        })?;
        let after_pred = predict(&soil, &contact, self.gravity_m_s2, self.grouser_thickness_m, points)?;
        if let Some(w) = conditioning_warning(&lm_params, &theta, &y, &model) {
            warnings.push(w);
        }
        for p in &fit.params {
            if p.std_error > p.value.abs() {
                warnings.push(format!(
                    "{} = {:.4e} has a standard error ({:.2e}) larger than itself: the data barely determine it",
                    p.name, p.value, p.std_error
                ));
            }
        }
        warnings.dedup();
        Ok(CalibrationReport {
            before: errors(points, &before_pred),
            after: errors(points, &after_pred),
            fit,
            soil,
            contact,
            warnings,
        })
    }
}

/// A warning when the column-normalised JᵀJ at θ has a reciprocal condition number below
/// 1e-8 (near-singular; below 1e-12 the fit itself refuses).
fn conditioning_warning(params: &[Param], theta: &[f64], y: &[f64], model: &Model<'_>) -> Option<String> {
    let p = params.len();
    let mut j = DMatrix::zeros(y.len(), p);
    let mut g = vec![0.0; p];
    for i in 0..y.len() {
        model(theta, i, &mut g);
        for k in 0..p {
            j[(i, k)] = g[k] * theta[k].abs().max(1e-12);
        }
    }
    let jtj = j.transpose() * &j;
    let norms: Vec<f64> = (0..p).map(|k| jtj[(k, k)].sqrt()).collect();
    if let Some(k) = norms.iter().position(|&v| v <= 0.0 || v.is_nan()) {
        return Some(format!(
            "the data do not depend on {}: it is unidentifiable",
            params[k].name
        ));
    }
    let a = DMatrix::from_fn(p, p, |r, c| jtj[(r, c)] / (norms[r] * norms[c]));
    let ev = SymmetricEigen::new(a).eigenvalues;
    let (lo, hi) = ev
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    let rc = lo / hi;
    (rc < 1e-8).then(|| {
        let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
        format!(
            "the Jacobian is near-singular (reciprocal condition {rc:.1e}): ({}) are poorly separated by these data",
            names.join(", ")
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rover_physics::soil::preset;

    fn setup() -> Calibration {
        Calibration {
            soil: preset("kls1").unwrap(),
            contact: ContactParams::default(),
            gravity_m_s2: 9.81,
            grouser_thickness_m: 0.002,
            weights: Weights::default(),
        }
    }

    fn synthetic(truth: &Calibration) -> Vec<TestPoint> {
        let mut pts = Vec::new();
        for (r, b, w) in [(0.045, 0.06, 48.0), (0.06, 0.10, 48.0), (0.09, 0.11, 80.0)] {
            for slip in [0.2, 0.5, 0.8] {
                pts.push(TestPoint {
                    radius_m: r,
                    width_m: b,
                    grousers: 0,
                    grouser_height_m: 0.0,
                    load_n: w,
                    slip,
                    sinkage_m: None,
                    drawbar_pull_n: None,
                    torque_nm: None,
                });
            }
        }
        let pred = predict(&truth.soil, &truth.contact, 9.81, 0.002, &pts).unwrap();
        for (p, m) in pts.iter_mut().zip(pred) {
            p.sinkage_m = Some(m[0]);
            p.drawbar_pull_n = Some(m[1]);
            p.torque_nm = Some(m[2]);
        }
        pts
    }

    #[test]
    fn recovers_parameters_from_exact_synthetic_data() {
        // Data generated with c = 1200 Pa and n1 = 0.2; start from KLS-1 (c = 2000, n1 = 0).
        let mut truth = setup();
        let mut s = truth.soil.params().clone();
        s.cohesion_pa = 1200.0;
        truth.soil = Soil::new(s).unwrap();
        truth.contact.slip_sinkage_n1 = 0.2;
        let pts = synthetic(&truth);
        let r = setup()
            .run(&pts, &[CalibParam::Cohesion, CalibParam::SlipSinkageN1])
            .unwrap();
        assert!((r.fit.params[0].value - 1200.0).abs() < 1.0, "{:?}", r.fit.params);
        assert!((r.fit.params[1].value - 0.2).abs() < 1e-3, "{:?}", r.fit.params);
        assert_eq!(r.fit.dof, 27 - 2);
        for (b, a) in r.before.iter().zip(&r.after) {
            assert!(a.rmse < b.rmse, "{:?} -> {:?}", b, a);
        }
    }

    #[test]
    fn refuses_more_parameters_than_measurements() {
        let pts = vec![TestPoint {
            radius_m: 0.06,
            width_m: 0.1,
            grousers: 0,
            grouser_height_m: 0.0,
            load_n: 48.0,
            slip: 0.5,
            sinkage_m: Some(0.0035),
            drawbar_pull_n: Some(10.0),
            torque_nm: None,
        }];
        let e = setup()
            .run(&pts, &[CalibParam::A0, CalibParam::Cohesion, CalibParam::ShearModulus])
            .unwrap_err();
        assert!(
            matches!(
                e,
                DesignError::TooFewPoints {
                    points: 2,
                    params: 3,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn unknown_and_repeated_parameters_are_refused() {
        assert!(CalibParam::parse("zeta").unwrap_err().to_string().contains("zeta"));
        let pts = synthetic(&setup());
        let e = setup().run(&pts, &[CalibParam::A0, CalibParam::A0]).unwrap_err();
        assert!(e.to_string().contains("twice"), "{e}");
    }
}
