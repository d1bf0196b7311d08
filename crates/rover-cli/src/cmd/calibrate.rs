//! `rover-mdo wheel calibrate`: fit wheel–soil model parameters to single-wheel test data.

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;
use rover_design::calibrate::{CalibParam, Calibration, Quantity, TestPoint, Weights, predict};
use rover_io::calibration_data::{CalibrationRecord, FittedValue, QuantityErrorRecord, read_test_points};
use rover_io::plot::{Figure, LineChart, Series, Style};
use rover_io::{Cell, ContactFile, SoilFile, Table, WheelFile};
use rover_physics::wheel::ContactParams;
use std::path::{Path, PathBuf};

/// `rover-mdo wheel calibrate`
#[derive(Debug, Args)]
pub struct CalibrateArgs {
    /// Single-wheel test data (CSV: radius_m,width_m,grousers,grouser_height_m,load_n,slip,
    /// sinkage_m,drawbar_pull_n,torque_nm; empty cells for missing measurements).
    #[arg(long)]
    data: PathBuf,
    /// Soil to start from: preset name or soil file.
    #[arg(long, default_value = "kls1")]
    soil: String,
    /// Wheel file whose [contact] parameters to start from (defaults otherwise).
    #[arg(long)]
    wheel_file: Option<PathBuf>,
    /// Parameters to fit, comma-separated: a0, a1, c, phi, K, n, n1, k (keq/kphi), rebound.
    #[arg(long, value_delimiter = ',', required = true)]
    fit: Vec<String>,
    /// Weights of the quantities, e.g. `sinkage=1,dp=1,torque=1`.
    #[arg(long, default_value = "sinkage=1,dp=1,torque=1")]
    weights: String,
    /// Gravity of the tests [m/s²] (default 9.81, an Earth testbed). Old name `--gravity`,
    /// deprecated.
    #[arg(
        long = "gravity-m-s2",
        alias = "gravity",
        default_value_t = 9.81,
        allow_hyphen_values = true
    )]
    gravity: f64,
    /// Grouser thickness for lugged test wheels whose data give none (column
    /// grouser_thickness_m) [m]. No default, as in `rover-mdo wheel`: a lugged wheel needs
    /// its thickness. Old name `--grouser-thickness`, deprecated.
    #[arg(
        long = "grouser-thickness-m",
        alias = "grouser-thickness",
        allow_hyphen_values = true
    )]
    grouser_thickness: Option<f64>,
    /// Output directory: writes the calibrated model as `wheel.toml` there and, with
    /// --posterior, the samples as `posterior.csv` (created if missing). This or --toml.
    #[arg(long)]
    out: Option<PathBuf>,
    /// The calibrated model to write (a wheel file with [soil], [contact] and
    /// [calibration]), instead of `--out`'s `wheel.toml`. This or --out.
    #[arg(long)]
    toml: Option<PathBuf>,
    /// Plot model against measurement, before and after (.svg or .png); with --posterior,
    /// also the posterior's predictive band over slip.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Draw this many posterior samples of the fitted parameters (affine-invariant
    /// ensemble sampler, a noise level per quantity, priors over the plausible ranges).
    #[arg(long)]
    posterior: Option<usize>,
    /// Seed of the posterior sampler.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The posterior samples (CSV); default `posterior.csv` in --out, or --toml with the
    /// extension .posterior.csv. Old name `--samples-out`, deprecated.
    #[arg(long = "posterior-csv", alias = "samples-out")]
    samples_out: Option<PathBuf>,
}

pub fn parse_weights(s: &str) -> Result<Weights> {
    let mut w = Weights::default();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let (k, v) = part
            .split_once('=')
            .ok_or_else(|| anyhow!("--weights: '{part}' is not name=value"))?;
        let v: f64 = v
            .trim()
            .parse()
            .map_err(|_| anyhow!("--weights: '{v}' in '{part}' is not a number"))?;
        if !(v.is_finite() && v >= 0.0) {
            bail!("--weights: {k} = {v} is out of range: valid range is [0, inf)");
        }
        match k.trim() {
            "sinkage" => w.sinkage = v,
            "dp" | "drawbar_pull" => w.drawbar_pull = v,
            "torque" => w.torque = v,
            other => bail!("--weights: unknown quantity '{other}' (valid: sinkage, dp, torque)"),
        }
    }
    Ok(w)
}

/// Run `wheel calibrate`.
pub fn run(a: &CalibrateArgs) -> Result<()> {
    // The data first: a missing or bad file is the first thing to fix. Then where the
    // result goes (--out or --toml, checked here rather than by the parser, which would
    // report it before the data).
    let points = read_test_points(&a.data).context("--data")?;
    let out_path = super::output_file(a.out.as_deref(), a.toml.as_deref(), "wheel.toml", "--toml")?
        .context("wheel calibrate: give --out DIR or --toml FILE")?;
    let samples_path = match (&a.samples_out, &a.toml) {
        (Some(p), _) => Some(p.clone()),
        (None, Some(t)) => Some(t.with_extension("posterior.csv")),
        (None, None) => a.out.as_ref().map(|d| d.join("posterior.csv")),
    };
    if a.posterior.is_some()
        && let Some(p) = &samples_path
    {
        super::check_output_file("--posterior-csv", p)?;
    }
    if let Some(p) = &a.plot {
        super::check_output_file("--plot", p)?;
    }
    let soil = super::soil::resolve_soil(&a.soil).context("--soil")?;
    let contact = match &a.wheel_file {
        Some(p) => rover_io::load_wheel_file(p).context("--wheel-file")?.contact.resolve(),
        None => ContactParams::default(),
    };
    rover_physics::error::positive("gravity_m_s2", a.gravity).context("--gravity-m-s2")?;
    if let Some(t) = a.grouser_thickness {
        rover_physics::error::positive("grouser_thickness_m", t).context("--grouser-thickness-m")?;
    }
    let grouser_thickness = a.grouser_thickness.unwrap_or(0.0);
    let params = a
        .fit
        .iter()
        .map(|n| CalibParam::parse(n))
        .collect::<Result<Vec<_>, _>>()?;
    let cal = Calibration {
        soil,
        contact,
        gravity_m_s2: a.gravity,
        grouser_thickness_m: grouser_thickness,
        weights: parse_weights(&a.weights)?,
    };
    let report = cal.run(&points, &params).context("calibration")?;

    let mut ptab = Table::new(["parameter", "unit", "start", "value", "std_error"]);
    for (p, f) in params.iter().zip(&report.fit.params) {
        let start = p.get(cal.soil.params(), &cal.contact);
        ptab.push(vec![
            f.name.clone().into(),
            f.unit.clone().into(),
            start.into(),
            f.value.into(),
            f.std_error.into(),
        ]);
    }
    let measurements = report.fit.n_points;
    println!(
        "Calibrated {} parameter(s) to {measurements} measurements in {} ({} degrees of freedom, R² = {:.4} in normalised units):",
        params.len(),
        a.data.display(),
        report.fit.dof,
        report.fit.r_squared
    );
    print!("{}", ptab.to_text());
    println!("\nError against the measurements, before and after:");
    print!("{}", rover_io::calibration_data::error_table(&report).to_text());
    let names: Vec<&str> = report.fit.params.iter().map(|p| p.name.as_str()).collect();
    if names.len() > 1 {
        let mut ct = Table::new(std::iter::once("correlation").chain(names.iter().copied()));
        for (n, row) in names.iter().zip(&report.identifiability.correlation) {
            ct.push(
                std::iter::once(Cell::from(*n))
                    .chain(row.iter().map(|&v| Cell::from(v)))
                    .collect(),
            );
        }
        println!("\nCorrelation of the estimates:");
        print!("{}", ct.to_text());
        println!("{}", report.identifiability.describe());
    }
    for n in &report.notes {
        println!("note: {n}");
    }
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }

    let posterior = match a.posterior {
        Some(0) => bail!("--posterior = 0 is out of range: valid range is [1, 10000000]"),
        Some(n) if n > 10_000_000 => bail!("--posterior = {n} is out of range: valid range is [1, 10000000]"),
        Some(n) => {
            let start: Vec<f64> = report.fit.params.iter().map(|p| p.value).collect();
            let opts = rover_design::posterior::PosteriorOptions {
                samples: n,
                seed: a.seed,
                ..Default::default()
            };
            let post = cal.posterior(&points, &params, &start, opts).context("posterior")?;
            let mut st = Table::new(["quantity", "unit", "mean", "sd", "q05", "median", "q95"]);
            for s in &post.summaries {
                st.push(vec![
                    s.name.clone().into(),
                    s.unit.clone().into(),
                    s.mean.into(),
                    s.sd.into(),
                    s.q05.into(),
                    s.q50.into(),
                    s.q95.into(),
                ]);
            }
            println!(
                "\nPosterior, {} samples (acceptance {:.2}), priors uniform over the plausible ranges:",
                post.chain.samples.len(),
                post.chain.acceptance
            );
            print!("{}", st.to_text());
            let mut samples = Table::new(post.names.iter().map(String::as_str).chain(["log_posterior"]));
            for (x, lp) in post.chain.samples.iter().zip(&post.chain.log_prob) {
                samples.push(x.iter().map(|&v| Cell::from(v)).chain([Cell::from(*lp)]).collect());
            }
            let path = samples_path
                .clone()
                .unwrap_or_else(|| out_path.with_extension("posterior.csv"));
            rover_io::error::write_file(&path, samples.to_csv().as_bytes())?;
            eprintln!("wrote {}", path.display());
            Some(post)
        }
        None => None,
    };
    let record = CalibrationRecord {
        data: a.data.display().to_string(),
        measurements,
        dof: report.fit.dof,
        fitted: report
            .fit
            .params
            .iter()
            .map(|p| FittedValue {
                name: p.name.clone(),
                unit: p.unit.clone(),
                value: p.value,
                std_error: p.std_error,
            })
            .collect(),
        errors: report
            .before
            .iter()
            .zip(&report.after)
            .map(|(b, af)| QuantityErrorRecord {
                quantity: b.quantity.name().into(),
                points: b.points,
                rmse_before: b.rmse,
                rmse_after: af.rmse,
                mean_relative_error_before: b.mean_relative_error,
                mean_relative_error_after: af.mean_relative_error,
            })
            .collect(),
        warnings: report.warnings.clone(),
        at_bound: report.at_bound.clone(),
        implausible: report.implausible.clone(),
        notes: report.notes.clone(),
        correlation: report.identifiability.correlation.clone(),
        least_determined: report.identifiability.describe(),
        posterior: posterior
            .as_ref()
            .map(|p| {
                p.summaries
                    .iter()
                    .map(|s| rover_io::calibration_data::PosteriorRecord {
                        name: s.name.clone(),
                        unit: s.unit.clone(),
                        mean: s.mean,
                        sd: s.sd,
                        q05: s.q05,
                        q50: s.q50,
                        q95: s.q95,
                    })
                    .collect()
            })
            .unwrap_or_default(),
    };
    let mut soil_file = SoilFile::from(report.soil.params());
    soil_file.name = format!("{}-calibrated", cal.soil.name());
    soil_file.source = format!(
        "{}; calibrated by rover-mdo wheel calibrate to {}",
        cal.soil.params().source,
        a.data.display()
    );
    let out = WheelFile {
        gravity_m_s2: Some(a.gravity),
        contact: ContactFile::from_params(&report.contact),
        soil: Some(soil_file),
        calibration: Some(record),
        ..WheelFile::default()
    };
    rover_io::error::write_file(&out_path, out.to_toml().as_bytes())?;
    eprintln!("wrote {}", out_path.display());
    if let Some(p) = &a.plot {
        let before = predict(&cal.soil, &cal.contact, a.gravity, grouser_thickness, &points)?;
        let after = predict(&report.soil, &report.contact, a.gravity, grouser_thickness, &points)?;
        let band = posterior.as_ref().map(|post| band_curves(&cal, &params, post, &points));
        parity_plot(p, &points, &before, &after, band.as_deref())?;
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

/// One wheel's predictive band over slip: (wheel label, slips, [q05, q50, q95] per slip),
/// and the measurements of that wheel.
type Band = (String, Vec<f64>, Vec<[[f64; 3]; 3]>, Vec<TestPoint>);

/// The posterior's predictive band of each test wheel (at its load) over slip 0–0.9.
fn band_curves(
    cal: &Calibration,
    params: &[CalibParam],
    post: &rover_design::posterior::Posterior,
    points: &[TestPoint],
) -> Vec<Band> {
    let mut out: Vec<Band> = Vec::new();
    for p in points {
        let key = format!("{} {}", p.group_key(), p.load_n);
        if out.iter().any(|b| b.0 == key) {
            continue;
        }
        let slips: Vec<f64> = (0..=18).map(|i| 0.05 * i as f64).collect();
        let sweep: Vec<TestPoint> = slips.iter().map(|&s| TestPoint { slip: s, ..p.clone() }).collect();
        let band = post.predictive_band(cal, params, &sweep, 200);
        let measured = points
            .iter()
            .filter(|q| format!("{} {}", q.group_key(), q.load_n) == key)
            .cloned()
            .collect();
        out.push((key, slips, band, measured));
    }
    out
}

/// Model against measurement for each quantity, before and after, with the line y = x;
/// with a posterior, each quantity's predictive band over slip with the measurements.
fn parity_plot(
    path: &Path,
    points: &[TestPoint],
    before: &[[f64; 3]],
    after: &[[f64; 3]],
    band: Option<&[Band]>,
) -> Result<()> {
    let mut panels = Vec::new();
    for (k, q) in Quantity::ALL.iter().enumerate() {
        let measured = |p: &TestPoint| match q {
            Quantity::Sinkage => p.sinkage_m,
            Quantity::DrawbarPull => p.drawbar_pull_n,
            Quantity::Torque => p.torque_nm,
        };
        let pairs = |pred: &[[f64; 3]]| -> Vec<(f64, f64)> {
            points
                .iter()
                .zip(pred)
                .filter_map(|(p, m)| measured(p).map(|y| (y, m[k])))
                .collect()
        };
        let (b, af) = (pairs(before), pairs(after));
        if b.is_empty() {
            continue;
        }
        let hi = b
            .iter()
            .chain(&af)
            .fold(0.0f64, |m, (x, y)| m.max(x.abs()).max(y.abs()))
            * 1.1;
        let lo = b.iter().chain(&af).fold(0.0f64, |m, (x, y)| m.min(*x).min(*y)).min(0.0);
        let chart = LineChart::new(
            q.name(),
            format!("measured {}", q.name()),
            format!("model {}", q.name()),
        )
        .with_series(Series::new("y = x", vec![(lo, lo), (hi, hi)], Style::Dashed))
        .with_series(Series::new("before", b, Style::Points))
        .with_series(Series::new("after", af, Style::Points));
        panels.push(chart);
    }
    let columns = panels.len().max(1);
    if let Some(band) = band {
        for (k, q) in Quantity::ALL.iter().enumerate() {
            let mut chart = LineChart::new(
                format!("{}: posterior 5-95 % band", q.name()),
                "slip",
                q.name().to_string(),
            );
            let mut any = false;
            for (name, slips, b, measured) in band {
                let line = |qi: usize| -> Vec<(f64, f64)> {
                    slips
                        .iter()
                        .zip(b)
                        .filter(|(_, v)| v[qi][k].is_finite())
                        .map(|(&s, v)| (s, v[qi][k]))
                        .collect()
                };
                chart = chart
                    .with_series(Series::new(format!("{name} median"), line(1), Style::Line))
                    .with_series(Series::new(format!("{name} 5 %"), line(0), Style::Dashed))
                    .with_series(Series::new(format!("{name} 95 %"), line(2), Style::Dashed));
                let pts: Vec<(f64, f64)> = measured
                    .iter()
                    .filter_map(|p| q.measured_value(p).map(|y| (p.slip, y)))
                    .collect();
                any |= !pts.is_empty();
                chart = chart.with_series(Series::new(format!("{name} measured"), pts, Style::Points));
            }
            if any {
                panels.push(chart);
            }
        }
    }
    Figure::new("Calibration: model against measurement", columns, panels).save(path)?;
    Ok(())
}
