//! Validation of the wheel model on single-wheel tests: the error of the base model, and
//! of the model calibrated on the other tests (leave-one-group-out cross-validation).
//!
//! The figures are medians over the test points, so that one bad point does not hide how
//! the model does on the rest: |ΔDP|/W (the drawbar-pull error over the load, which stays
//! meaningful where the pull passes through zero), and the relative errors of sinkage and
//! torque (measurements of zero left out). A calibration that is judged on the points it
//! was fitted to says little about a wheel it has not seen; cross-validation fits on all
//! groups but one and scores the one held out, for each group in turn.

use crate::calibrate::{CalibParam, Calibration, TestPoint, predict};
use crate::error::Result;

/// What the groups of a cross-validation are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CrossBy {
    /// One group per wheel (the `group` column, else the wheel geometry).
    Wheel,
    /// One group per slip.
    Slip,
}

impl CrossBy {
    /// The group of a point.
    pub fn key(self, p: &TestPoint) -> String {
        match self {
            CrossBy::Wheel => p.group_key(),
            CrossBy::Slip => format!("slip {}", p.slip),
        }
    }
}

/// Medians of the errors over a set of points.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorSummary {
    /// Points scored.
    pub points: usize,
    /// Median |DP_model − DP_measured| / W over the points with a pull \[-\].
    pub dp_over_w: Option<f64>,
    /// Median |Δz| / z over the points with a non-zero sinkage \[-\].
    pub sinkage: Option<f64>,
    /// Median |ΔT| / T over the points with a non-zero torque \[-\].
    pub torque: Option<f64>,
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    Some(if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    })
}

/// The per-point errors of predictions against measurements: (|ΔDP|/W, sinkage, torque).
#[derive(Debug, Clone, Default)]
struct PointErrors {
    dp: Vec<f64>,
    sinkage: Vec<f64>,
    torque: Vec<f64>,
    points: usize,
}

impl PointErrors {
    fn add(&mut self, p: &TestPoint, m: &[f64; 3]) {
        self.points += 1;
        if let Some(dp) = p.drawbar_pull_n {
            self.dp.push((m[1] - dp).abs() / p.load_n);
        }
        if let Some(z) = p.sinkage_m.filter(|z| *z != 0.0) {
            self.sinkage.push(((m[0] - z) / z).abs());
        }
        if let Some(t) = p.torque_nm.filter(|t| *t != 0.0) {
            self.torque.push(((m[2] - t) / t).abs());
        }
    }
    fn summary(self) -> ErrorSummary {
        ErrorSummary {
            points: self.points,
            dp_over_w: median(self.dp),
            sinkage: median(self.sinkage),
            torque: median(self.torque),
        }
    }
}

/// The error summary of the model of `cal` (its soil and contact as they stand) on
/// `points`.
pub fn score(cal: &Calibration, points: &[TestPoint]) -> Result<ErrorSummary> {
    let pred = predict(
        &cal.soil,
        &cal.contact,
        cal.gravity_m_s2,
        cal.grouser_thickness_m,
        points,
    )?;
    let mut e = PointErrors::default();
    for (p, m) in points.iter().zip(&pred) {
        e.add(p, m);
    }
    Ok(e.summary())
}

/// One fold of a cross-validation.
#[derive(Debug, Clone)]
pub struct Fold {
    /// The group held out.
    pub held_out: String,
    /// Points held out.
    pub points: usize,
    /// The parameters fitted on the other groups, (name, value), or the reason the fit
    /// failed.
    pub fitted: std::result::Result<Vec<(String, f64)>, String>,
    /// Warnings of the fold's calibration.
    pub warnings: Vec<String>,
    /// The errors on the held-out group.
    pub errors: Option<ErrorSummary>,
}

/// Leave-one-group-out cross-validation.
#[derive(Debug, Clone)]
pub struct CrossValidation {
    /// The grouping.
    pub by: CrossBy,
    /// The folds, in order of first appearance of their group.
    pub folds: Vec<Fold>,
    /// The medians over every held-out point of the folds whose calibration succeeded.
    pub summary: ErrorSummary,
}

/// Fit `params` on all groups but one and score the one held out, for each group.
pub fn cross_validate(
    cal: &Calibration,
    points: &[TestPoint],
    params: &[CalibParam],
    by: CrossBy,
) -> Result<CrossValidation> {
    let mut groups: Vec<String> = Vec::new();
    for p in points {
        let k = by.key(p);
        if !groups.contains(&k) {
            groups.push(k);
        }
    }
    let mut all = PointErrors::default();
    let mut folds = Vec::new();
    for g in &groups {
        let (held, train): (Vec<TestPoint>, Vec<TestPoint>) = points.iter().cloned().partition(|p| &by.key(p) == g);
        let mut fold = Fold {
            held_out: g.clone(),
            points: held.len(),
            fitted: Err(String::new()),
            warnings: Vec::new(),
            errors: None,
        };
        match cal.run(&train, params) {
            Ok(r) => {
                fold.fitted = Ok(r.fit.params.iter().map(|p| (p.name.clone(), p.value)).collect());
                fold.warnings = r.warnings.clone();
                let fitted = Calibration {
                    soil: r.soil.clone(),
                    contact: r.contact,
                    ..cal.clone()
                };
                match predict(
                    &fitted.soil,
                    &fitted.contact,
                    cal.gravity_m_s2,
                    cal.grouser_thickness_m,
                    &held,
                ) {
                    Ok(pred) => {
                        let mut e = PointErrors::default();
                        for (p, m) in held.iter().zip(&pred) {
                            e.add(p, m);
                            all.add(p, m);
                        }
                        fold.errors = Some(e.summary());
                    }
                    Err(e) => fold.fitted = Err(format!("the calibrated model fails on the held-out group: {e}")),
                }
            }
            Err(e) => fold.fitted = Err(e.to_string()),
        }
        folds.push(fold);
    }
    Ok(CrossValidation {
        by,
        folds,
        summary: all.summary(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibrate::Weights;
    use rover_physics::soil::preset;
    use rover_physics::wheel::ContactParams;

    #[test]
    fn the_base_model_scores_zero_on_its_own_predictions_and_medians_are_medians() {
        let cal = Calibration {
            soil: preset("kls1").unwrap(),
            contact: ContactParams::default(),
            gravity_m_s2: 9.81,
            grouser_thickness_m: 0.0,
            weights: Weights::default(),
        };
        let mut pts: Vec<TestPoint> = [0.2, 0.4, 0.6]
            .iter()
            .map(|&s| TestPoint::new(0.06, 0.1, 0, 0.0, 48.0, s, None, None, None))
            .collect();
        let pred = predict(&cal.soil, &cal.contact, 9.81, 0.0, &pts).unwrap();
        // Sinkage measured 10 %, 20 % and 40 % above the model: the relative error
        // |m − y|/y with y = m (1 + e) is e/(1 + e), whose median is 0.2/1.2.
        for ((p, m), e) in pts.iter_mut().zip(&pred).zip([0.1, 0.2, 0.4]) {
            p.sinkage_m = Some(m[0] * (1.0 + e));
            p.drawbar_pull_n = Some(m[1]);
            p.torque_nm = Some(m[2]);
        }
        let s = score(&cal, &pts).unwrap();
        assert_eq!(s.points, 3);
        assert!((s.sinkage.unwrap() - 0.2 / 1.2).abs() < 1e-9, "{s:?}");
        assert!(s.dp_over_w.unwrap() < 1e-12 && s.torque.unwrap() < 1e-12, "{s:?}");
    }
}
