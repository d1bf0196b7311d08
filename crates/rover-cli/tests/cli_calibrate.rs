//! `rover-mdo wheel calibrate` on the seed's testbed points (data/seed_testbed.csv).

mod common;

use common::{run_at_root as run, scratch_dir};

#[test]
fn calibration_on_the_seed_testbed_lowers_every_error_and_loads_back() {
    let dir = scratch_dir("ok");
    let out = dir.join("cal.toml");
    let o = run(&[
        "wheel",
        "calibrate",
        "--data",
        "data/seed_testbed.csv",
        "--fit",
        "K,n1",
        "--toml",
        out.to_str().unwrap(),
        "--plot",
        dir.join("cal.svg").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).unwrap();
    let v: toml::Value = toml::from_str(&text).unwrap();
    let errors = v["calibration"]["errors"].as_array().unwrap();
    assert_eq!(errors.len(), 3);
    for e in errors {
        assert!(
            e["rmse_after"].as_float().unwrap() < e["rmse_before"].as_float().unwrap(),
            "{e}"
        );
    }
    assert_eq!(v["calibration"]["dof"].as_integer(), Some(6));
    // The calibrated file drives the wheel model directly.
    let w = run(&[
        "wheel",
        "--wheel-file",
        out.to_str().unwrap(),
        "--wheel-radius-m",
        "0.06",
        "--wheel-width-m",
        "0.1",
        "--load-n",
        "48",
        "--slip",
        "0.5",
        "--format",
        "json",
    ]);
    assert!(w.status.success(), "{}", String::from_utf8_lossy(&w.stderr));
    let j: serde_json::Value = serde_json::from_slice(&w.stdout).unwrap();
    let dpw = j["dp_per_w"].as_f64().unwrap();
    // Measured 0.216; the uncalibrated model says 0.61.
    assert!(dpw < 0.45, "calibrated DP/W {dpw}");
    assert!(std::fs::metadata(dir.join("cal.svg")).unwrap().len() > 0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn more_parameters_than_measurements_are_refused() {
    let dir = scratch_dir("few");
    let data = dir.join("one.csv");
    std::fs::write(
        &data,
        "radius_m,width_m,grousers,grouser_height_m,load_n,slip,sinkage_m,drawbar_pull_n,torque_nm\n\
         0.06,0.10,0,0,48,0.5,0.003533,10.368,\n",
    )
    .unwrap();
    let o = run(&[
        "wheel",
        "calibrate",
        "--data",
        data.to_str().unwrap(),
        "--fit",
        "a0,K,c",
        "--toml",
        dir.join("x.toml").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("2 data points for 3 parameters"), "{e}");
    assert!(!dir.join("x.toml").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_test_data_names_file_line_and_column() {
    let dir = scratch_dir("bad");
    let data = dir.join("bad.csv");
    std::fs::write(
        &data,
        "radius_m,width_m,grousers,grouser_height_m,load_n,slip,sinkage_m,drawbar_pull_n,torque_nm\n\
         0.06,0.10,0,0,48,0.5,0.003533,10.368,1.24\n\
         0.06,0.10,0,0,48,0.5,abc,10.368,1.24\n",
    )
    .unwrap();
    let o = run(&[
        "wheel",
        "calibrate",
        "--data",
        data.to_str().unwrap(),
        "--fit",
        "K",
        "--toml",
        dir.join("x.toml").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("bad.csv: line 3") && e.contains("'sinkage_m' (column 7)"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The calibration trusts nothing silently: a parameter left at the edge of its range is
/// reported at its bound (stderr and file), a measurement of zero is left out of the
/// relative error with a note, and no inf or NaN reaches the file. The file then loads as a
/// study's `[soil] file` (it used to fail with "unknown field `calibration`").
#[test]
fn at_bound_and_zero_measurements_are_reported_and_the_file_serves_a_study() {
    let dir = scratch_dir("trust");
    let data = dir.join("zero.csv");
    let seed = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/seed_testbed.csv")).unwrap();
    std::fs::write(&data, format!("{seed}0.06,0.10,0,0,48,0.0,,0.0,\n")).unwrap();
    let out = dir.join("cal.toml");
    let o = run(&[
        "wheel",
        "calibrate",
        "--data",
        data.to_str().unwrap(),
        "--fit",
        "K,n1,rebound",
        "--toml",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("rebound_ratio") && err.contains("at its lower bound"),
        "{err}"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("note: drawbar_pull_n: 1 measurement(s) of exactly zero"),
        "{stdout}"
    );
    assert!(
        stdout.contains("Correlation of the estimates") && stdout.contains("least determined"),
        "{stdout}"
    );
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(!text.contains("nan") && !text.contains("inf"), "{text}");
    let v: toml::Value = toml::from_str(&text).unwrap();
    let at = v["calibration"]["at_bound"].as_array().unwrap();
    assert!(at.iter().any(|a| a.as_str() == Some("rebound_ratio")), "{at:?}");
    assert_eq!(v["calibration"]["correlation"].as_array().unwrap().len(), 3);
    // A study with the calibrated model as its soil file.
    let study = dir.join("study.toml");
    std::fs::write(
        &study,
        format!(
            "out_dir = \"{}\"\n[soil]\nfile = \"cal.toml\"\n[optimization]\npop_size = 8\nn_gen = 2\n\
             [sensitivity]\nenabled = false\n[scenarios]\nenabled = false\n[testbed]\nenabled = false\n",
            dir.join("results").display()
        ),
    )
    .unwrap();
    let o = run(&["optimize", study.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn wheel_validate_prints_the_base_and_the_cross_validated_medians() {
    let o = run(&[
        "wheel",
        "validate",
        "--data",
        "data/ding2011_single_wheel.csv",
        "--soil",
        "data/hit_simulant_ding2011.toml",
        "--grouser-thickness-m",
        "0.002",
        "--cross-validate",
        "wheel",
        "--fit",
        "K",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("median_abs_dp_error_per_w") && s.contains("base"), "{s}");
    assert!(
        s.contains("leave one wheel out") && s.contains("held out smooth") && s.contains("held out lugged"),
        "{s}"
    );
    // A lugged wheel without its lug thickness is an error naming the flag.
    let o = run(&[
        "wheel",
        "validate",
        "--data",
        "data/ding2011_single_wheel.csv",
        "--soil",
        "data/hit_simulant_ding2011.toml",
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("grouser_thickness_m") && e.contains("--grouser-thickness-m"),
        "{e}"
    );
}
