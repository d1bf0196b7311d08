//! `rover-mdo wheel validate`: the wheel model's error on single-wheel tests, as it stands
//! and calibrated on the other tests (leave-one-group-out).

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use rover_design::calibrate::{CalibParam, Calibration};
use rover_design::validate::{CrossBy, ErrorSummary, cross_validate, score};
use rover_io::calibration_data::read_test_points;
use rover_io::{Cell, Table};
use rover_physics::wheel::ContactParams;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum CrossArg {
    /// Hold out one wheel (the `group` column, else the wheel geometry) at a time.
    Wheel,
    /// Hold out one slip at a time.
    Slip,
}

/// `rover-mdo wheel validate`
#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// Single-wheel test data (CSV, as for `wheel calibrate`).
    #[arg(long)]
    data: PathBuf,
    /// Soil: preset name, soil file or calibrated wheel file (whose [contact] applies too).
    #[arg(long, default_value = "kls1")]
    soil: String,
    /// Wheel file whose [contact] parameters to use (over those of --soil's file).
    #[arg(long)]
    wheel_file: Option<PathBuf>,
    /// Cross-validate: calibrate on all groups but one, score the one held out.
    #[arg(long, value_enum)]
    cross_validate: Option<CrossArg>,
    /// Parameters the cross-validation fits (as `wheel calibrate --fit`).
    #[arg(long, value_delimiter = ',', default_value = "K,n1")]
    fit: Vec<String>,
    /// Weights of the quantities in the fits, e.g. `sinkage=1,dp=1,torque=1`.
    #[arg(long, default_value = "sinkage=1,dp=1,torque=1")]
    weights: String,
    /// Gravity of the tests [m/s²]. Old name `--gravity`, deprecated.
    #[arg(
        long = "gravity-m-s2",
        alias = "gravity",
        default_value_t = 9.81,
        allow_hyphen_values = true
    )]
    gravity: f64,
    /// Grouser thickness for lugged test wheels whose data give none [m]. Old name
    /// `--grouser-thickness`, deprecated.
    #[arg(
        long = "grouser-thickness-m",
        alias = "grouser-thickness",
        allow_hyphen_values = true
    )]
    grouser_thickness: Option<f64>,
}

fn pct(v: Option<f64>) -> Cell {
    v.map_or(Cell::Empty, Cell::Num)
}

fn row(model: &str, s: &ErrorSummary) -> Vec<Cell> {
    vec![
        model.into(),
        s.points.into(),
        pct(s.dp_over_w),
        pct(s.sinkage),
        pct(s.torque),
    ]
}

/// Run `wheel validate`.
pub fn run(a: &ValidateArgs) -> Result<()> {
    let points = read_test_points(&a.data)?;
    let (_, soil, file_contact) =
        rover_io::soil_file::soil_by_name(&a.soil, std::path::Path::new("")).context("--soil")?;
    let mut contact_file = file_contact.unwrap_or_default();
    if let Some(p) = &a.wheel_file {
        contact_file = rover_io::load_wheel_file(p)
            .context("--wheel-file")?
            .contact
            .or(&contact_file);
    }
    let contact: ContactParams = contact_file.resolve();
    rover_physics::error::positive("gravity_m_s2", a.gravity).context("--gravity-m-s2")?;
    if let Some(t) = a.grouser_thickness {
        rover_physics::error::positive("grouser_thickness_m", t).context("--grouser-thickness-m")?;
    }
    let cal = Calibration {
        soil,
        contact,
        gravity_m_s2: a.gravity,
        grouser_thickness_m: a.grouser_thickness.unwrap_or(0.0),
        weights: super::calibrate::parse_weights(&a.weights)?,
    };
    let mut t = Table::new([
        "model",
        "points",
        "median_abs_dp_error_per_w",
        "median_sinkage_relative_error",
        "median_torque_relative_error",
    ]);
    let base = score(&cal, &points).context("base model")?;
    t.push(row("base", &base));
    let mut folds_text = String::new();
    if let Some(by) = a.cross_validate {
        let params = a
            .fit
            .iter()
            .map(|n| CalibParam::parse(n))
            .collect::<Result<Vec<_>, _>>()?;
        let by = match by {
            CrossArg::Wheel => CrossBy::Wheel,
            CrossArg::Slip => CrossBy::Slip,
        };
        let cv = cross_validate(&cal, &points, &params, by)?;
        t.push(row(
            &format!(
                "calibrated ({}), leave one {} out",
                a.fit.join(","),
                match by {
                    CrossBy::Wheel => "wheel",
                    CrossBy::Slip => "slip",
                }
            ),
            &cv.summary,
        ));
        for f in &cv.folds {
            match &f.fitted {
                Ok(v) => {
                    let vals: Vec<String> = v.iter().map(|(n, x)| format!("{n} = {x:.4e}")).collect();
                    let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
                    let e = f.errors.unwrap_or_default();
                    folds_text.push_str(&format!(
                        "held out {} ({} points): fitted on the rest {}; on the held-out points |ΔDP|/W {}, sinkage {}, torque {}\n",
                        f.held_out,
                        f.points,
                        vals.join(", "),
                        fmt(e.dp_over_w),
                        fmt(e.sinkage),
                        fmt(e.torque)
                    ));
                    for w in &f.warnings {
                        folds_text.push_str(&format!("  warning: {w}\n"));
                    }
                }
                Err(e) => folds_text.push_str(&format!(
                    "held out {} ({} points): calibration failed, points not scored: {e}\n",
                    f.held_out, f.points
                )),
            }
        }
    }
    println!(
        "Wheel model against {} ({} tests): medians of |ΔDP|/W and of the relative errors of sinkage and torque",
        a.data.display(),
        points.len()
    );
    print!("{}", t.to_text());
    print!("{folds_text}");
    Ok(())
}
