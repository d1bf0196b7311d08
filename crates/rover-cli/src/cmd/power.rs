//! `rover-mdo power` (a time series of Sun position and panel power at a site, with its
//! summary) and `rover-mdo power map` (the energy map by latitude and month).

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use rover_io::plot::{Figure, Heatmap, LineChart, Series, Style};
use rover_io::{Cell, Format, Table};
use rover_physics::solar::series::Scene;
use rover_physics::solar::{
    Attitude, MeanMotion, Moon, Mount, Panel, Site, SubsolarModel, Summary, TimeGrid, UtcDateTime, energy_map,
    parse_duration, parse_utc, simulate, summarize,
};
use std::path::{Path, PathBuf};

use super::FormatArg;

/// `rover-mdo power ...`
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct PowerArgs {
    #[command(subcommand)]
    command: Option<PowerCommand>,
    #[command(flatten)]
    run: SeriesArgs,
}

#[derive(Debug, Subcommand)]
enum PowerCommand {
    /// Energy map by latitude and month (seed Fig. 22): CSV and heatmaps.
    Map(MapArgs),
}

/// Which subsolar model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ModelArg {
    /// Meeus ephemeris for a UTC date (needs --start); 1361 W m⁻² · (AU/d)².
    Ephemeris,
    /// The seed's mean-motion model; time counts from t = 0, 1367 W m⁻².
    Seed,
}

/// Panel and rover attitude flags shared by both commands.
#[derive(Debug, Args)]
struct PanelFlags {
    /// Panel area [m²]. Old name `--panel-area`, deprecated.
    #[arg(
        long = "panel-area-m2",
        alias = "panel-area",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    panel_area: f64,
    /// Cell efficiency, in (0, 1].
    #[arg(long, default_value_t = 0.27, allow_negative_numbers = true)]
    efficiency: f64,
    /// Mount: horizontal, tilt:T,AZ (degrees, relative to the body), track1[:AZ] or track2.
    #[arg(long, default_value = "horizontal")]
    mount: String,
    /// Rover roll, right side down positive [deg].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    roll_deg: f64,
    /// Rover pitch, nose up positive [deg].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pitch_deg: f64,
    /// Rover heading, from north clockwise [deg].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    heading_deg: f64,
}

impl PanelFlags {
    fn resolve(&self) -> Result<(Panel, Attitude)> {
        let mount = Mount::parse(&self.mount).context("--mount")?;
        let panel = Panel::new(self.panel_area, self.efficiency, mount).context("--panel-area-m2/--efficiency")?;
        let att = Attitude::from_degrees(self.roll_deg, self.pitch_deg, self.heading_deg)
            .context("--roll-deg/--pitch-deg/--heading-deg")?;
        Ok((panel, att))
    }
}

#[derive(Debug, Args)]
struct SeriesArgs {
    /// Site latitude [deg], north positive. Old name `--lat`, deprecated.
    #[arg(long = "lat-deg", alias = "lat", allow_negative_numbers = true)]
    lat: Option<f64>,
    /// Site longitude [deg], east positive. Old name `--lon`, deprecated.
    #[arg(
        long = "lon-deg",
        alias = "lon",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    lon: f64,
    /// Start, ISO-8601 UTC (2027-01-07T20:24:00Z); selects the ephemeris model.
    #[arg(long, conflicts_with = "model")]
    start: Option<String>,
    /// Subsolar model; `seed` needs no date.
    #[arg(long, value_enum)]
    model: Option<ModelArg>,
    /// Hour angle of the site at t = 0 for the seed model [deg] (180: local midnight).
    #[arg(long, default_value_t = 180.0, allow_negative_numbers = true)]
    seed_hour_angle_deg: f64,
    /// Span in days (29.53 = one lunar day).
    #[arg(long, default_value_t = 29.53, allow_negative_numbers = true)]
    days: f64,
    /// Time step: 1h, 30min, 60s, 0.5d.
    #[arg(long, default_value = "1h", allow_hyphen_values = true)]
    step: String,
    #[command(flatten)]
    panel: PanelFlags,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    format: FormatArg,
    /// Print only the summary.
    #[arg(long)]
    summary_only: bool,
    /// Also draw the series (PNG or SVG, by extension).
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct MapArgs {
    /// Calendar year (UTC months).
    #[arg(long, default_value_t = 2027)]
    year: i32,
    /// Latitude step [deg]; rows run from −90° to 90°. Old name `--lat-step`, deprecated.
    #[arg(
        long = "lat-step-deg",
        alias = "lat-step",
        default_value_t = 5.0,
        allow_negative_numbers = true
    )]
    lat_step: f64,
    /// Longitude of the column of sites [deg]. Old name `--lon`, deprecated.
    #[arg(
        long = "lon-deg",
        alias = "lon",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    lon: f64,
    /// Sampling step (energy by the trapezoidal rule over the lunar day starting each month).
    #[arg(long, default_value = "1h", allow_hyphen_values = true)]
    step: String,
    #[command(flatten)]
    panel: PanelFlags,
    /// Output directory (created if missing).
    #[arg(long)]
    out: PathBuf,
}

/// Write to standard output; a closed pipe (`| head`) ends the output quietly.
fn emit(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

/// Run `power`.
pub fn run(a: PowerArgs) -> Result<()> {
    match a.command {
        Some(PowerCommand::Map(m)) => run_map(m),
        None => run_series(a.run),
    }
}

/// The instant as output text: UTC for a dated model, hours from t0 otherwise.
fn time_cell(dated: bool, t0: f64, tt_s: f64) -> Cell {
    if dated {
        UtcDateTime::from_tt_seconds(tt_s).to_iso8601().into()
    } else {
        ((tt_s - t0) / 3600.0).into()
    }
}

fn run_series(a: SeriesArgs) -> Result<()> {
    let Some(lat) = a.lat else {
        bail!("--lat-deg is required (site latitude in degrees, [-90, 90])");
    };
    let site = Site::from_degrees(lat, a.lon).context("--lat-deg/--lon-deg")?;
    let (panel, att) = a.panel.resolve()?;
    let step_s = parse_duration("step", &a.step).context("--step")?;
    rover_physics::error::check("days", a.days, rover_physics::Range::Open(0.0, 36_500.0)).context("--days")?;
    let seed;
    let moon = Moon::default();
    let (model, start_tt): (&dyn SubsolarModel, f64) = match (a.model, &a.start) {
        (Some(ModelArg::Seed), _) => {
            let w0 = a.seed_hour_angle_deg.to_radians();
            seed = MeanMotion::seed_moon(rover_physics::solar::wrap_pi(site.longitude_rad() - w0))
                .context("--seed-hour-angle-deg")?;
            (&seed, seed.epoch_tt_s())
        }
        (_, Some(text)) => (&moon, parse_utc("start", text).context("--start")?.to_tt_seconds()),
        (Some(ModelArg::Ephemeris) | None, None) => {
            bail!("give --start DATE (ISO-8601 UTC, e.g. 2027-01-07T20:24:00Z) for the ephemeris, or --model seed")
        }
    };
    let grid = TimeGrid::new(start_tt, a.days * 86_400.0, step_s).context("--days/--step")?;
    let scene = Scene {
        model,
        site,
        panel,
        frame: att.frame(),
    };
    let samples = simulate(&scene, &grid);
    let summary = summarize(&scene, &samples);
    let dated = model.is_dated();
    let time_col = if dated { "time_utc" } else { "time_h" };
    let mut rows = Table::new([
        time_col,
        "sun_elevation_deg",
        "sun_azimuth_deg",
        "incidence_deg",
        "irradiance_w_m2",
        "power_w",
    ]);
    for s in &samples {
        rows.push(vec![
            time_cell(dated, start_tt, s.tt_s),
            s.elevation_rad.to_degrees().into(),
            s.azimuth_rad.to_degrees().into(),
            s.incidence_rad.to_degrees().into(),
            s.irradiance_w_m2.into(),
            s.power_w.into(),
        ]);
    }
    let sum = summary_table(&summary, dated, start_tt, &site, &panel, samples.len());
    match Format::from(a.format) {
        Format::Json => {
            let mut obj = serde_json::Map::new();
            obj.insert(
                "summary".into(),
                serde_json::Value::Object(sum.row_object(&sum.rows()[0])),
            );
            if !a.summary_only {
                let r: Vec<_> = rows
                    .rows()
                    .iter()
                    .map(|r| serde_json::Value::Object(rows.row_object(r)))
                    .collect();
                obj.insert("rows".into(), serde_json::Value::Array(r));
            }
            emit(&format!(
                "{}\n",
                serde_json::to_string_pretty(&serde_json::Value::Object(obj))?
            ))?;
        }
        Format::Csv => {
            if a.summary_only {
                emit(&sum.to_csv())?;
            } else {
                emit(&rows.to_csv())?;
                for (k, v) in sum.columns().iter().zip(&sum.rows()[0]) {
                    eprintln!("summary: {k} = {}", cell_text(v));
                }
            }
        }
        Format::Table => {
            if !a.summary_only {
                emit(&rows.to_text())?;
                emit("\n")?;
            }
            let mut t = Table::new(["quantity", "value"]);
            for (k, v) in sum.columns().iter().zip(&sum.rows()[0]) {
                t.push(vec![k.clone().into(), v.clone()]);
            }
            emit(&t.to_text())?;
        }
    }
    if let Some(path) = &a.plot {
        plot_series(path, &samples, start_tt, dated)?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

fn cell_text(c: &Cell) -> String {
    match c {
        Cell::Num(v) => format!("{v}"),
        Cell::Int(v) => format!("{v}"),
        Cell::Text(s) => s.clone(),
        Cell::Empty => "-".into(),
    }
}

fn summary_table(s: &Summary, dated: bool, t0: f64, site: &Site, panel: &Panel, n: usize) -> Table {
    let (rise, set) = if dated {
        ("sunrise_utc", "sunset_utc")
    } else {
        ("sunrise_h", "sunset_h")
    };
    let mut t = Table::new([
        "latitude_deg",
        "longitude_deg",
        "mount",
        "samples",
        rise,
        set,
        "daylight_h",
        "mean_power_w",
        "max_power_w",
        "energy_wh",
        "energy_per_lunar_day_wh",
    ]);
    let ev = |x: Option<f64>| x.map_or(Cell::Empty, |t| time_cell(dated, t0, t));
    t.push(vec![
        site.latitude_rad().to_degrees().into(),
        site.longitude_rad().to_degrees().into(),
        panel.mount().label().into(),
        n.into(),
        ev(s.sunrise_tt_s),
        ev(s.sunset_tt_s),
        s.daylight_h.into(),
        s.mean_power_w.into(),
        s.max_power_w.into(),
        s.energy_wh.into(),
        s.energy_per_solar_day_wh.into(),
    ]);
    t
}

/// Latitudes −90, −90 + step, … ≤ 90 (and 90 itself).
fn latitudes(step_deg: f64) -> Result<Vec<f64>> {
    rover_physics::error::check(
        "lat_step_deg",
        step_deg,
        rover_physics::Range::Closed(rover_physics::limits::MIN_LAT_STEP_DEG, 90.0),
    )
    .context("--lat-step-deg")?;
    let n = (180.0 / step_deg + 1e-9).floor() as usize;
    let mut v: Vec<f64> = (0..=n).map(|k| -90.0 + k as f64 * step_deg).collect();
    if (v[n] - 90.0).abs() > 1e-9 {
        v.push(90.0);
    }
    Ok(v)
}

fn run_map(a: MapArgs) -> Result<()> {
    let (panel, att) = a.panel.resolve()?;
    let step_s = parse_duration("step", &a.step).context("--step")?;
    let lats = latitudes(a.lat_step)?;
    // 12 months × one synodic month of samples per latitude.
    rover_physics::limits::within_budget(
        "--lat-step-deg, --step",
        "Sun samples latitudes × 12 × 29.53 d / step",
        lats.len() as f64 * 12.0 * (29.53 * 86_400.0 / step_s).ceil(),
        rover_physics::limits::MAX_MAP_SAMPLES,
    )?;
    let lats_rad: Vec<f64> = lats.iter().map(|d| d.to_radians()).collect();
    let moon = Moon::default();
    let cells = energy_map(
        &moon,
        a.year,
        &lats_rad,
        a.lon.to_radians(),
        &panel,
        &att.frame(),
        step_s,
    )
    .with_context(|| format!("energy map for {}", a.year))?;
    let _run_dir = rover_io::run::RunDir::acquire(&a.out)?;
    let mut t = Table::new([
        "year",
        "month",
        "latitude_deg",
        "noon_max_power_w",
        "lunar_day_energy_wh",
        "daily_energy_wh",
        "mean_power_w",
        "sunlit_fraction",
    ]);
    for c in &cells {
        t.push(vec![
            Cell::Int(i64::from(a.year)),
            c.month.into(),
            c.latitude_rad.to_degrees().into(),
            c.noon_max_power_w.into(),
            c.lunar_day_energy_wh.into(),
            c.daily_energy_wh.into(),
            c.mean_power_w.into(),
            c.sunlit_fraction.into(),
        ]);
    }
    let csv = a.out.join("energy_map.csv");
    rover_io::error::write_file(&csv, t.to_csv().as_bytes())?;
    let mut written = vec![csv];
    written.extend(plot_map(&a.out, &cells, &lats, a.year, &panel)?);
    let pmax = cells
        .iter()
        .map(|c| c.noon_max_power_w)
        .fold(f64::NEG_INFINITY, f64::max);
    let pmin = cells.iter().map(|c| c.noon_max_power_w).fold(f64::INFINITY, f64::min);
    let emax = cells
        .iter()
        .map(|c| c.daily_energy_wh)
        .fold(f64::NEG_INFINITY, f64::max);
    emit(&format!(
        "energy map {} ({}, {} m², η = {}): noon maximum {:.3}–{:.3} W, daily energy up to {:.1} Wh/day\n",
        a.year,
        panel.mount().label(),
        panel.area_m2(),
        panel.efficiency(),
        pmin,
        pmax,
        emax
    ))?;
    for p in written {
        emit(&format!("wrote {}\n", p.display()))?;
    }
    Ok(())
}

/// `--plot FILE`: Sun elevation and incidence, and power, against days from the start.
fn plot_series(path: &Path, samples: &[rover_physics::solar::Sample], t0: f64, dated: bool) -> Result<()> {
    let day = |t: f64| (t - t0) / 86_400.0;
    let x_label = if dated {
        format!("days from {}", UtcDateTime::from_tt_seconds(t0).to_iso8601())
    } else {
        "days from t = 0 (seed model)".to_string()
    };
    let pts = |f: &dyn Fn(&rover_physics::solar::Sample) -> f64| -> Vec<(f64, f64)> {
        samples.iter().map(|s| (day(s.tt_s), f(s))).collect()
    };
    let angles = LineChart::new("Sun", x_label.clone(), "angle (deg)")
        .with_series(Series::new(
            "elevation",
            pts(&|s| s.elevation_rad.to_degrees()),
            Style::Line,
        ))
        .with_series(Series::new(
            "incidence on panel",
            pts(&|s| s.incidence_rad.to_degrees()),
            Style::Dashed,
        ));
    let power = LineChart::new("Panel power", x_label, "power (W)").with_series(Series::new(
        "power",
        pts(&|s| s.power_w),
        Style::Line,
    ));
    Figure::new("Solar power at the site", 2, vec![angles, power]).save(path)?;
    Ok(())
}

/// The two heatmaps of the map, each as PNG and SVG: noon maximum power and daily energy
/// by month (columns) and latitude (rows).
fn plot_map(
    dir: &Path,
    cells: &[rover_physics::solar::MapCell],
    lats: &[f64],
    year: i32,
    panel: &Panel,
) -> Result<Vec<PathBuf>> {
    let months: Vec<f64> = (1..=12).map(f64::from).collect();
    let grid = |f: &dyn Fn(&rover_physics::solar::MapCell) -> f64| -> Vec<Vec<f64>> {
        lats.iter()
            .map(|&lat| {
                (1..=12u32)
                    .map(|m| {
                        cells
                            .iter()
                            .find(|c| c.month == m && (c.latitude_rad.to_degrees() - lat).abs() < 1e-9)
                            .map_or(f64::NAN, f)
                    })
                    .collect()
            })
            .collect()
    };
    let what = format!(
        "{year}, {} m², η = {}, {}",
        panel.area_m2(),
        panel.efficiency(),
        panel.mount().label()
    );
    let maps = [
        (
            "noon_max_power",
            format!("Noon maximum power ({what})"),
            "power (W)",
            grid(&|c| c.noon_max_power_w),
        ),
        (
            "daily_energy",
            format!("Mean daily energy ({what})"),
            "energy (Wh/day)",
            grid(&|c| c.daily_energy_wh),
        ),
    ];
    let mut out = Vec::new();
    for (stem, title, bar, z) in maps {
        let h = Heatmap {
            title,
            x_label: "month".into(),
            y_label: "latitude (deg)".into(),
            colorbar_label: bar.into(),
            x: months.clone(),
            y: lats.to_vec(),
            z,
            x_tick_labels: [
                "Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec",
            ]
            .map(String::from)
            .to_vec(),
            ..Heatmap::default()
        };
        for ext in ["png", "svg"] {
            let p = dir.join(format!("{stem}.{ext}"));
            h.save(&p)?;
            out.push(p);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn latitude_rows_cover_pole_to_pole() {
        assert_eq!(latitudes(5.0).unwrap().len(), 37);
        let v = latitudes(7.0).unwrap();
        assert_eq!(v.first(), Some(&-90.0));
        assert_eq!(v.last(), Some(&90.0));
        assert!(latitudes(0.0).is_err());
        assert!(latitudes(-5.0).is_err());
    }
}
