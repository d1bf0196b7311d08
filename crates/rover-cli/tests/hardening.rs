//! The reproducers of the hardening review, each as a command: every one must end within a
//! bound time with exit status 1 and one line on standard error, `error: ...` — no panic,
//! abort or hang. Then the run hygiene: one run per output directory, leftovers of a killed
//! run, the clean-up on SIGTERM, the refusal of a resume of a changed study.

mod common;

use common::scratch_dir;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Run `rover-mdo ARGS`, killing it after `limit` (a hang fails the test); returns the
/// exit code and standard error.
fn run_bounded(args: &[&str], limit: Duration) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rover-mdo"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run rover-mdo");
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
            return (status.code(), err);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("rover-mdo {args:?} still running after {limit:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The command fails cleanly: exit status 1, one line `error: ...` containing `needle`.
fn refused(args: &[&str], needle: &str) -> String {
    let (code, err) = run_bounded(args, Duration::from_secs(60));
    assert_eq!(code, Some(1), "rover-mdo {args:?}: status {code:?}, stderr:\n{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "rover-mdo {args:?}: not one line:\n{err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    assert!(!err.contains("panicked") && !err.contains("[src/"), "{err}");
    assert!(
        err.contains(needle),
        "rover-mdo {args:?}: {needle:?} missing from {err}"
    );
    assert!(err.len() < 600, "rover-mdo {args:?}: an overlong line: {err}");
    err
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

fn fuzz_input(target: &str, name: &str) -> PathBuf {
    repo().join("fuzz/regressions").join(target).join(name)
}

#[test]
fn regression_a_pds3_radix_outside_2_to_36() {
    let d = scratch_dir("a");
    let img = d.join("radix.img");
    std::fs::copy(fuzz_input("pds3", "a_radix_40.img"), &img).unwrap();
    refused(&["sim", "--dem", &s(&img), "--duration-s", "5"], "LINES");
}

#[test]
fn regression_b_huge_values_never_reach_the_allocator() {
    let d = scratch_dir("b");
    refused(
        &["power", "map", "--lat-step-deg", "1e-300", "--out", &s(&d.join("map"))],
        "lat_step_deg = 1e-300",
    );
    refused(&["sim", "--duration-s", "1e300"], "duration_s = 1e300");
    refused(&["sim", "--duration-s", "1e9"], "duration_s = 1e9");
    let sc = d.join("long.toml");
    std::fs::copy(fuzz_input("scenario_toml", "b_duration_1e300.toml"), &sc).unwrap();
    refused(&["sim", &s(&sc)], "1e300");
    for (file, key) in [
        ("b_pop_size_1e12.toml", "pop_size"),
        ("b_sweep_points_1e11.toml", "sweep_points"),
    ] {
        let f = d.join(file);
        std::fs::copy(fuzz_input("study_toml", file), &f).unwrap();
        refused(&["study", &s(&f), "--out", &s(&d.join("out")), "--quiet"], key);
    }
}

#[test]
fn regression_c_no_hang_on_tiny_steps_huge_sizes_or_unbounded_counts() {
    let d = scratch_dir("c");
    refused(&["sim", "--dt-s", "1e-300"], "dt_s = 1e-300");
    refused(&["sim", "--dt-s", "1e-9"], "dt_s = 1e-9");
    let rover = d.join("rover.toml");
    std::fs::copy(fuzz_input("rover_toml", "c_size_1e300.toml"), &rover).unwrap();
    refused(&["sim", "--rover-file", &s(&rover), "--duration-s", "5"], "wheelbase_m");
    let front = s(&d.join("front.csv"));
    refused(
        &[
            "moo",
            "run",
            "zdt1",
            "--gen",
            "18446744073709551615",
            "--quiet",
            "--csv",
            &front,
        ],
        "n_gen",
    );
    refused(
        &["moo", "run", "zdt1", "--pop", "1000000000", "--quiet", "--csv", &front],
        "pop_size",
    );
    refused(
        &["moo", "run", "zdt1", "--threads", "1000000", "--quiet", "--csv", &front],
        "--threads = 1000000",
    );
    refused(
        &["power", "map", "--lat-step-deg", "1e-3", "--out", &s(&d.join("map"))],
        "lat_step_deg",
    );
    refused(
        &[
            "power",
            "--lat-deg",
            "44",
            "--model",
            "seed",
            "--panel-area-m2",
            "1e300",
        ],
        "panel_area_m2 = 1e300",
    );
}

/// A fast study: no sensitivity, scenarios or testbed, a small optimization.
fn small_study(dir: &Path, radius: &str) -> PathBuf {
    let f = dir.join(format!("study-{}.toml", radius.replace([',', ' ', '.'], "_")));
    std::fs::write(
        &f,
        format!(
            "name = \"small\"\nseed = 5\n[design]\nradius_m = [{radius}]\n[optimization]\npop_size = 8\nn_gen = 3\n\
             [sensitivity]\nenabled = false\n[scenarios]\nenabled = false\n[testbed]\nenabled = false\n"
        ),
    )
    .unwrap();
    f
}

#[test]
fn regression_d_resume_of_a_changed_study_is_refused_naming_the_change() {
    let d = scratch_dir("d");
    let out = d.join("out");
    let first = small_study(&d, "0.01, 0.15");
    let (code, err) = run_bounded(
        &["study", &s(&first), "--out", &s(&out), "--quiet"],
        Duration::from_secs(120),
    );
    assert_eq!(code, Some(0), "{err}");
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    let cp = std::fs::read_to_string(out.join("checkpoint.json")).unwrap();
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
    let run_id = v["run_id"].as_str().unwrap().to_string();
    assert!(cp.contains(&run_id) && report.contains(&run_id), "run id {run_id}");
    // Same study: the resume goes on.
    let (code, err) = run_bounded(
        &["study", &s(&first), "--out", &s(&out), "--quiet", "--resume"],
        Duration::from_secs(120),
    );
    assert_eq!(code, Some(0), "{err}");
    // Other radius bounds: refused, naming them.
    let changed = small_study(&d, "0.05, 0.08");
    let err = refused(
        &["study", &s(&changed), "--out", &s(&out), "--quiet", "--resume"],
        "radius_bounds_m",
    );
    assert!(err.contains("0.15 → 0.08"), "{err}");
}

#[test]
fn regression_e_a_second_run_on_one_output_directory_is_refused() {
    let d = scratch_dir("e");
    let out = d.join("out");
    let holder = rover_io::run::RunDir::acquire_with_id(&out, "the-first-run".into()).unwrap();
    let study = small_study(&d, "0.01, 0.15");
    refused(
        &["study", &s(&study), "--out", &s(&out), "--quiet"],
        "in use by another run (run the-first-run",
    );
    refused(
        &["sim", "--duration-s", "5", "--out", &s(&out)],
        "in use by another run",
    );
    drop(holder);
    // A leftover of a killed run (its process long gone) is removed by the next run. (The
    // holder wrote nothing, so it removed the directory it created.)
    std::fs::create_dir_all(&out).unwrap();
    let leftover = out.join(".summary.json.tmp4194999");
    std::fs::write(&leftover, b"partial").unwrap();
    let (code, err) = run_bounded(
        &["study", &s(&study), "--out", &s(&out), "--quiet"],
        Duration::from_secs(120),
    );
    assert_eq!(code, Some(0), "{err}");
    assert!(!leftover.exists());
    let temps: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(temps.is_empty(), "{temps:?}");
}

#[test]
fn regression_e_sigterm_removes_temporaries_and_exits_143() {
    let d = scratch_dir("sigterm");
    let out = d.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_rover-mdo"))
        .args(["sim", "--duration-s", "3000", "--quiet", "--out", &s(&out)])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for the lock (the run has started), then terminate it.
    let start = Instant::now();
    while !out.join(rover_io::run::LOCK_FILE).exists() {
        assert!(start.elapsed() < Duration::from_secs(60), "the run did not start");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(200));
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    assert_eq!(status.code(), Some(143), "{err}");
    assert!(err.contains("interrupted by SIGTERM"), "{err}");
    let temps: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(temps.is_empty(), "{temps:?}");
}

#[test]
fn regression_f_a_geotiff_error_is_one_line() {
    let d = scratch_dir("f");
    let tif = d.join("big-ascii.tif");
    std::fs::copy(fuzz_input("geotiff", "f_oversized_ascii_tag.tif"), &tif).unwrap();
    refused(&["sim", "--dem", &s(&tif), "--duration-s", "5"], "tag 42113");
}

#[test]
fn regression_g_untrusted_text_in_errors_is_escaped_and_cut() {
    let d = scratch_dir("g");
    let csv = d.join("points.csv");
    std::fs::write(&csv, format!("wheel,\"bad\nheader\r{}\",x\n1,2,3\n", "y".repeat(3000))).unwrap();
    let study = d.join("study.toml");
    std::fs::write(&study, "[testbed]\ndata = \"points.csv\"\n").unwrap();
    let err = refused(
        &["study", &s(&study), "--out", &s(&d.join("out")), "--quiet"],
        "points.csv",
    );
    assert!(!err.trim_end().contains('\r'), "{err}");
    let img = d.join("cr.img");
    std::fs::copy(fuzz_input("pds3", "g_carriage_return_in_label.img"), &img).unwrap();
    let err = refused(&["sim", "--dem", &s(&img), "--duration-s", "5"], "cr.img");
    assert!(!err.trim_end().contains('\r'), "{err}");
}

#[test]
fn regression_h_empty_testbed_slips_fail_before_any_stage_runs() {
    let d = scratch_dir("h");
    let study = d.join("study.toml");
    std::fs::copy(fuzz_input("study_toml", "h_testbed_slips_empty.toml"), &study).unwrap();
    let out = d.join("out");
    refused(&["study", &s(&study), "--out", &s(&out), "--quiet"], "testbed.slips");
    assert!(!out.exists(), "files were written before the error");
}

#[test]
fn regression_tampered_checkpoints_are_refused() {
    let d = scratch_dir("tampered");
    let cp = d.join("cp.json");
    let (code, err) = run_bounded(
        &[
            "moo",
            "run",
            "zdt1",
            "--pop",
            "8",
            "--gen",
            "2",
            "--quiet",
            "--checkpoint",
            &s(&cp),
            "--csv",
            &s(&d.join("front.csv")),
        ],
        Duration::from_secs(60),
    );
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&cp).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    for (what, edit, needle) in [
        ("x", "x", "x1 = 1e300 lies outside the bounds"),
        ("rank", "rank", "rank 1000000000 is out of range"),
    ] {
        let mut t = v.clone();
        let m = &mut t["state"]["population"][0];
        if edit == "x" {
            m["x"][0] = serde_json::json!(1e300);
        } else {
            m["rank"] = serde_json::json!(1_000_000_000u64);
        }
        let f = d.join(format!("{what}.json"));
        std::fs::write(&f, serde_json::to_string(&t).unwrap()).unwrap();
        let out = s(&d.join("resumed.csv"));
        refused(
            &["moo", "run", "--resume", &s(&f), "--gen", "3", "--quiet", "--csv", &out],
            needle,
        );
    }
}
