//! `rover-mdo soil fit`: fit soil parameters to bevameter and shear tests and write a soil
//! file (docs/model.md §2, seed §2.2; `docs/fitting.md`).
//!
//! Which parameters come from which file:
//! - `--pressure-sinkage PS.csv`: the pressure–sinkage law (`--law lumped|bekker|reece`;
//!   default bekker for two or more plate widths, lumped for one);
//! - `--shear-peak PEAK.csv`: c and φ (Mohr–Coulomb);
//! - `--shear-curve CURVE.csv`: K (Janosi–Hanamoto, Kx = Ky = K), and c and φ from the
//!   curves' plateaus when no peak file is given and there are three or more curves.
//!
//! Everything not fitted (and the bulk density, always) comes from `--base-soil`, and the
//! output says which is which. The Reece law needs c (fitted or from the base soil) and the
//! unit weight of the test bed, γ = ρ g with ρ from the base soil and g = `--test-gravity`.

use super::FormatArg;
use super::soil::resolve_soil;
use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use rover_design::fit::{
    FitReport, JanosiFit, MohrCoulombFit, PlatePoint, PressureSinkageFit, ShearCurvePoint, ShearPeakPoint, fit_bekker,
    fit_janosi_hanamoto, fit_lumped, fit_mohr_coulomb, fit_reece, plate_widths,
};
use rover_io::fit_data::{read_pressure_sinkage, read_shear_curve, read_shear_peak, write_fitted_soil};
use rover_io::plot::{Figure, LineChart, Series, Style};
use rover_io::{Cell, Format, Table};
use rover_physics::soil::{Soil, SoilParams, janosi_hanamoto};
use std::path::{Path, PathBuf};

/// `rover-mdo soil fit ...`
#[derive(Debug, Args)]
pub struct FitArgs {
    /// Bevameter test: CSV with the columns plate_width_m,sinkage_m,pressure_pa.
    #[arg(long, value_name = "PS.csv")]
    pressure_sinkage: Option<PathBuf>,
    /// Pressure–sinkage law to fit; default: bekker with two or more plate widths, else lumped.
    #[arg(long, value_enum)]
    law: Option<LawArg>,
    /// Peak shear strengths: CSV with the columns normal_stress_pa,shear_strength_pa.
    #[arg(long, value_name = "PEAK.csv")]
    shear_peak: Option<PathBuf>,
    /// Shear curves: CSV with the columns normal_stress_pa,displacement_m,shear_stress_pa.
    #[arg(long, value_name = "CURVE.csv")]
    shear_curve: Option<PathBuf>,
    /// Name of the fitted soil (its `name` in the soil file).
    #[arg(long)]
    name: String,
    /// Output directory: writes the soil file as `soil.toml` there (created if missing).
    #[arg(long, value_name = "DIR", required_unless_present = "toml")]
    out: Option<PathBuf>,
    /// The soil file to write (TOML; loads with `--soil-file` anywhere), instead of
    /// `--out`'s `soil.toml`.
    #[arg(long, value_name = "SOIL.toml")]
    toml: Option<PathBuf>,
    /// Also plot the data and the fitted curves (.svg or .png).
    #[arg(long, value_name = "FIT.svg|png")]
    plot: Option<PathBuf>,
    /// Preset or soil file giving every parameter not fitted, and the bulk density.
    #[arg(long, default_value = "kls1", value_name = "NAME")]
    base_soil: String,
    /// Gravity under which the tests were run, for the Reece unit weight γ = ρ g [m s⁻²].
    /// Old name `--test-gravity-m-s2`, deprecated.
    #[arg(
        long = "gravity-m-s2",
        alias = "test-gravity-m-s2",
        default_value_t = 9.81,
        value_name = "G"
    )]
    test_gravity_m_s2: f64,
    /// Output format of the report.
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    format: FormatArg,
}

/// `--law`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LawArg {
    /// σ = keq zⁿ (seed eq. 5 as the KLS-1 preset reads it).
    Lumped,
    /// σ = (kc/b + kφ) zⁿ; needs two or more plate widths.
    Bekker,
    /// σ = (c k'c + γ b k'φ)(z/b)ⁿ; needs two or more plate widths and c > 0.
    Reece,
}

/// The fits made, with their data for the plot.
struct Fits {
    ps: Option<(PathBuf, Vec<PlatePoint>, PressureSinkageFit)>,
    peak: Option<(PathBuf, Vec<ShearPeakPoint>, MohrCoulombFit)>,
    curve: Option<(PathBuf, Vec<ShearCurvePoint>, JanosiFit)>,
    /// c and φ from the curve plateaus (when no peak file is given).
    plateau_mc: Option<MohrCoulombFit>,
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// Run `soil fit`.
pub fn run(a: FitArgs) -> Result<()> {
    if a.pressure_sinkage.is_none() && a.shear_peak.is_none() && a.shear_curve.is_none() {
        bail!("soil fit: give at least one of --pressure-sinkage, --shear-peak, --shear-curve");
    }
    if a.law.is_some() && a.pressure_sinkage.is_none() {
        bail!("--law needs --pressure-sinkage");
    }
    if !(a.test_gravity_m_s2.is_finite() && a.test_gravity_m_s2 > 0.0) {
        bail!(
            "--gravity-m-s2 = {} is out of range: valid range is (0, inf)",
            a.test_gravity_m_s2
        );
    }
    let out = super::output_file(a.out.as_deref(), a.toml.as_deref(), "soil.toml", "--toml")?
        .context("soil fit: give --out DIR or --toml FILE")?;
    if let Some(p) = &a.plot {
        super::check_output_file("--plot", p)?;
    }
    let base = resolve_soil(&a.base_soil).context("--base-soil")?;
    // A preset is recorded by its own name, whatever the case it was given in.
    let mut a = a;
    if let Some(p) = rover_physics::soil::preset(&a.base_soil) {
        a.base_soil = p.name().to_string();
    }
    let mut fits = Fits {
        ps: None,
        peak: None,
        curve: None,
        plateau_mc: None,
    };

    if let Some(path) = &a.shear_peak {
        let pts = read_shear_peak(path)?;
        let f = fit_mohr_coulomb(&pts).with_context(|| path.display().to_string())?;
        fits.peak = Some((path.clone(), pts, f));
    }
    if let Some(path) = &a.shear_curve {
        let pts = read_shear_curve(path)?;
        let f = fit_janosi_hanamoto(&pts).with_context(|| path.display().to_string())?;
        if fits.peak.is_none() && f.curves.len() >= 3 {
            fits.plateau_mc = Some(f.mohr_coulomb().with_context(|| path.display().to_string())?);
        }
        fits.curve = Some((path.clone(), pts, f));
    }
    let mc = fits.peak.as_ref().map(|p| &p.2).or(fits.plateau_mc.as_ref());
    let cohesion_pa = mc.map_or(base.cohesion_pa(), |m| m.cohesion_pa);
    if let Some(path) = &a.pressure_sinkage {
        let pts = read_pressure_sinkage(path)?;
        let widths = plate_widths(&pts);
        let law = a.law.unwrap_or(if widths.len() >= 2 {
            LawArg::Bekker
        } else {
            LawArg::Lumped
        });
        let f = match law {
            LawArg::Lumped => {
                if widths.len() > 1 {
                    tracing::warn!(
                        "{}: the lumped law has no width term; {} plate widths pooled (the bekker law would separate them)",
                        path.display(),
                        widths.len()
                    );
                }
                fit_lumped(&pts)
            }
            LawArg::Bekker => fit_bekker(&pts),
            LawArg::Reece => fit_reece(&pts, cohesion_pa, base.bulk_density_kg_m3() * a.test_gravity_m_s2),
        }
        .with_context(|| path.display().to_string())?;
        fits.ps = Some((path.clone(), pts, f));
    }

    let (params, origin) = compose(&a, &base, &fits);
    let comment = provenance(&a, &fits, &origin);
    let soil = write_fitted_soil(&out, &params, &comment)?;
    let (ptable, ftable) = tables(&soil, &fits, &origin);
    let format: Format = a.format.into();
    match format {
        Format::Json => {
            let obj = serde_json::json!({
                "parameters": serde_json::from_str::<serde_json::Value>(&ptable.to_json())?,
                "fits": serde_json::from_str::<serde_json::Value>(&ftable.to_json())?,
                "out": out.display().to_string(),
            });
            println!("{}", serde_json::to_string_pretty(&obj)?);
        }
        Format::Csv => print!("{}", ptable.to_csv()),
        Format::Table => {
            print!("{}", ptable.to_text());
            println!();
            print!("{}", ftable.to_text());
            println!("wrote {}", out.display());
        }
    }
    for r in reports(&fits) {
        for n in &r.notes {
            eprintln!("note: {}: {n}", r.what);
        }
    }
    if let Some(plot) = &a.plot {
        fit_plot(plot, &soil, &fits, a.test_gravity_m_s2)?;
        if format == Format::Table {
            println!("wrote {}", plot.display());
        }
    }
    Ok(())
}

/// Where each soil-file parameter came from: (parameter, origin).
type Origins = Vec<(&'static str, String)>;

fn compose(a: &FitArgs, base: &Soil, fits: &Fits) -> (SoilParams, Origins) {
    let mut p = base.params().clone();
    let mut origin: Origins = Vec::new();
    let base_origin = format!("base soil {}", a.base_soil);
    p.name = a.name.clone();
    match &fits.ps {
        Some((path, _, f)) => {
            p.pressure_sinkage = f.law;
            origin.push(("pressure_sinkage", format!("fitted to {}", file_name(path))));
        }
        None => origin.push(("pressure_sinkage", base_origin.clone())),
    }
    let mc = fits
        .peak
        .as_ref()
        .map(|(path, _, f)| (f, format!("fitted to {}", file_name(path))))
        .or_else(|| {
            let (path, _, _) = fits.curve.as_ref()?;
            fits.plateau_mc
                .as_ref()
                .map(|f| (f, format!("fitted to the plateaus of {}", file_name(path))))
        });
    match mc {
        Some((f, o)) => {
            p.cohesion_pa = f.cohesion_pa;
            p.friction_angle_rad = f.friction_angle_rad;
            let c_origin = if f.cohesion_fixed_at_zero {
                format!("{o} (fixed at 0)")
            } else {
                o.clone()
            };
            origin.push(("cohesion_pa", c_origin));
            origin.push(("friction_angle_deg", o));
        }
        None => {
            origin.push(("cohesion_pa", base_origin.clone()));
            origin.push(("friction_angle_deg", base_origin.clone()));
        }
    }
    match &fits.curve {
        Some((path, _, f)) => {
            p.shear_modulus_x_m = f.modulus_m;
            p.shear_modulus_y_m = f.modulus_m;
            let o = format!("fitted to {}", file_name(path));
            origin.push(("shear_modulus_x_m", o.clone()));
            origin.push(("shear_modulus_y_m", format!("{o} (Ky = Kx)")));
        }
        None => {
            origin.push(("shear_modulus_x_m", base_origin.clone()));
            origin.push(("shear_modulus_y_m", base_origin.clone()));
        }
    }
    origin.push(("bulk_density_kg_m3", base_origin));
    let fitted: Vec<&str> = origin
        .iter()
        .filter(|(_, o)| o.starts_with("fitted"))
        .map(|(k, _)| *k)
        .collect();
    let rest: Vec<&str> = origin
        .iter()
        .filter(|(_, o)| !o.starts_with("fitted"))
        .map(|(k, _)| *k)
        .collect();
    p.source = format!(
        "rover-mdo soil fit: {} fitted to {}; {} from base soil '{}'",
        fitted.join(", "),
        [&a.pressure_sinkage, &a.shear_peak, &a.shear_curve]
            .into_iter()
            .flatten()
            .map(|p| file_name(p))
            .collect::<Vec<_>>()
            .join(", "),
        rest.join(", "),
        a.base_soil
    );
    (p, origin)
}

fn reports(fits: &Fits) -> Vec<&FitReport> {
    let mut v = Vec::new();
    if let Some((_, _, f)) = &fits.ps {
        v.push(&f.report);
    }
    if let Some((_, _, f)) = &fits.peak {
        v.push(&f.report);
    }
    if let Some((_, _, f)) = &fits.curve {
        v.push(&f.report);
    }
    if let Some(f) = &fits.plateau_mc {
        v.push(&f.report);
    }
    v
}

fn provenance(a: &FitArgs, fits: &Fits, origin: &Origins) -> String {
    let mut s = format!("Soil '{}' written by rover-mdo soil fit.\n", a.name);
    for (k, o) in origin {
        s.push_str(&format!("{k}: {o}\n"));
    }
    for r in reports(fits) {
        s.push_str(&format!(
            "{}: n = {}, rmse = {:.6e}, R² = {:.6}\n",
            r.what, r.n_points, r.rmse, r.r_squared
        ));
        for p in &r.params {
            s.push_str(&format!(
                "  {} = {:.6e} ± {:.3e} {}\n",
                p.name, p.value, p.std_error, p.unit
            ));
        }
    }
    s
}

/// The parameter table (value, standard error where fitted, origin) and the fit table.
fn tables(soil: &Soil, fits: &Fits, origin: &Origins) -> (Table, Table) {
    let mut t = Table::new(["parameter", "value", "std_error", "unit", "origin"]);
    let find = |name: &str| -> Option<(f64, f64)> {
        reports(fits)
            .into_iter()
            .filter(|r| !r.what.contains("from the shear-curve plateaus") || fits.peak.is_none())
            .find_map(|r| r.param(name).map(|p| (p.value, p.std_error)))
    };
    let orig = |k: &str| {
        origin
            .iter()
            .find(|(n, _)| *n == k)
            .map(|(_, o)| o.clone())
            .unwrap_or_default()
    };
    let ps_origin = orig("pressure_sinkage");
    let ps_fitted = fits.ps.is_some();
    let law = *soil.pressure_sinkage();
    t.push(vec![
        "law".into(),
        law.name().into(),
        Cell::from(None::<f64>),
        "".into(),
        ps_origin.clone().into(),
    ]);
    let ps_rows: Vec<(&str, f64, &str)> = match law {
        rover_physics::soil::PressureSinkage::Bekker { kc, kphi, n } => {
            vec![("kc", kc, "N m^-(n+1)"), ("kphi", kphi, "N m^-(n+2)"), ("n", n, "-")]
        }
        rover_physics::soil::PressureSinkage::Reece {
            kc_prime,
            kphi_prime,
            n,
        } => vec![
            ("kc_prime", kc_prime, "-"),
            ("kphi_prime", kphi_prime, "-"),
            ("n", n, "-"),
        ],
        rover_physics::soil::PressureSinkage::Lumped { keq, n } => {
            vec![("keq", keq, "N m^-(n+2)"), ("n", n, "-")]
        }
    };
    for (name, v, unit) in ps_rows {
        let se = if ps_fitted {
            fits.ps
                .as_ref()
                .and_then(|(_, _, f)| f.report.param(name))
                .map(|p| p.std_error)
        } else {
            None
        };
        t.push(vec![
            name.into(),
            v.into(),
            se.into(),
            unit.into(),
            ps_origin.clone().into(),
        ]);
    }
    let p = soil.params();
    let c_se = find("cohesion_pa").map(|x| x.1);
    let phi_se = find("friction_angle_rad").map(|x| x.1.to_degrees());
    let k_se = fits.curve.as_ref().map(|(_, _, f)| f.report.params[0].std_error);
    let rows: [(&str, f64, Option<f64>, &str); 5] = [
        ("cohesion_pa", p.cohesion_pa, c_se, "Pa"),
        ("friction_angle_deg", p.friction_angle_rad.to_degrees(), phi_se, "deg"),
        ("shear_modulus_x_m", p.shear_modulus_x_m, k_se, "m"),
        ("shear_modulus_y_m", p.shear_modulus_y_m, k_se, "m"),
        ("bulk_density_kg_m3", p.bulk_density_kg_m3, None, "kg m^-3"),
    ];
    for (name, v, se, unit) in rows {
        t.push(vec![name.into(), v.into(), se.into(), unit.into(), orig(name).into()]);
    }

    let mut f = Table::new(["fit", "file", "n_points", "dof", "rmse", "rmse_unit", "r_squared"]);
    let mut push = |r: &FitReport, path: &Path| {
        f.push(vec![
            r.what.clone().into(),
            file_name(path).into(),
            r.n_points.into(),
            r.dof.into(),
            r.rmse.into(),
            "Pa".into(),
            r.r_squared.into(),
        ]);
    };
    if let Some((path, _, x)) = &fits.ps {
        push(&x.report, path);
    }
    if let Some((path, _, x)) = &fits.peak {
        push(&x.report, path);
    }
    if let Some((path, _, x)) = &fits.curve {
        push(&x.report, path);
        if let Some(m) = &fits.plateau_mc {
            push(&m.report, path);
        }
    }
    (t, f)
}

/// The data and the fitted curves, one panel per test given: pressure against sinkage
/// (one curve per plate), peak strength against normal stress, shear stress against
/// displacement (one curve per normal stress). Stresses in kPa, lengths in mm.
fn fit_plot(path: &Path, soil: &Soil, fits: &Fits, gravity_m_s2: f64) -> Result<()> {
    let mut panels = Vec::new();
    if let Some((_, pts, f)) = &fits.ps {
        let mut c = LineChart::new(
            format!("Pressure–sinkage ({})", f.law.name()),
            "sinkage (mm)",
            "pressure (kPa)",
        );
        let gamma = soil.bulk_density_kg_m3() * gravity_m_s2;
        let zmax = pts.iter().fold(0.0_f64, |m, p| m.max(p.sinkage_m));
        for b in plate_widths(pts) {
            let data: Vec<(f64, f64)> = pts
                .iter()
                .filter(|p| p.width_m == b)
                .map(|p| (p.sinkage_m * 1e3, p.pressure_pa * 1e-3))
                .collect();
            c.series
                .push(Series::new(format!("b = {} mm, data", b * 1e3), data, Style::Points));
            let curve: Vec<(f64, f64)> = (0..=100)
                .map(|i| {
                    let z = zmax * i as f64 / 100.0;
                    (z * 1e3, f.law.pressure(z, b, soil.cohesion_pa(), gamma) * 1e-3)
                })
                .collect();
            c.series
                .push(Series::new(format!("b = {} mm, fit", b * 1e3), curve, Style::Line));
        }
        panels.push(c);
    }
    if let Some((_, pts, f)) = &fits.peak {
        let mut c = LineChart::new("Mohr–Coulomb", "normal stress (kPa)", "peak shear strength (kPa)");
        c.series.push(Series::new(
            "data",
            pts.iter()
                .map(|p| (p.normal_stress_pa * 1e-3, p.shear_strength_pa * 1e-3))
                .collect(),
            Style::Points,
        ));
        let smax = pts.iter().fold(0.0_f64, |m, p| m.max(p.normal_stress_pa));
        let t = f.friction_angle_rad.tan();
        c.series.push(Series::new(
            format!(
                "c = {:.0} Pa, φ = {:.2}°",
                f.cohesion_pa,
                f.friction_angle_rad.to_degrees()
            ),
            vec![
                (0.0, f.cohesion_pa * 1e-3),
                (smax * 1e-3, (f.cohesion_pa + smax * t) * 1e-3),
            ],
            Style::Line,
        ));
        panels.push(c);
    }
    if let Some((_, pts, f)) = &fits.curve {
        let mut c = LineChart::new(
            format!("Janosi–Hanamoto, K = {:.3} mm", f.modulus_m * 1e3),
            "shear displacement (mm)",
            "shear stress (kPa)",
        );
        let jmax = pts.iter().fold(0.0_f64, |m, p| m.max(p.displacement_m));
        for cv in &f.curves {
            let s = cv.normal_stress_pa;
            let data: Vec<(f64, f64)> = pts
                .iter()
                .filter(|p| p.normal_stress_pa == s)
                .map(|p| (p.displacement_m * 1e3, p.shear_stress_pa * 1e-3))
                .collect();
            c.series
                .push(Series::new(format!("σ = {} kPa, data", s * 1e-3), data, Style::Points));
            let curve: Vec<(f64, f64)> = (0..=100)
                .map(|i| {
                    let j = jmax * i as f64 / 100.0;
                    (j * 1e3, janosi_hanamoto(cv.shear_strength_pa, j, f.modulus_m) * 1e-3)
                })
                .collect();
            c.series
                .push(Series::new(format!("σ = {} kPa, fit", s * 1e-3), curve, Style::Line));
        }
        panels.push(c);
    }
    let columns = panels.len().clamp(1, 3);
    Figure::new(format!("Soil fit: {}", soil.name()), columns, panels).save(path)?;
    Ok(())
}
