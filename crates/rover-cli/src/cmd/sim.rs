//! `rover-mdo sim` (alias `simulate`): drive a rover through one of the seed's scenarios, on
//! the scenario's plane, on a generated crater field or on a DEM, and write the time series
//! (CSV), the summary (printed, and JSON) and plots (trajectory over shaded relief, time
//! series). The run comes from the flags, or from a scenario file (`rover_io::scenario_file`)
//! whose keys the flags override. See `docs/dynamics.md`.

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use rover_io::plot::{Figure, LineChart, Marker, Series, Style};
use rover_io::{Cell, Format, Table};
use rover_physics::rover::{Rover, RoverParams};
use rover_physics::sim::{
    Drive, Ground, Output, Path as SimPath, Plane, SCENARIO_PRESETS, Scenario, WithRocks, simulate,
};
use rover_physics::terrain::{self, CraterField, GridSpec, HeightMap, Rock, RockField};
use rover_physics::wheel::{ContactParams, RepetitiveLoading, WheelGeometry, WheelTerrain};
use std::path::{Path, PathBuf};

use super::soil::soil_from_flags;

/// Generated terrain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TerrainArg {
    /// The scenario's analytic plane.
    Plane,
    /// The scenario's plane with a seeded field of degraded craters (0.5–3 m, depth/diameter
    /// 0.02–0.05, half the lunar equilibrium density), on a 5 cm grid.
    Craters,
}

/// `rover-mdo sim ...`
#[derive(Debug, Args)]
pub struct SimArgs {
    /// Scenario file (TOML): keys mirror the flags (`preset`, `rover_file`, `soil`, `dem`,
    /// `duration_s`, ...); flags given here override it. Paths in it are relative to it.
    scenario_file: Option<PathBuf>,
    /// Scenario preset: flat, climb-2.2, descend-2.2, side-2.2 or climb-7 (seed §5,
    /// docs/model.md §5); default flat.
    #[arg(long, visible_alias = "preset")]
    scenario: Option<String>,
    /// Rover file (TOML); default the reference rover of docs/model.md §4.
    #[arg(long)]
    rover_file: Option<PathBuf>,
    /// Replace the rover's wheel by a smooth wheel of this radius [m] (with --wheel-width-m).
    /// Old name `--wheel-radius`, deprecated.
    #[arg(
        long = "wheel-radius-m",
        alias = "wheel-radius",
        requires = "wheel_width",
        allow_negative_numbers = true
    )]
    wheel_radius: Option<f64>,
    /// Width of the replacement wheel [m]. Old name `--wheel-width`, deprecated.
    #[arg(
        long = "wheel-width-m",
        alias = "wheel-width",
        requires = "wheel_radius",
        allow_negative_numbers = true
    )]
    wheel_width: Option<f64>,
    /// Soil preset (see `soil list`); default kls1.
    #[arg(long)]
    soil: Option<String>,
    /// Soil TOML file (overrides --soil).
    #[arg(long)]
    soil_file: Option<PathBuf>,
    /// Drive on a DEM (.asc, .tif/.tiff, .img/.lbl) instead of the scenario's plane, along
    /// +x through the middle of the map.
    #[arg(long, conflicts_with = "terrain")]
    dem: Option<PathBuf>,
    /// Generated terrain over the scenario's plane.
    #[arg(long, value_enum)]
    terrain: Option<TerrainArg>,
    /// Seed of the generated terrain and rocks (ChaCha8); default 1.
    #[arg(long)]
    seed: Option<u64>,
    /// Put rigid rocks on the ground: the rock abundance k of Golombek & Rapp (1997), the
    /// fraction of the area covered by rocks, in (0, 0.5] (lunar maria: well under 0.01;
    /// young crater ejecta: more). Rocks 0.05–1.5 m across, half as high, none within 1 m
    /// of the start.
    #[arg(long, allow_negative_numbers = true)]
    rocks: Option<f64>,
    /// Rover time to simulate [s]; default the scenario's 600 s (on a DEM, at most the time
    /// to cross the map).
    #[arg(long, allow_negative_numbers = true)]
    duration_s: Option<f64>,
    /// Time step [s]; default the scenario's 0.05 s.
    #[arg(long, allow_negative_numbers = true)]
    dt_s: Option<f64>,
    /// Hold every wheel at this slip, the speed held by a drawbar load (the seed's drive;
    /// default, with λ = 0.2).
    #[arg(long, conflicts_with = "speed", allow_negative_numbers = true)]
    slip: Option<f64>,
    /// Free rover: the wheels follow the commanded speed and the slip is whatever the
    /// forces make it.
    #[arg(long)]
    speed: bool,
    /// Commanded speed [m/s]; default 0.05.
    #[arg(long, allow_negative_numbers = true)]
    speed_m_s: Option<f64>,
    /// Interval of the time-series rows [s]; default 1.
    #[arg(long, allow_negative_numbers = true)]
    output_every_s: Option<f64>,
    /// Output directory: writes `timeseries.csv`, `summary.json` and, with `--plot`,
    /// `trajectory.svg` and `trajectory-series.svg` (created if missing).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Time-series CSV to write (besides, or instead of, `--out`).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Also write the summary as JSON to this file.
    #[arg(long)]
    summary_json: Option<PathBuf>,
    /// Plot the trajectory over shaded relief and the time series: into `--out` without a
    /// value, or to this file (PNG or SVG, by extension), the time series beside it as
    /// `<name>-series.<ext>`.
    #[arg(long, num_args = 0..=1)]
    plot: Option<Option<PathBuf>>,
    /// Rut memory: each rear wheel runs in the rut of the wheel ahead on its side, the soil
    /// below the rut following Wong's unload–reload law (LETE sand constants; docs/wheel.md).
    #[arg(long)]
    rut_memory: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// The ground of a run, with its rigid rocks (none unless `--rocks`).
enum Terrain {
    Plane(WithRocks<Plane>),
    Map(WithRocks<HeightMap>),
}

impl Terrain {
    fn ground(&self) -> &dyn Ground {
        match self {
            Terrain::Plane(p) => p,
            Terrain::Map(m) => m,
        }
    }
    fn rocks(&self) -> Vec<Rock> {
        let r = match self {
            Terrain::Plane(p) => p.rocks(),
            Terrain::Map(m) => m.rocks(),
        };
        r.iter().map(|r| r.rock).collect()
    }
}

/// Smallest and largest rock diameters `--rocks` places \[m\].
const ROCK_DIAMETERS_M: (f64, f64) = (0.05, 1.5);

/// A seeded Golombek–Rapp rock field of abundance `k` over `extent` (x0, y0, x1, y1), less
/// the rocks within 1 m of `start` (the rover starts on clear ground).
fn rock_field(k: f64, seed: u64, extent: (f64, f64, f64, f64), start: [f64; 2]) -> Result<Vec<Rock>> {
    let field = RockField {
        abundance: k,
        min_diameter_m: ROCK_DIAMETERS_M.0,
        max_diameter_m: ROCK_DIAMETERS_M.1,
        height_ratio: 0.5,
        seed,
    };
    let (x0, y0, x1, y1) = extent;
    let grid = GridSpec::covering(x0, y0, x1 - x0, y1 - y0, 0.5)?;
    let rocks = field.sample(&grid).context("--rocks")?;
    Ok(rocks
        .into_iter()
        .filter(|r| (r.x_m - start[0]).hypot(r.y_m - start[1]) > 1.0 + 0.5 * r.diameter_m)
        .collect())
}

/// The run: the flags over the scenario file over the defaults.
struct Run {
    preset: String,
    rover_file: Option<PathBuf>,
    wheel: Option<(f64, f64)>,
    soil: Option<String>,
    soil_file: Option<PathBuf>,
    dem: Option<PathBuf>,
    terrain: TerrainArg,
    seed: u64,
    rocks: Option<f64>,
    duration_s: Option<f64>,
    dt_s: Option<f64>,
    speed_drive: bool,
    slip: f64,
    speed_m_s: f64,
    output_every_s: Option<f64>,
}

impl Run {
    fn new(a: &SimArgs) -> Result<Run> {
        let f = match &a.scenario_file {
            Some(p) => rover_io::load_scenario_file(p)?,
            None => rover_io::ScenarioFile::default(),
        };
        let terrain_file = match f.terrain.as_deref() {
            Some("craters") => Some(TerrainArg::Craters),
            Some(_) => Some(TerrainArg::Plane),
            None => None,
        };
        let cli_wheel = a.wheel_radius.zip(a.wheel_width);
        let cli_soil = a.soil.is_some() || a.soil_file.is_some();
        let cli_ground = a.dem.is_some() || a.terrain.is_some();
        Ok(Run {
            preset: a.scenario.clone().or(f.preset).unwrap_or_else(|| "flat".into()),
            rover_file: a.rover_file.clone().or(f.rover_file),
            wheel: cli_wheel.or(f.wheel_radius_m.zip(f.wheel_width_m)),
            soil: if cli_soil { a.soil.clone() } else { f.soil },
            soil_file: if cli_soil { a.soil_file.clone() } else { f.soil_file },
            dem: if cli_ground { a.dem.clone() } else { f.dem },
            terrain: if cli_ground { a.terrain } else { terrain_file }.unwrap_or(TerrainArg::Plane),
            seed: a.seed.or(f.seed).unwrap_or(1),
            rocks: a.rocks.or(f.rocks),
            duration_s: a.duration_s.or(f.duration_s),
            dt_s: a.dt_s.or(f.dt_s),
            speed_drive: a.speed || (a.slip.is_none() && f.speed_m_s.is_some()),
            slip: a.slip.or(f.slip).unwrap_or(0.2),
            speed_m_s: a.speed_m_s.or(f.speed_m_s).unwrap_or(0.05),
            output_every_s: a.output_every_s.or(f.output_every_s),
        })
    }
}

fn rover(r: &Run) -> Result<Rover> {
    let mut params = match &r.rover_file {
        Some(p) => rover_io::load_rover(p)?.params().clone(),
        None => RoverParams::reference(),
    };
    if let Some((r, b)) = r.wheel {
        params.wheel = WheelGeometry::smooth(r, b).context("--wheel-radius-m/--wheel-width-m")?;
    }
    params.build().context("rover")
}

/// The map and the straight path along +x through its middle row, 1 m (or a tenth of the
/// length, if less) in from the west and east edges.
fn dem_path(map: &HeightMap) -> Result<SimPath> {
    let g = map.grid();
    let len = g.x_max_m() - g.x0_m();
    let margin = (0.1 * len).min(1.0);
    let y = 0.5 * (g.y0_m() + g.y_max_m());
    if g.y_max_m() - g.y0_m() < 2.0 * margin {
        bail!(
            "--dem: the map is {} m wide; the rover needs at least {} m across its path",
            g.y_max_m() - g.y0_m(),
            2.0 * margin
        );
    }
    SimPath::straight([g.x0_m() + margin, y], 0.0, len - 2.0 * margin).context("--dem")
}

/// The scenario's plane sampled on a grid covering the path, with seeded craters.
fn crater_map(plane: &Plane, path: &SimPath, seed: u64) -> Result<HeightMap> {
    let (x1, _) = path
        .points()
        .iter()
        .fold((f64::NEG_INFINITY, 0.0), |(a, b), p| (a.max(p[0]), b));
    let grid = GridSpec::covering(-1.0, -3.0, x1 + 3.0, 6.0, 0.05)?;
    let (gx, gy) = plane.gradient();
    let mut map = HeightMap::from_fn(grid, |x, y| gx * x + gy * y)?;
    let mut field = CraterField::lunar(0.5, 0.5, 3.0, seed)?;
    field.depth_ratio = (0.02, 0.05);
    let craters = field.sample(map.grid())?;
    terrain::add_craters(&mut map, &craters);
    Ok(map)
}

/// Run `sim`.
pub fn run(a: SimArgs) -> Result<()> {
    if let Some(out) = &a.out
        && out.extension().is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        bail!(
            "--out {}: --out names a directory; write the time series to a file with --csv FILE",
            out.display()
        );
    }
    let plot_into_out = matches!(a.plot, Some(None));
    if plot_into_out && a.out.is_none() {
        bail!("--plot without a file needs --out DIR (or give --plot FILE.svg|.png)");
    }
    let r = Run::new(&a)?;
    if !SCENARIO_PRESETS.contains(&r.preset.as_str()) {
        bail!(
            "--scenario {:?} is not a scenario; use one of {}",
            r.preset,
            SCENARIO_PRESETS.join(", ")
        );
    }
    let rover = rover(&r)?;
    let soil = soil_from_flags(r.soil.as_deref(), r.soil_file.as_ref(), "kls1")?;
    let (mut sc, plane) = Scenario::preset(&r.preset)?;
    let speed = r.speed_m_s;
    sc.drive = if r.speed_drive {
        Drive::Speed { speed_m_s: speed }
    } else {
        Drive::Slip {
            slip: r.slip,
            speed_m_s: speed,
        }
    };
    if let Some(k) = r.rocks
        && !(k > 0.0 && k <= 0.5)
    {
        bail!("--rocks {k}: the rock abundance must be in (0, 0.5]");
    }
    let start = sc.path.points()[0];
    let rocks_over = |extent| -> Result<Vec<Rock>> {
        match r.rocks {
            Some(k) => rock_field(k, r.seed, extent, start),
            None => Ok(Vec::new()),
        }
    };
    let map_extent = |m: &HeightMap| {
        let g = m.grid();
        (g.x0_m(), g.y0_m(), g.x_max_m(), g.y_max_m())
    };
    let (terrain, terrain_name) = match (&r.dem, r.terrain) {
        (Some(path), _) => {
            let map = rover_io::dem::read_dem(path)?;
            sc.path = dem_path(&map)?;
            let crossing = sc.path.length_m() / speed;
            if r.duration_s.is_none() && crossing < sc.duration_s {
                sc.duration_s = crossing;
            }
            let start = sc.path.points()[0];
            let rocks = match r.rocks {
                Some(k) => rock_field(k, r.seed, map_extent(&map), start)?,
                None => Vec::new(),
            };
            let name = path
                .file_name()
                .map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
            (Terrain::Map(WithRocks::new(map, &rocks)?), format!("DEM {name}"))
        }
        (None, TerrainArg::Craters) => {
            let map = crater_map(&plane, &sc.path, r.seed)?;
            let rocks = rocks_over(map_extent(&map))?;
            (
                Terrain::Map(WithRocks::new(map, &rocks)?),
                format!("{} plane with craters (seed {})", r.preset, r.seed),
            )
        }
        (None, TerrainArg::Plane) => {
            let x1 = sc.path.points().iter().fold(f64::NEG_INFINITY, |a, p| a.max(p[0]));
            let rocks = rocks_over((-1.0, -3.0, x1 + 2.0, 3.0))?;
            (
                Terrain::Plane(WithRocks::new(plane, &rocks)?),
                format!("{} plane", r.preset),
            )
        }
    };
    let terrain_name = match r.rocks {
        Some(k) => format!("{terrain_name}, rocks k = {k} (seed {})", r.seed),
        None => terrain_name,
    };
    sc.override_timing(r.duration_s, r.dt_s, r.output_every_s);
    sc.validate().context("scenario")?;
    // One run per output directory, held until the outputs are written.
    let _run_dir = a.out.as_deref().map(rover_io::run::RunDir::acquire).transpose()?;
    let contact = ContactParams {
        rut_memory: a.rut_memory.then(RepetitiveLoading::default),
        ..ContactParams::default()
    };
    let wt = WheelTerrain::new(rover.params().wheel, soil, contact, sc.gravity_m_s2).context("wheel model")?;

    let steps = (sc.duration_s / sc.dt_s).round() as u64;
    let bar = if a.quiet || steps < 50_000 {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(1000)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {percent}% of rover time, {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let out = simulate(&rover, &wt, terrain.ground(), &sc, &mut |f| {
        bar.set_position((f * 1000.0) as u64)
    })
    .context("simulation")?;
    bar.finish_and_clear();

    let csv = time_series(&out).to_csv();
    let json = serde_json::to_string_pretty(&out.summary)? + "\n";
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).with_context(|| format!("--out {}", dir.display()))?;
        rover_io::error::write_file(&dir.join("timeseries.csv"), csv.as_bytes())?;
        rover_io::error::write_file(&dir.join("summary.json"), json.as_bytes())?;
        if plot_into_out {
            plots(&dir.join("trajectory.svg"), &out, &terrain, &terrain_name, &sc)?;
        }
    }
    if let Some(p) = &a.csv {
        rover_io::error::write_file(p, csv.as_bytes())?;
    }
    if let Some(p) = &a.summary_json {
        rover_io::error::write_file(p, json.as_bytes())?;
    }
    if let Some(Some(p)) = &a.plot {
        plots(p, &out, &terrain, &terrain_name, &sc)?;
    }
    print!("{}", summary_table(&out).render(Format::Table));
    if let (Some(t), Some(at)) = (out.summary.stopped_at_s, out.summary.stopped_at_m) {
        eprintln!(
            "note: the rover stopped at t = {t:.1} s at ({:.2}, {:.2}) m{}",
            at[0],
            at[1],
            if out.summary.stopped_by_rock {
                ", against a rock"
            } else {
                ""
            }
        );
    }
    Ok(())
}

/// The time series: one row per output instant.
pub fn time_series(out: &Output) -> Table {
    let nw = out.rows.first().map_or(0, |r| r.wheels.len());
    let ns = out.rows.first().map_or(0, |r| r.suspension_rad.len());
    let mut cols: Vec<String> = [
        "t_s",
        "x_m",
        "y_m",
        "z_m",
        "roll_rad",
        "pitch_rad",
        "yaw_rad",
        "v_forward_m_s",
        "v_left_m_s",
        "v_up_m_s",
        "omega_roll_rad_s",
        "omega_pitch_rad_s",
        "omega_yaw_rad_s",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    cols.extend((0..ns).map(|k| format!("suspension{k}_rad")));
    cols.extend(
        [
            "cross_track_m",
            "drawbar_load_n",
            "power_obtained_w",
            "power_used_w",
            "energy_j",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    for i in 0..nw {
        for q in [
            "sinkage_m",
            "slip",
            "slip_angle_rad",
            "fx_n",
            "fy_n",
            "fz_n",
            "torque_nm",
            "motor_torque_nm",
            "omega_rad_s",
            "power_w",
            "contact_angle_rad",
            "rock_force_n",
        ] {
            cols.push(format!("w{i}_{q}"));
        }
    }
    let mut t = Table::new(cols);
    for r in &out.rows {
        let mut row: Vec<Cell> = vec![r.t_s.into()];
        row.extend(r.pos_m.iter().map(|&x| Cell::from(x)));
        row.extend([r.roll_rad, r.pitch_rad, r.yaw_rad].map(Cell::from));
        row.extend(r.vel_body_m_s.iter().map(|&x| Cell::from(x)));
        row.extend(r.omega_body_rad_s.iter().map(|&x| Cell::from(x)));
        row.extend(r.suspension_rad.iter().map(|&x| Cell::from(x)));
        row.extend(
            [
                r.cross_track_m,
                r.drawbar_load_n,
                r.power_obtained_w,
                r.power_used_w,
                r.energy_j,
            ]
            .map(Cell::from),
        );
        for w in &r.wheels {
            row.extend(
                [
                    w.sinkage_m,
                    w.slip,
                    w.slip_angle_rad,
                    w.fx_n,
                    w.fy_n,
                    w.fz_n,
                    w.torque_nm,
                    w.motor_torque_nm,
                    w.omega_rad_s,
                    w.power_w,
                    w.contact_angle_rad,
                    w.rock_force_n,
                ]
                .map(Cell::from),
            );
        }
        t.push(row);
    }
    t
}

/// The summary as `metric, value` rows (the JSON keys).
fn summary_table(out: &Output) -> Table {
    let mut t = Table::new(["metric", "value"]);
    if let Ok(serde_json::Value::Object(m)) = serde_json::to_value(&out.summary) {
        // Nested objects (the settle report) one row per field, `settle.residual_n`.
        let mut flat = Vec::new();
        for (k, v) in m {
            match v {
                serde_json::Value::Object(inner) => {
                    flat.extend(inner.into_iter().map(|(ik, iv)| (format!("{k}.{ik}"), iv)));
                }
                other => flat.push((k, other)),
            }
        }
        for (k, v) in flat {
            match v {
                serde_json::Value::Number(n) => t.push(vec![k.into(), number_cell(&n)]),
                serde_json::Value::String(s) => t.push(vec![k.into(), Cell::from(s)]),
                serde_json::Value::Array(a) => {
                    // final_loads_n: one row per wheel, `final_loads_n[i]`.
                    for (i, x) in a.iter().enumerate() {
                        t.push(vec![
                            format!("{k}[{i}]").into(),
                            x.as_number().map_or(Cell::Empty, number_cell),
                        ]);
                    }
                }
                other => t.push(vec![k.into(), Cell::from(other.to_string())]),
            }
        }
    }
    t
}

/// A summary number as a cell: counts (integers in the JSON) print as integers, "steps 600".
fn number_cell(n: &serde_json::Number) -> Cell {
    n.as_i64()
        .map_or_else(|| Cell::from(n.as_f64().unwrap_or(f64::NAN)), Cell::Int)
}

/// Pixels of a relief plot outside its plot area (axes, labels, title, colour bar): width,
/// height.
const RELIEF_MARGIN_PX: (f64, f64) = (225.0, 142.0);

/// `<stem>-series.<ext>` beside `path`.
fn series_path(path: &Path) -> PathBuf {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("sim");
    let ext = path.extension().and_then(|s| s.to_str()).unwrap_or("svg");
    path.with_file_name(format!("{stem}-series.{ext}"))
}

fn plots(path: &Path, out: &Output, terrain: &Terrain, terrain_name: &str, sc: &Scenario) -> Result<()> {
    let traj: Vec<(f64, f64)> = out.rows.iter().map(|r| (r.pos_m[0], r.pos_m[1])).collect();
    let map = match terrain {
        Terrain::Map(m) => m.base().clone(),
        Terrain::Plane(p) => {
            // The plane over the trajectory's bounding box with a 1 m margin.
            let pts = traj
                .iter()
                .copied()
                .chain(sc.path.points().iter().map(|p| (p[0], p[1])));
            let (x0, x1, y0, y1) = pts.fold(
                (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY),
                |(a, b, c, d), (x, y)| (a.min(x), b.max(x), c.min(y), d.max(y)),
            );
            let (x0, y0) = (x0 - 1.0, y0 - 1.0);
            let (lx, ly) = (x1 - x0 + 1.0, y1 - y0 + 1.0);
            let grid = GridSpec::covering(x0, y0, lx, ly, (lx.max(ly) / 200.0).max(0.01))?;
            let (gx, gy) = p.base().gradient();
            HeightMap::from_fn(grid, |x, y| gx * x + gy * y)?
        }
    };
    // The rocks drawn into the relief (the simulator sees them as rigid obstacles).
    let mut map = map;
    terrain::add_rocks(&mut map, &terrain.rocks());
    let mut relief = rover_io::dem::relief_map(&map, &format!("Trajectory on {terrain_name}"));
    // Equal scales on both axes: the plot area's aspect follows the map's extent.
    let g = map.grid();
    let (lx, ly) = (g.x_max_m() - g.x0_m(), g.y_max_m() - g.y0_m());
    let plot_w = 1000.0;
    let plot_h = (plot_w * ly / lx).clamp(120.0, 1400.0);
    relief.size = (
        (plot_w + RELIEF_MARGIN_PX.0) as u32,
        (plot_h + RELIEF_MARGIN_PX.1) as u32,
    );
    // The trajectory first, the path over it (dashed), so that the path stays visible
    // where the rover holds it.
    relief.paths.push(Series::new("trajectory", traj.clone(), Style::Line));
    relief.paths.push(Series::new(
        "path",
        sc.path.points().iter().map(|p| (p[0], p[1])).collect(),
        Style::Dashed,
    ));
    if let (Some(s), Some(e)) = (traj.first(), traj.last()) {
        relief.markers.push(Marker::new("start", *s));
        relief.markers.push(Marker::new("end", *e));
    }
    relief.save(path)?;

    let t: Vec<f64> = out.rows.iter().map(|r| r.t_s).collect();
    let line = |name: &str, f: &dyn Fn(&rover_physics::sim::Row) -> f64| {
        Series::new(
            name,
            t.iter().zip(&out.rows).map(|(&t, r)| (t, f(r))).collect(),
            Style::Line,
        )
    };
    let nw = out.rows.first().map_or(0, |r| r.wheels.len());
    let per_wheel = |title: &str, y: &str, f: &dyn Fn(&rover_physics::sim::WheelState) -> f64| {
        let mut c = LineChart::new(title, "t (s)", y);
        for i in 0..nw {
            c.series.push(line(&format!("wheel {i}"), &|r| f(&r.wheels[i])));
        }
        c
    };
    let speed = LineChart::new("Forward speed", "t (s)", "v (m/s)").with_series(line("v", &|r| r.vel_body_m_s[0]));
    let ct = LineChart::new("Cross-track error", "t (s)", "error (mm)")
        .with_series(line("cross-track", &|r| r.cross_track_m * 1e3));
    let power = LineChart::new("Power", "t (s)", "P (W)")
        .with_series(line("obtained", &|r| r.power_obtained_w))
        .with_series(line("consumed", &|r| r.power_used_w));
    let fig = Figure::new(
        format!("Time series on {terrain_name}"),
        2,
        vec![
            speed,
            ct,
            per_wheel("Wheel torque", "T (N m)", &|w| w.torque_nm),
            per_wheel("Sinkage", "sinkage (mm)", &|w| w.sinkage_m * 1e3),
            per_wheel("Normal load", "Fz (N)", &|w| w.fz_n),
            power,
        ],
    );
    fig.save(&series_path(path))?;
    Ok(())
}
