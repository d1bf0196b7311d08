//! One name per quantity across the commands (SI unit at the end of a flag's name), the old
//! names still accepted as aliases, and `--out` an output directory everywhere with
//! `--csv FILE` / `--toml FILE` for single files (docs/nomenclature.md, "Command-line
//! flags").

mod common;

use common::{run, run_at_root, scratch_dir, stderr, stdout};

fn s(p: &std::path::Path) -> String {
    p.to_str().unwrap().to_string()
}

fn ok(args: &[&str]) -> String {
    let o = run_at_root(args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stdout(&o)
}

/// A lugged wheel at lunar gravity: the new names and the old ones give the same numbers.
#[test]
fn wheel_new_and_old_flag_names_give_the_same_result() {
    let new = [
        "wheel",
        "--wheel-radius-m",
        "0.06",
        "--wheel-width-m",
        "0.10",
        "--load-n",
        "20",
        "--slip",
        "0.3",
        "--grousers",
        "12",
        "--grouser-height-m",
        "0.005",
        "--grouser-thickness-m",
        "0.003",
        "--interface-friction-angle-deg",
        "20",
        "--adhesion-pa",
        "100",
        "--gravity-m-s2",
        "1.625",
        "--format",
        "json",
    ];
    let old = [
        "wheel",
        "--radius",
        "0.06",
        "--width",
        "0.10",
        "--load",
        "20",
        "--slip",
        "0.3",
        "--grousers",
        "12",
        "--grouser-height",
        "0.005",
        "--grouser-thickness",
        "0.003",
        "--interface-friction-angle-deg",
        "20",
        "--adhesion",
        "100",
        "--gravity",
        "1.625",
        "--format",
        "json",
    ];
    let a = ok(&new);
    assert!(a.contains("drawbar_pull_n"), "{a}");
    assert_eq!(a, ok(&old));
    // The gravity reaches its check under either name.
    for flag in ["--gravity-m-s2", "--gravity"] {
        let o = run(&[
            "wheel",
            "--wheel-radius-m",
            "0.06",
            "--wheel-width-m",
            "0.1",
            "--load-n",
            "20",
            flag,
            "0",
        ]);
        assert!(!o.status.success(), "{flag}");
        assert!(stderr(&o).contains("gravity_m_s2 = 0"), "{flag}: {}", stderr(&o));
    }
}

/// The wheel sweep takes the same names (its load is a list).
#[test]
fn wheel_sweep_takes_the_new_and_the_old_names() {
    let new = ok(&[
        "wheel",
        "sweep",
        "--wheel-radius-m",
        "0.06",
        "--wheel-width-m",
        "0.1",
        "--load-n",
        "20,40",
        "--slip",
        "0.1,0.5",
        "--format",
        "csv",
    ]);
    let old = ok(&[
        "wheel", "sweep", "--radius", "0.06", "--width", "0.1", "--load", "20,40", "--slip", "0.1,0.5", "--format",
        "csv",
    ]);
    assert_eq!(new.lines().count(), 5, "{new}");
    assert_eq!(new, old);
}

/// `sim --wheel-radius-m/--wheel-width-m` and the old `--wheel-radius/--wheel-width`.
#[test]
fn sim_wheel_size_under_the_new_and_the_old_names() {
    let d = scratch_dir("sim-names");
    let run_with = |r: &str, b: &str, name: &str| {
        let f = d.join(name);
        ok(&[
            "sim",
            r,
            "0.08",
            b,
            "0.12",
            "--duration-s",
            "1",
            "--quiet",
            "--csv",
            &s(&f),
        ]);
        std::fs::read_to_string(f).unwrap()
    };
    let new = run_with("--wheel-radius-m", "--wheel-width-m", "new.csv");
    let old = run_with("--wheel-radius", "--wheel-width", "old.csv");
    assert!(new.lines().count() > 1, "{new}");
    assert_eq!(new, old);
}

/// `power --lat-deg --lon-deg --panel-area-m2` and the old `--lat --lon --panel-area`; the
/// area takes effect.
#[test]
fn power_new_and_old_flag_names_give_the_same_series() {
    // Local noon at t = 0, so the panel is lit.
    let base = [
        "power",
        "--model",
        "seed",
        "--seed-hour-angle-deg",
        "0",
        "--days",
        "1",
        "--step",
        "6h",
        "--format",
        "csv",
    ];
    let with = |flags: &[&str]| ok(&base.iter().chain(flags).copied().collect::<Vec<_>>());
    let new = with(&["--lat-deg", "44.12", "--lon-deg", "-19.51", "--panel-area-m2", "2"]);
    let old = with(&["--lat", "44.12", "--lon", "-19.51", "--panel-area", "2"]);
    assert_eq!(new, old);
    assert_ne!(
        new,
        with(&["--lat-deg", "44.12", "--lon-deg", "-19.51"]),
        "--panel-area-m2 had no effect"
    );
    let o = run(&["power", "--model", "seed"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--lat-deg is required"), "{}", stderr(&o));
}

/// `power map --lat-step-deg --lon-deg` and the old `--lat-step --lon`.
#[test]
fn power_map_new_and_old_flag_names_give_the_same_map() {
    let d = scratch_dir("map-names");
    let map = |step: &str, lon: &str, name: &str| {
        let out = d.join(name);
        ok(&[
            "power",
            "map",
            step,
            "45",
            lon,
            "10",
            "--step",
            "12h",
            "--out",
            &s(&out),
        ]);
        std::fs::read_to_string(out.join("energy_map.csv")).unwrap()
    };
    let new = map("--lat-step-deg", "--lon-deg", "new");
    assert_eq!(new.lines().count(), 1 + 12 * 5, "{new}");
    assert_eq!(new, map("--lat-step", "--lon", "old"));
}

/// The test gravity is `--gravity-m-s2` in `soil fit`, `wheel calibrate` and `wheel
/// validate`; the old names reach the same check, which names the new flag.
#[test]
fn test_gravity_has_one_name_and_the_old_names_still_work() {
    let d = scratch_dir("gravity-names");
    let fit = |flag: &str| {
        run_at_root(&[
            "soil",
            "fit",
            "--shear-peak",
            "data/kls1_shear_peak.csv",
            "--name",
            "x",
            "--out",
            &s(&d),
            flag,
            "0",
        ])
    };
    for flag in ["--gravity-m-s2", "--test-gravity-m-s2"] {
        let o = fit(flag);
        assert!(!o.status.success(), "{flag}");
        assert!(
            stderr(&o).contains("--gravity-m-s2 = 0 is out of range"),
            "{flag}: {}",
            stderr(&o)
        );
    }
    for cmd in ["calibrate", "validate"] {
        for flag in ["--gravity-m-s2", "--gravity"] {
            let mut args = vec!["wheel", cmd, "--data", "data/seed_testbed.csv", flag, "0"];
            if cmd == "calibrate" {
                args.extend(["--fit", "K", "--out", d.to_str().unwrap()]);
            }
            let o = run_at_root(&args);
            assert!(!o.status.success(), "{cmd} {flag}");
            let err = stderr(&o);
            assert!(
                err.contains("--gravity-m-s2") && err.contains("gravity_m_s2 = 0"),
                "{cmd} {flag}: {err}"
            );
        }
    }
}

/// Each command's help shows the new name and marks the old one deprecated.
#[test]
fn help_shows_the_new_names_and_marks_the_old_ones_deprecated() {
    for (cmd, new, old) in [
        (&["wheel"][..], "--wheel-radius-m", "--radius"),
        (&["wheel", "sweep"][..], "--load-n", "--load"),
        (&["wheel", "calibrate"][..], "--gravity-m-s2", "--gravity"),
        (
            &["wheel", "validate"][..],
            "--grouser-thickness-m",
            "--grouser-thickness",
        ),
        (&["sim"][..], "--wheel-width-m", "--wheel-width"),
        (&["soil", "fit"][..], "--gravity-m-s2", "--test-gravity-m-s2"),
        (&["power"][..], "--panel-area-m2", "--panel-area"),
        (&["power", "map"][..], "--lat-step-deg", "--lat-step"),
    ] {
        let help = ok(&cmd.iter().chain(&["--help"]).copied().collect::<Vec<_>>());
        assert!(help.contains(&format!("{new} <")), "{cmd:?}: {help}");
        assert!(
            help.contains(&format!("Old name `{old}`, deprecated")),
            "{cmd:?}: {help}"
        );
    }
}

/// `--out DIR` writes each command's files under fixed names in DIR (created if missing).
#[test]
fn out_is_a_directory_in_every_command() {
    let d = scratch_dir("out-dirs");
    let out = |name: &str| s(&d.join(name));
    ok(&[
        "wheel",
        "sweep",
        "--wheel-radius-m",
        "0.06",
        "--wheel-width-m",
        "0.1",
        "--load-n",
        "20",
        "--slip",
        "0.1,0.5",
        "--out",
        &out("sweep"),
    ]);
    ok(&[
        "soil",
        "fit",
        "--shear-peak",
        "data/kls1_shear_peak.csv",
        "--name",
        "x",
        "--out",
        &out("fit"),
    ]);
    ok(&[
        "wheel",
        "calibrate",
        "--data",
        "data/seed_testbed.csv",
        "--fit",
        "K",
        "--out",
        &out("cal"),
    ]);
    ok(&["moo", "run", "bnh", "--preset", "seed", "--quiet", "--out", &out("moo")]);
    ok(&["sim", "--duration-s", "1", "--quiet", "--out", &out("sim")]);
    ok(&["testbed", "--slip-step", "0.3", "--out", &out("testbed")]);
    for f in [
        "sweep/sweep.csv",
        "fit/soil.toml",
        "cal/wheel.toml",
        "moo/front.csv",
        "sim/timeseries.csv",
        "sim/summary.json",
    ] {
        let len = std::fs::metadata(d.join(f)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{f} not written");
    }
    assert!(
        std::fs::read_to_string(d.join("sweep/sweep.csv"))
            .unwrap()
            .starts_with("slip,")
    );
    assert!(d.join("testbed").is_dir());
}

/// `--out` naming a file, the old single-file use, is refused before any work with the
/// flag to use instead, and writes nothing.
#[test]
fn out_naming_a_file_is_refused_with_the_flag_to_use() {
    let d = scratch_dir("out-files");
    let cases: Vec<(Vec<&str>, &str, &str)> = vec![
        (
            vec![
                "wheel",
                "sweep",
                "--wheel-radius-m",
                "0.06",
                "--wheel-width-m",
                "0.1",
                "--load-n",
                "20",
                "--slip",
                "0.5",
            ],
            "s.csv",
            "--csv",
        ),
        (
            vec!["soil", "fit", "--shear-peak", "data/kls1_shear_peak.csv", "--name", "x"],
            "soil.toml",
            "--toml",
        ),
        (
            vec!["wheel", "calibrate", "--data", "data/seed_testbed.csv", "--fit", "K"],
            "c.toml",
            "--toml",
        ),
        (
            vec!["moo", "run", "bnh", "--preset", "seed", "--quiet"],
            "f.csv",
            "--csv",
        ),
    ];
    for (args, file, flag) in cases {
        let path = s(&d.join(file));
        let o = run_at_root(&args.iter().copied().chain(["--out", &path]).collect::<Vec<_>>());
        assert!(!o.status.success(), "{args:?}");
        let err = stderr(&o);
        assert!(
            err.contains("--out is an output directory") && err.contains(&format!("use {flag} {path}")),
            "{args:?}: {err}"
        );
        assert_eq!(stdout(&o), "", "{args:?}");
        assert!(!d.join(file).exists(), "{args:?} wrote {file}");
    }
    // An existing file as --out, whatever its name.
    let f = d.join("plain");
    std::fs::write(&f, "x").unwrap();
    let o = run(&["moo", "run", "bnh", "--preset", "seed", "--quiet", "--out", &s(&f)]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("use --csv"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "x");
}

/// The single-file flags write exactly the file named; `wheel calibrate` puts the posterior
/// samples beside `--toml`, and in `--out` as `posterior.csv`.
#[test]
fn single_file_flags_write_the_file_named() {
    let d = scratch_dir("single-files");
    ok(&[
        "moo",
        "run",
        "bnh",
        "--preset",
        "seed",
        "--quiet",
        "--csv",
        &s(&d.join("front-7.csv")),
    ]);
    assert!(
        std::fs::read_to_string(d.join("front-7.csv"))
            .unwrap()
            .contains("nsga-front-csv/1")
    );
    let base = [
        "wheel",
        "calibrate",
        "--data",
        "data/seed_testbed.csv",
        "--fit",
        "K",
        "--posterior",
        "40",
    ];
    ok(&base
        .iter()
        .copied()
        .chain(["--toml", &s(&d.join("w.toml"))])
        .collect::<Vec<_>>());
    assert!(d.join("w.toml").is_file() && d.join("w.posterior.csv").is_file());
    ok(&base
        .iter()
        .copied()
        .chain(["--out", &s(&d.join("cal"))])
        .collect::<Vec<_>>());
    assert!(d.join("cal/wheel.toml").is_file() && d.join("cal/posterior.csv").is_file());
    // Neither --out nor the file flag: a clap usage error naming both.
    let o = run(&["moo", "run", "bnh"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--out"), "{}", stderr(&o));
}
