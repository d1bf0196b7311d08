//! `rover-mdo soil fit` end to end on the files in `data/`: the written soil file loads
//! back, the report says what was fitted, and bad input fails with one line naming the file,
//! the line and the column.

mod common;

use common::{run, scratch_file};

use std::path::{Path, PathBuf};

fn data(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn all_three_files_give_a_soil_file_that_loads_back() {
    let out = scratch_file("kls1-fitted.toml");
    let plot = scratch_file("kls1-fit.svg");
    let o = run(&[
        "soil",
        "fit",
        "--pressure-sinkage",
        &data("kls1_bevameter.csv"),
        "--shear-peak",
        &data("kls1_shear_peak.csv"),
        "--shear-curve",
        &data("kls1_shear_curve.csv"),
        "--base-soil",
        "kls1-bevameter",
        "--name",
        "kls1-fitted",
        "--toml",
        out.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
        "--format",
        "json",
    ]);
    let (stdout, stderr) = (common::stdout(&o), common::stderr(&o));
    assert!(o.status.success(), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let params = v["parameters"].as_array().unwrap();
    let kc = params.iter().find(|p| p["parameter"] == "kc").unwrap();
    assert!(kc["value"].as_f64().unwrap() < 0.0 && kc["std_error"].as_f64().unwrap() > 0.0);
    let rho = params.iter().find(|p| p["parameter"] == "bulk_density_kg_m3").unwrap();
    assert_eq!(rho["origin"], "base soil kls1-bevameter");
    assert_eq!(v["fits"].as_array().unwrap().len(), 3);

    let soil = rover_io::load_soil(&out).unwrap();
    assert_eq!(soil.name(), "kls1-fitted");
    assert_eq!(soil.pressure_sinkage().name(), "bekker");
    assert!((soil.shear_modulus_x_m() - 0.0017).abs() < 1e-4);
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(
        svg.contains("<svg") && svg.contains("Janosi"),
        "plot lacks the shear panel"
    );
}

#[test]
fn unfitted_parameters_come_from_the_base_soil() {
    let out = scratch_file("lumped.toml");
    let o = run(&[
        "soil",
        "fit",
        "--pressure-sinkage",
        &data("kls1_plate.csv"),
        "--name",
        "plate",
        "--toml",
        out.to_str().unwrap(),
    ]);
    let (stdout, stderr) = (common::stdout(&o), common::stderr(&o));
    assert!(o.status.success(), "{stderr}");
    assert!(
        stdout.contains("fitted to kls1_plate.csv") && stdout.contains("base soil kls1"),
        "{stdout}"
    );
    let soil = rover_io::load_soil(Path::new(&out)).unwrap();
    let kls1 = rover_physics::soil::preset("kls1").unwrap();
    assert_eq!(soil.pressure_sinkage().name(), "lumped");
    assert_eq!(soil.cohesion_pa(), kls1.cohesion_pa());
    assert_eq!(soil.shear_modulus_x_m(), kls1.shear_modulus_x_m());
}

#[test]
fn bad_data_fails_on_one_line_naming_file_line_and_column() {
    let bad = scratch_file("bad.csv");
    std::fs::write(
        &bad,
        "plate_width_m,sinkage_m,pressure_pa\n0.1,0.01,1000\n0.1,0.02,-20\n",
    )
    .unwrap();
    let o = run(&[
        "soil",
        "fit",
        "--pressure-sinkage",
        bad.to_str().unwrap(),
        "--name",
        "x",
        "--toml",
        scratch_file("x.toml").to_str().unwrap(),
    ]);
    let stderr = common::stderr(&o);
    assert!(!o.status.success());
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("bad.csv: line 3")
            && stderr.contains("'pressure_pa' (column 3)")
            && stderr.contains("negative"),
        "{stderr}"
    );
    assert!(!scratch_file("x.toml").exists());
}

#[test]
fn bekker_on_a_single_plate_is_refused() {
    let o = run(&[
        "soil",
        "fit",
        "--pressure-sinkage",
        &data("kls1_plate.csv"),
        "--law",
        "bekker",
        "--name",
        "x",
        "--toml",
        scratch_file("y.toml").to_str().unwrap(),
    ]);
    let stderr = common::stderr(&o);
    assert!(!o.status.success());
    assert!(
        stderr.contains("kls1_plate.csv") && stderr.contains("two or more plate widths"),
        "{stderr}"
    );
}

#[test]
fn fewer_points_than_parameters_are_refused_naming_the_file() {
    // Two points for the lumped law's two parameters leave no degree of freedom.
    let few = scratch_file("two-points.csv");
    std::fs::write(
        &few,
        "plate_width_m,sinkage_m,pressure_pa\n0.1,0.01,1000\n0.1,0.02,1500\n",
    )
    .unwrap();
    let o = run(&[
        "soil",
        "fit",
        "--pressure-sinkage",
        few.to_str().unwrap(),
        "--name",
        "x",
        "--toml",
        scratch_file("z.toml").to_str().unwrap(),
    ]);
    let stderr = common::stderr(&o);
    assert!(!o.status.success());
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("two-points.csv") && stderr.contains("2 data points for 2 parameters"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!scratch_file("z.toml").exists());
}
