//! `rover-mdo wheel`: the single-wheel model at one operating point, and `wheel sweep`
//! over slip, load and slip angle.

use super::FormatArg;
use super::soil::soil_from_flags;
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand, ValueEnum};
use rover_design::testbed::SweepPoint;
use rover_io::wheel_file::{EQUILIBRIUM_COLUMNS, equilibrium_values};
use rover_io::{Cell, ContactFile, Table, WheelFile};
use rover_physics::PhysicsError;
use rover_physics::wheel::{ContactParams, Grousers, WheelGeometry, WheelTerrain};
use std::path::PathBuf;

/// `rover-mdo wheel ...`
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct WheelArgs {
    #[command(subcommand)]
    command: Option<WheelCommand>,
    #[command(flatten)]
    flags: WheelFlags,
}

#[derive(Debug, Subcommand)]
enum WheelCommand {
    /// Sweep the load equilibrium over slip (and load and slip angle): `--slip 0:0.9:0.05`.
    #[command(after_help = rover_physics::limits::WHEEL_SWEEP_HELP)]
    Sweep(SweepArgs),
    /// Fit wheel–soil model parameters to single-wheel test data.
    Calibrate(super::calibrate::CalibrateArgs),
    /// The model's error on single-wheel tests, base and cross-validated calibration.
    Validate(super::validate::ValidateArgs),
}

#[derive(Debug, Args)]
struct SweepArgs {
    #[command(flatten)]
    flags: WheelFlags,
    /// Output directory: writes the table as `sweep.csv` there instead of printing it
    /// (created if missing).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write the table as CSV to this file instead of printing it.
    #[arg(long)]
    csv: Option<PathBuf>,
}

/// Flags shared by `wheel` and `wheel sweep`. Each numeric flag may instead come from
/// `--wheel-file`; a flag given on the command line wins.
#[derive(Debug, Args, Clone)]
pub struct WheelFlags {
    /// Soil preset name (see `soil list`); default kls1, or the `[soil]` of --wheel-file.
    #[arg(long)]
    soil: Option<String>,
    /// Soil TOML file (overrides --soil).
    #[arg(long)]
    soil_file: Option<PathBuf>,
    /// Wheel TOML file with geometry, contact parameters and operating point.
    #[arg(long)]
    wheel_file: Option<PathBuf>,
    /// Rim radius r [m]. Old name `--radius`, deprecated.
    #[arg(long = "wheel-radius-m", alias = "radius", allow_hyphen_values = true)]
    radius: Option<f64>,
    /// Wheel width b [m]. Old name `--width`, deprecated.
    #[arg(long = "wheel-width-m", alias = "width", allow_hyphen_values = true)]
    width: Option<f64>,
    /// Normal load W [N]; in a sweep also a list or range `start:stop:step`. Old name
    /// `--load`, deprecated.
    #[arg(long = "load-n", alias = "load", allow_hyphen_values = true)]
    load: Option<String>,
    /// Slip ratio λ in [-1, 1]; in a sweep also a list or range `start:stop:step`.
    #[arg(long, allow_hyphen_values = true)]
    slip: Option<String>,
    /// Slip angle β [deg] in (-90, 90); in a sweep also a list or range.
    #[arg(long, allow_hyphen_values = true)]
    slip_angle_deg: Option<String>,
    /// Number of grousers N (0: smooth wheel).
    #[arg(long)]
    grousers: Option<u32>,
    /// Grouser height h [m]. Old name `--grouser-height`, deprecated.
    #[arg(long = "grouser-height-m", alias = "grouser-height", allow_hyphen_values = true)]
    grouser_height: Option<f64>,
    /// Grouser thickness tg [m]. Old name `--grouser-thickness`, deprecated.
    #[arg(
        long = "grouser-thickness-m",
        alias = "grouser-thickness",
        allow_hyphen_values = true
    )]
    grouser_thickness: Option<f64>,
    /// Gravity g [m/s²] (default 9.81, the Earth testbed; the Moon is 1.625). Old name
    /// `--gravity`, deprecated.
    #[arg(long = "gravity-m-s2", alias = "gravity", allow_hyphen_values = true)]
    gravity: Option<f64>,
    /// a0 in θm = (a0 + a1 λ) θf (default 0.4).
    #[arg(long, allow_hyphen_values = true)]
    a0: Option<f64>,
    /// a1 in θm = (a0 + a1 λ) θf (default 0.15).
    #[arg(long, allow_hyphen_values = true)]
    a1: Option<f64>,
    /// Rebound ratio κ of the exit angle (default 0).
    #[arg(long, allow_hyphen_values = true)]
    rebound_ratio: Option<f64>,
    /// Slip-sinkage coefficient n1 in n = n0 + n1 λ (default 0).
    #[arg(long, allow_hyphen_values = true)]
    slip_sinkage_n1: Option<f64>,
    /// Gauss–Legendre nodes per segment (default 8).
    #[arg(long)]
    nodes: Option<usize>,
    /// How longitudinal and lateral shear combine (default resultant, which keeps the shear
    /// within Mohr–Coulomb at a slip angle; independent is the seed's form).
    #[arg(long, value_enum)]
    shear: Option<ShearArg>,
    /// Leave side-face bulldozing out of the lateral force.
    #[arg(long)]
    no_bulldozing: bool,
    /// Wheel–soil interface friction angle δ [deg]: the shear on a smooth rim is at most
    /// ca + σ tan δ (default: no interface limit).
    #[arg(long, allow_hyphen_values = true)]
    interface_friction_angle_deg: Option<f64>,
    /// Wheel–soil adhesion ca [Pa], with the interface friction angle (default 0). Old name
    /// `--adhesion`, deprecated.
    #[arg(long = "adhesion-pa", alias = "adhesion", allow_hyphen_values = true)]
    adhesion: Option<f64>,
    /// Ding et al. 2011's lug model: the wheel acts as a smooth one of radius r + λs h plus
    /// the thrust of the lug faces, with this λs in [0, 1] (default: the seed's
    /// equivalent stress).
    #[arg(long, allow_hyphen_values = true)]
    lug_height_ratio: Option<f64>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    format: FormatArg,
    /// Plot DP/W, sinkage and torque against slip to this file (.svg or .png).
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ShearArg {
    Independent,
    Resultant,
}

/// A resolved single-wheel setup: the model plus the operating points asked for.
pub struct WheelSetup {
    /// The validated model.
    pub model: WheelTerrain,
    /// Loads \[N\].
    pub loads: Vec<f64>,
    /// Slips \[-\].
    pub slips: Vec<f64>,
    /// Slip angles \[deg\].
    pub slip_angles_deg: Vec<f64>,
}

/// Parse `v`, `a,b,c` or `start:stop:step` (inclusive of stop) into a list of values.
pub fn parse_values(flag: &str, spec: &str) -> Result<Vec<f64>> {
    let mut out = Vec::new();
    for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let num = |s: &str| -> Result<f64> {
            let v: f64 = s.trim().parse().map_err(|_| anyhow!("{flag}: '{s}' is not a number"))?;
            if !v.is_finite() {
                bail!("{flag}: {v} is not a finite number");
            }
            Ok(v)
        };
        let fields: Vec<&str> = part.split(':').collect();
        match fields.as_slice() {
            [v] => out.push(num(v)?),
            [a, b, s] => {
                let (a, b, s) = (num(a)?, num(b)?, num(s)?);
                if s <= 0.0 {
                    bail!("{flag}: step = {s} in '{part}' is out of range: valid range is (0, inf)");
                }
                if b < a {
                    bail!("{flag}: stop {b} is below start {a} in '{part}'");
                }
                let n = ((b - a) / s + 1e-9).floor() as usize + 1;
                if n > 100_000 {
                    bail!("{flag}: '{part}' makes {n} values; at most 100000 are allowed");
                }
                // Rounded to 12 decimals so that 0:0.9:0.05 ends at 0.9, not 0.8999999999999999.
                out.extend((0..n).map(|i| ((a + s * i as f64) * 1e12).round() / 1e12));
            }
            _ => bail!("{flag}: '{part}' is neither a number nor start:stop:step"),
        }
    }
    if out.is_empty() {
        bail!("{flag}: no value given");
    }
    if out.len() > 100_000 {
        bail!(
            "{flag}: '{spec}' makes {} values; at most 100000 are allowed",
            out.len()
        );
    }
    Ok(out)
}

impl WheelFlags {
    /// Resolve flags and the optional wheel file into a validated model and operating points.
    pub fn resolve(&self) -> Result<WheelSetup> {
        let file = match &self.wheel_file {
            Some(p) => rover_io::load_wheel_file(p).context("--wheel-file")?,
            None => WheelFile::default(),
        };
        let radius = self
            .radius
            .or(file.radius_m)
            .ok_or_else(|| anyhow!("missing --wheel-radius-m (or radius_m in --wheel-file)"))?;
        let width = self
            .width
            .or(file.width_m)
            .ok_or_else(|| anyhow!("missing --wheel-width-m (or width_m in --wheel-file)"))?;
        let grousers = Grousers {
            count: self.grousers.or(file.grousers).unwrap_or(0),
            height_m: self.grouser_height.or(file.grouser_height_m).unwrap_or(0.0),
            thickness_m: self.grouser_thickness.or(file.grouser_thickness_m).unwrap_or(0.0),
        };
        let geometry = WheelGeometry::new(radius, width, grousers).context("wheel")?;
        let (radius_key, width_key) = (
            if self.radius.is_some() {
                "--wheel-radius-m"
            } else {
                "radius_m"
            },
            if self.width.is_some() {
                "--wheel-width-m"
            } else {
                "width_m"
            },
        );
        for w in rover_physics::limits::wheel_size_warnings(radius_key, radius, width_key, width) {
            eprintln!("warning: {w}");
        }
        let soil = match (&file.soil, &self.soil, &self.soil_file) {
            (Some(s), None, None) => s
                .validate(
                    self.wheel_file
                        .as_deref()
                        .unwrap_or(std::path::Path::new("--wheel-file")),
                )
                .context("--wheel-file [soil]")?,
            _ => soil_from_flags(self.soil.as_deref(), self.soil_file.as_ref(), "kls1")?,
        };
        let contact = ContactFile {
            a0: self.a0.or(file.contact.a0),
            a1: self.a1.or(file.contact.a1),
            rebound_ratio: self.rebound_ratio.or(file.contact.rebound_ratio),
            slip_sinkage_n1: self.slip_sinkage_n1.or(file.contact.slip_sinkage_n1),
            shear: self
                .shear
                .map(|s| match s {
                    ShearArg::Independent => rover_io::wheel_file::ShearModeFile::Independent,
                    ShearArg::Resultant => rover_io::wheel_file::ShearModeFile::Resultant,
                })
                .or(file.contact.shear),
            nodes: self.nodes.or(file.contact.nodes),
            bulldozing: if self.no_bulldozing {
                Some(false)
            } else {
                file.contact.bulldozing
            },
            interface_friction_angle_deg: self
                .interface_friction_angle_deg
                .or(file.contact.interface_friction_angle_deg),
            adhesion_pa: self.adhesion.or(file.contact.adhesion_pa),
            rut_memory: file.contact.rut_memory,
            rut_k0_n_m3: file.contact.rut_k0_n_m3,
            rut_au_n_m4: file.contact.rut_au_n_m4,
            lug_height_ratio: self.lug_height_ratio.or(file.contact.lug_height_ratio),
        };
        let contact: ContactParams = contact.resolve();
        let gravity = self.gravity.or(file.gravity_m_s2).unwrap_or(9.81);
        let model = WheelTerrain::new(geometry, soil, contact, gravity).context("wheel model")?;
        let values = |flag: &str, given: &Option<String>, from_file: Option<f64>, default: Option<f64>| match (
            given,
            from_file.or(default),
        ) {
            (Some(s), _) => parse_values(flag, s),
            (None, Some(v)) => Ok(vec![v]),
            (None, None) => Err(anyhow!("missing {flag}")),
        };
        Ok(WheelSetup {
            loads: values("--load-n", &self.load, file.load_n, None)?,
            slips: values("--slip", &self.slip, file.slip, None)?,
            slip_angles_deg: values("--slip-angle-deg", &self.slip_angle_deg, file.slip_angle_deg, Some(0.0))?,
            model,
        })
    }
}

/// Column names of wheel tables (fixed in docs/nomenclature.md).
pub fn columns() -> Vec<&'static str> {
    let mut c = vec!["slip", "slip_angle_deg", "load_n", "sinkage_m", "rim_sinkage_m"];
    c.extend(EQUILIBRIUM_COLUMNS);
    c.extend(["iterations", "status"]);
    c
}

/// One table row for a sweep point; a failed point keeps its inputs and its status.
pub fn row(p: &SweepPoint) -> Vec<Cell> {
    let inputs = [
        Cell::Num(p.slip),
        Cell::Num(p.slip_angle_rad.to_degrees()),
        Cell::Num(p.load_n),
    ];
    match &p.result {
        Ok(e) => {
            let f = &e.forces;
            let mut r = inputs.to_vec();
            r.extend([f.sinkage_m.into(), f.rim_sinkage_m.into()]);
            r.extend(equilibrium_values(e).map(Cell::from));
            r.extend([e.iterations.into(), "ok".into()]);
            r
        }
        Err(err) => {
            let mut r = inputs.to_vec();
            r.extend(std::iter::repeat_n(Cell::Empty, columns().len() - 4));
            r.push(
                match err {
                    PhysicsError::Buried { .. } => "buried",
                    PhysicsError::NoConvergence { .. } => "no-convergence",
                    _ => "invalid",
                }
                .into(),
            );
            r
        }
    }
}

/// Run `wheel` or `wheel sweep`.
pub fn run(a: WheelArgs) -> Result<()> {
    match a.command {
        None => single(&a.flags),
        Some(WheelCommand::Sweep(s)) => sweep(&s),
        Some(WheelCommand::Calibrate(c)) => super::calibrate::run(&c),
        Some(WheelCommand::Validate(v)) => super::validate::run(&v),
    }
}

fn single(flags: &WheelFlags) -> Result<()> {
    let setup = flags.resolve()?;
    let one = |flag: &str, v: &[f64]| -> Result<f64> {
        match v {
            [x] => Ok(*x),
            _ => bail!("{flag} takes one value here; use `rover-mdo wheel sweep` for lists and ranges"),
        }
    };
    let load = one("--load-n", &setup.loads)?;
    let slip = one("--slip", &setup.slips)?;
    let beta_deg = one("--slip-angle-deg", &setup.slip_angles_deg)?;
    check_slip_angle_deg(beta_deg)?;
    let e = setup
        .model
        .equilibrium(load, slip, beta_deg.to_radians(), None)
        .context("load equilibrium")?;
    let mut t = Table::new(columns());
    t.push(row(&SweepPoint {
        slip,
        slip_angle_rad: beta_deg.to_radians(),
        load_n: load,
        result: Ok(e),
    }));
    print!("{}", render_single(&t, flags.format));
    if let Some(p) = &flags.plot {
        bail!(
            "--plot needs a range of slips: use `rover-mdo wheel sweep --slip 0:0.9:0.05 --plot {}`",
            p.display()
        );
    }
    Ok(())
}

fn render_single(t: &Table, f: FormatArg) -> String {
    match f {
        FormatArg::Table => {
            // One quantity per line reads better than a 16-column row.
            let mut out = String::new();
            let width = t.columns().iter().map(String::len).max().unwrap_or(0);
            let row = &t.rows()[0];
            for (name, cell) in t.columns().iter().zip(row) {
                let v = match cell {
                    Cell::Num(v) => format!("{v:.6}"),
                    Cell::Int(v) => v.to_string(),
                    Cell::Text(s) => s.clone(),
                    Cell::Empty => "-".into(),
                };
                out.push_str(&format!("{name:<width$}  {v}\n"));
            }
            out
        }
        FormatArg::Csv => t.to_csv(),
        FormatArg::Json => {
            let obj = t.row_object(&t.rows()[0]);
            format!("{}\n", serde_json::to_string_pretty(&obj).unwrap_or_default())
        }
    }
}

fn check_slip_angle_deg(v: f64) -> Result<()> {
    if !(v.is_finite() && v > -90.0 && v < 90.0) {
        bail!("--slip-angle-deg = {v} is out of range: valid range is (-90, 90)");
    }
    Ok(())
}

fn sweep(a: &SweepArgs) -> Result<()> {
    let csv = super::output_file(a.out.as_deref(), a.csv.as_deref(), "sweep.csv", "--csv")?;
    if let Some(p) = &a.flags.plot {
        super::check_output_file("--plot", p)?;
    }
    let setup = a.flags.resolve()?;
    for &b in &setup.slip_angles_deg {
        check_slip_angle_deg(b)?;
    }
    for &s in &setup.slips {
        rover_physics::wheel::check_operating_point(s, 0.0).context("--slip")?;
    }
    for &w in &setup.loads {
        rover_physics::error::positive("load_n", w).context("--load-n")?;
    }
    rover_physics::limits::within_budget(
        "--load-n, --slip, --slip-angle-deg",
        "sweep points loads × slips × slip angles",
        setup.loads.len() as f64 * setup.slips.len() as f64 * setup.slip_angles_deg.len() as f64,
        rover_physics::limits::MAX_WHEEL_SWEEP_POINTS,
    )?;
    let mut t = Table::new(columns());
    let mut points = Vec::new();
    for &load in &setup.loads {
        for &beta in &setup.slip_angles_deg {
            let pts = rover_design::testbed::slip_sweep(&setup.model, load, beta.to_radians(), &setup.slips);
            for p in &pts {
                t.push(row(p));
            }
            points.push(pts);
        }
    }
    // With --out or --csv the table goes to the file alone; without, to standard output.
    match &csv {
        Some(out) => {
            rover_io::error::write_file(out, t.to_csv().as_bytes())?;
            eprintln!("wrote {}", out.display());
        }
        None => print!("{}", t.render(a.flags.format.into())),
    }
    if let Some(p) = &a.flags.plot {
        super::plots::slip_sweep_plot(p, &points)?;
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}
