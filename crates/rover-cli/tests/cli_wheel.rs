//! The `wheel`, `soil` and `testbed` commands as a user runs them.

mod common;

use common::{run, stderr, stdout};

const BASE: [&str; 9] = [
    "wheel",
    "--soil",
    "kls1",
    "--wheel-radius-m",
    "0.06",
    "--wheel-width-m",
    "0.10",
    "--load-n",
    "48",
];

#[test]
fn wheel_json_has_the_documented_keys() {
    let mut args = BASE.to_vec();
    args.extend(["--slip", "0.5", "--format", "json"]);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for key in [
        "slip",
        "slip_angle_deg",
        "load_n",
        "sinkage_m",
        "entry_angle_deg",
        "exit_angle_deg",
        "max_stress_angle_deg",
        "drawbar_pull_n",
        "lateral_force_n",
        "normal_force_n",
        "torque_nm",
        "dp_per_w",
        "iterations",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!((v["normal_force_n"].as_f64().unwrap() - 48.0).abs() < 1e-6);
    assert!(v["sinkage_m"].as_f64().unwrap() > 0.0);
}

/// `wheel` at 48 N and slip 0.5 on a wheel of the given radius and width (as typed).
fn wheel_of(radius: &'static str, width: &'static str) -> Vec<&'static str> {
    vec![
        "wheel",
        "--wheel-radius-m",
        radius,
        "--wheel-width-m",
        width,
        "--load-n",
        "48",
        "--slip",
        "0.5",
    ]
}

#[test]
fn regression_a_radius_in_millimetres_is_warned_about() {
    // `--wheel-radius-m 60` meant 60 mm: computed, with one warning line naming the flag.
    let o = run(&wheel_of("60", "0.10"));
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(
        e.starts_with("warning: --wheel-radius-m = 60 m is outside the plausible range [0.01, 1] m"),
        "{e}"
    );
    // A plausible wheel says nothing.
    let o = run(&wheel_of("0.06", "0.10"));
    assert!(o.status.success() && stderr(&o).is_empty(), "{}", stderr(&o));
}

#[test]
fn regression_a_60_m_by_100_m_wheel_converges() {
    // Both lengths in millimetres for metres: the solve stopped with "did not converge in 2
    // iterations"; it converges, with a warning for each length.
    let mut args = wheel_of("60", "100");
    args.extend(["--format", "json"]);
    let o = run(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert_eq!(e.lines().filter(|l| l.starts_with("warning: ")).count(), 2, "{e}");
    assert!(e.contains("--wheel-width-m = 100 m"), "{e}");
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!((v["normal_force_n"].as_f64().unwrap() - 48.0).abs() < 48.0 * 1e-7);
}

#[test]
fn a_load_the_wheel_cannot_carry_exits_nonzero_with_one_line() {
    let o = run(&[
        "wheel",
        "--wheel-radius-m",
        "0.06",
        "--wheel-width-m",
        "0.10",
        "--load-n",
        "48000",
        "--slip",
        "0.5",
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert_eq!(e.trim_end().lines().count(), 1, "{e}");
    assert!(e.contains("buried") && e.contains("48000"), "{e}");
}

#[test]
fn bad_flags_are_refused_naming_the_value_and_range() {
    let cases: [(&[&str], &str); 8] = [
        (&["--wheel-radius-m", "-0.06"], "radius_m = -0.06"),
        (&["--load-n", "nan"], "NaN"),
        (&["--load-n", "-5"], "load_n = -5"),
        (&["--slip", "1.5"], "slip = 1.5"),
        (&["--slip-angle-deg", "95"], "(-90, 90)"),
        (&["--gravity-m-s2", "0"], "gravity_m_s2 = 0"),
        (
            &[
                "--grousers",
                "8",
                "--grouser-height-m",
                "0.01",
                "--grouser-thickness-m",
                "inf",
            ],
            "grouser_thickness_m",
        ),
        (&["--slip", "abc"], "'abc' is not a number"),
    ];
    for (extra, needle) in cases {
        // Start from a valid command and replace (or add) the flags of the case.
        let mut pairs = vec![
            ("--wheel-radius-m", "0.06"),
            ("--wheel-width-m", "0.10"),
            ("--load-n", "48"),
            ("--slip", "0.5"),
        ];
        for kv in extra.chunks(2) {
            match pairs.iter_mut().find(|(k, _)| *k == kv[0]) {
                Some(p) => p.1 = kv[1],
                None => pairs.push((kv[0], kv[1])),
            }
        }
        let mut args = vec!["wheel"];
        for (k, v) in &pairs {
            args.extend([*k, *v]);
        }
        let o = run(&args);
        assert!(!o.status.success(), "{extra:?} was accepted");
        let e = stderr(&o);
        assert!(e.contains(needle), "{extra:?}: {e}");
        assert!(!e.contains("panicked"), "{e}");
    }
}

#[test]
fn sweep_writes_csv_with_the_documented_header_and_reports_buried_points() {
    let dir = std::env::temp_dir().join(format!("rover-cli-sweep-{}", std::process::id()));
    let out = dir.join("sweep.csv");
    let o = run(&[
        "wheel",
        "sweep",
        "--wheel-radius-m",
        "0.03",
        "--wheel-width-m",
        "0.03",
        "--load-n",
        "20,2000",
        "--slip",
        "0:0.9:0.45",
        "--format",
        "csv",
        "--csv",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "slip,slip_angle_deg,load_n,sinkage_m,rim_sinkage_m,entry_angle_deg,max_stress_angle_deg,exit_angle_deg,\
         drawbar_pull_n,lateral_force_n,normal_force_n,torque_nm,moment_x_nm,moment_z_nm,dp_per_w,iterations,status"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 6);
    assert!(rows[..3].iter().all(|r| r.ends_with(",ok")));
    assert!(rows[3..].iter().all(|r| r.ends_with(",buried")));
    assert!(rows[2].starts_with("0.9,"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn wheel_file_supplies_values_and_flags_override_them() {
    let dir = std::env::temp_dir().join(format!("rover-cli-wheelfile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("w.toml");
    std::fs::write(&f, "radius_m = 0.06\nwidth_m = 0.1\nload_n = 48\nslip = 0.5\n").unwrap();
    let json = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["wheel", "--wheel-file", f.to_str().unwrap(), "--format", "json"];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str(&stdout(&o)).unwrap()
    };
    let from_file = json(&[]);
    assert_eq!(from_file["slip"], 0.5);
    let overridden = json(&["--slip", "0.2"]);
    assert_eq!(overridden["slip"], 0.2);
    assert_ne!(from_file["torque_nm"], overridden["torque_nm"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn soil_show_prints_a_loadable_toml() {
    let o = run(&["soil", "show", "kls1", "--format", "toml"]);
    assert!(o.status.success());
    let dir = std::env::temp_dir().join(format!("rover-cli-soil-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("kls1.toml");
    std::fs::write(&f, stdout(&o)).unwrap();
    let mut args = BASE.to_vec();
    args.extend(["--slip", "0.5", "--format", "json"]);
    let a = run(&args);
    let b = run(&[
        "wheel",
        "--soil-file",
        f.to_str().unwrap(),
        "--wheel-radius-m",
        "0.06",
        "--wheel-width-m",
        "0.10",
        "--load-n",
        "48",
        "--slip",
        "0.5",
        "--format",
        "json",
    ]);
    assert!(b.status.success(), "{}", stderr(&b));
    assert_eq!(stdout(&a), stdout(&b));
    assert!(!run(&["soil", "show", "no-such-soil"]).status.success());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn testbed_writes_its_tables_and_plots() {
    let dir = std::env::temp_dir().join(format!("rover-cli-testbed-{}", std::process::id()));
    let o = run(&["testbed", "--out", dir.to_str().unwrap(), "--slip-step", "0.1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "testbed_sweep.csv",
        "testbed_slips.csv",
        "testbed_comparison.csv",
        "testbed.svg",
        "testbed.png",
    ] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 0, "{f}");
    }
    let cmp = std::fs::read_to_string(dir.join("testbed_comparison.csv")).unwrap();
    assert!(cmp.lines().nth(1).unwrap().starts_with("initial,0.045,0.06,48,0.5,"));
    std::fs::remove_dir_all(&dir).unwrap();
}
