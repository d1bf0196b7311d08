//! `rover-mdo testbed`: the seed's single-wheel testbed (§5.2) — slip sweeps of its three
//! wheels at their loads on KLS-1 under Earth gravity, beside the measured values.

use super::wheel::{columns, row};
use anyhow::{Context, Result};
use clap::Args;
use rover_design::testbed::{SEED_TESTBED, SweepPoint, TESTBED_GRAVITY_M_S2, TESTBED_SLIPS, slip_sweep};
use rover_io::{Cell, Table};
use rover_physics::wheel::{ContactParams, WheelGeometry, WheelTerrain};
use std::path::PathBuf;

/// `rover-mdo testbed`
#[derive(Debug, Args)]
pub struct TestbedArgs {
    /// Output directory for the CSV tables and the plot.
    #[arg(long, default_value = "results/testbed")]
    out: PathBuf,
    /// Soil preset or soil file.
    #[arg(long, default_value = "kls1")]
    soil: String,
    /// Slip step of the sweeps (0 to 0.9).
    #[arg(long, default_value_t = 0.05)]
    slip_step: f64,
}

/// The comparison at the measured slip: model against the seed's measurements.
pub fn comparison(models: &[(&'static str, WheelTerrain, f64)]) -> Result<Table> {
    let mut t = Table::new([
        "wheel",
        "radius_m",
        "width_m",
        "load_n",
        "slip",
        "sinkage_m",
        "measured_sinkage_m",
        "dp_per_w",
        "measured_dp_per_w",
        "torque_nm",
        "measured_torque_nm",
    ]);
    for ((name, model, load), wheel) in models.iter().zip(SEED_TESTBED.iter()) {
        let m = wheel.measured;
        let e = model
            .equilibrium(*load, m.slip, 0.0, None)
            .with_context(|| format!("testbed wheel {name}"))?;
        t.push(vec![
            Cell::from(*name),
            wheel.radius_m.into(),
            wheel.width_m.into(),
            (*load).into(),
            m.slip.into(),
            e.forces.sinkage_m.into(),
            m.sinkage_m.into(),
            e.dp_per_w().into(),
            m.dp_per_w.into(),
            e.forces.ty_nm.into(),
            m.torque_nm.into(),
        ]);
    }
    Ok(t)
}

/// Models of the three seed testbed wheels on a soil.
pub fn testbed_models(soil: &rover_physics::soil::Soil) -> Result<Vec<(&'static str, WheelTerrain, f64)>> {
    SEED_TESTBED
        .iter()
        .map(|w| {
            let g = WheelGeometry::smooth(w.radius_m, w.width_m)?;
            let m = WheelTerrain::new(g, soil.clone(), ContactParams::default(), TESTBED_GRAVITY_M_S2)?;
            Ok((w.name, m, w.load_n))
        })
        .collect()
}

/// Run `testbed`.
pub fn run(a: TestbedArgs) -> Result<()> {
    let soil = super::soil::resolve_soil(&a.soil)?;
    rover_physics::error::check("slip_step", a.slip_step, rover_physics::Range::OpenClosed(0.0, 0.9))
        .context("--slip-step")?;
    let models = testbed_models(&soil)?;
    let slips = super::wheel::parse_values("--slip-step", &format!("0:0.9:{}", a.slip_step))?;
    let mut sweep = Table::new(std::iter::once("wheel").chain(columns()));
    let mut curves: Vec<(&str, Vec<SweepPoint>)> = Vec::new();
    for (name, model, load) in &models {
        let pts = slip_sweep(model, *load, 0.0, &slips);
        for p in &pts {
            let mut r = vec![Cell::from(*name)];
            r.extend(row(p));
            sweep.push(r);
        }
        curves.push((name, pts));
    }
    let cmp = comparison(&models)?;
    let mut at_slips = Table::new(["wheel", "slip", "sinkage_m", "dp_per_w", "torque_nm"]);
    for (name, model, load) in &models {
        for s in TESTBED_SLIPS {
            let e = model.equilibrium(*load, s, 0.0, None)?;
            at_slips.push(vec![
                Cell::from(*name),
                s.into(),
                e.forces.sinkage_m.into(),
                e.dp_per_w().into(),
                e.forces.ty_nm.into(),
            ]);
        }
    }
    // One run per output directory, as the other commands with --out.
    let _run_dir = rover_io::run::RunDir::acquire(&a.out)?;
    rover_io::error::write_file(&a.out.join("testbed_sweep.csv"), sweep.to_csv().as_bytes())?;
    rover_io::error::write_file(&a.out.join("testbed_comparison.csv"), cmp.to_csv().as_bytes())?;
    rover_io::error::write_file(&a.out.join("testbed_slips.csv"), at_slips.to_csv().as_bytes())?;
    super::plots::testbed_plot(&a.out.join("testbed.svg"), &curves)?;
    super::plots::testbed_plot(&a.out.join("testbed.png"), &curves)?;
    println!(
        "Seed testbed wheels on {} (g = {TESTBED_GRAVITY_M_S2} m/s²), model at the seed's slips:",
        soil.name()
    );
    print!("{}", at_slips.to_text());
    println!("\nAgainst the seed's measurements at slip 0.5 (seed §5.2.2):");
    print!("{}", cmp.to_text());
    println!(
        "\nwrote {}/testbed_sweep.csv, testbed_slips.csv, testbed_comparison.csv, testbed.svg, testbed.png",
        a.out.display()
    );
    Ok(())
}
