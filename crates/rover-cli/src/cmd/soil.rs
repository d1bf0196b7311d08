//! `rover-mdo soil list`, `soil show NAME` and `soil fit` (in `fit.rs`).

use anyhow::{Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use rover_io::{Cell, SoilFile, Table};
use rover_physics::soil::{PRESET_NAMES, PressureSinkage, Soil, preset};
use std::path::{Path, PathBuf};

/// `rover-mdo soil ...`
#[derive(Debug, Args)]
pub struct SoilArgs {
    #[command(subcommand)]
    command: SoilCommand,
}

#[derive(Debug, Subcommand)]
enum SoilCommand {
    /// List the soil presets.
    List,
    /// Show one soil preset (or a soil file) with its parameters and source.
    Show {
        /// Preset name (see `soil list`) or path to a soil TOML file.
        name: String,
        /// Output format.
        #[arg(long, value_enum, default_value_t = ShowFormat::Table)]
        format: ShowFormat,
    },
    /// Fit soil parameters to bevameter and shear tests and write a soil file.
    Fit(Box<super::fit::FitArgs>),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ShowFormat {
    Table,
    Json,
    Toml,
}

/// Resolve a soil from a preset name (case-insensitive) or a soil file path
/// ([`rover_io::soil_file::soil_by_name`], the lookup of every command and the study file).
pub fn resolve_soil(name_or_path: &str) -> Result<Soil> {
    Ok(rover_io::soil_file::soil_by_name(name_or_path, Path::new(""))?.1)
}

/// Resolve `--soil NAME` / `--soil-file FILE` (the file wins).
pub fn soil_from_flags(name: Option<&str>, file: Option<&PathBuf>, default: &str) -> Result<Soil> {
    match file {
        Some(f) => rover_io::load_soil(f).with_context(|| "--soil-file".to_string()),
        None => resolve_soil(name.unwrap_or(default)).context("--soil"),
    }
}

/// Run `soil`.
pub fn run(a: SoilArgs) -> Result<()> {
    match a.command {
        SoilCommand::Fit(f) => return super::fit::run(*f),
        SoilCommand::List => {
            let mut t = Table::new(["name", "law", "n", "cohesion_pa", "friction_angle_deg", "source"]);
            for name in PRESET_NAMES {
                let s = preset(name).expect("preset");
                t.push(vec![
                    Cell::from(*name),
                    s.pressure_sinkage().name().into(),
                    s.pressure_sinkage().exponent().into(),
                    s.cohesion_pa().into(),
                    s.friction_angle_rad().to_degrees().into(),
                    s.params().source.clone().into(),
                ]);
            }
            print!("{}", t.to_text());
        }
        SoilCommand::Show { name, format } => {
            let s = resolve_soil(&name)?;
            let file = SoilFile::from(s.params());
            match format {
                ShowFormat::Toml => print!("{}", file.to_toml()),
                ShowFormat::Json => println!("{}", serde_json::to_string_pretty(&file)?),
                ShowFormat::Table => print!("{}", show_table(&s).to_text()),
            }
        }
    }
    Ok(())
}

fn show_table(s: &Soil) -> Table {
    let p = s.params();
    let mut t = Table::new(["parameter", "value", "unit"]);
    let mut row = |k: &str, v: Cell, u: &str| t.push(vec![k.into(), v, u.into()]);
    row("name", p.name.clone().into(), "");
    row("law", s.pressure_sinkage().name().into(), "");
    match p.pressure_sinkage {
        PressureSinkage::Bekker { kc, kphi, n } => {
            row("kc", kc.into(), "N m^-(n+1)");
            row("kphi", kphi.into(), "N m^-(n+2)");
            row("n", n.into(), "-");
        }
        PressureSinkage::Reece {
            kc_prime,
            kphi_prime,
            n,
        } => {
            row("kc_prime", kc_prime.into(), "-");
            row("kphi_prime", kphi_prime.into(), "-");
            row("n", n.into(), "-");
        }
        PressureSinkage::Lumped { keq, n } => {
            row("keq", keq.into(), "N m^-(n+2)");
            row("n", n.into(), "-");
        }
    }
    row("cohesion_pa", p.cohesion_pa.into(), "Pa");
    row("friction_angle_deg", p.friction_angle_rad.to_degrees().into(), "deg");
    row("shear_modulus_x_m", p.shear_modulus_x_m.into(), "m");
    row("shear_modulus_y_m", p.shear_modulus_y_m.into(), "m");
    row("bulk_density_kg_m3", p.bulk_density_kg_m3.into(), "kg m^-3");
    row("source", p.source.clone().into(), "");
    t
}
