//! What the commands print: plain text when the output is not a terminal, counts as
//! integers, one clear line for a bad name, and output paths checked before the work.

mod common;

use common::{run, run_at_root, scratch_dir, stderr, stdout};

/// The log (here at `--log info`: one line per NSGA-II generation) goes to stderr, which in
/// the tests is a pipe: it must carry no colour codes.
#[test]
fn log_lines_carry_no_ansi_codes_when_stderr_is_not_a_terminal() {
    let d = scratch_dir("ansi");
    let o = run(&[
        "--log",
        "info",
        "moo",
        "run",
        "bnh",
        "--preset",
        "seed",
        "--csv",
        d.join("bnh.csv").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("INFO"), "expected log lines on stderr: {err}");
    assert!(!err.contains('\u{1b}'), "ANSI escape in stderr: {err:?}");
}

/// `steps` and `settle.iterations` are counts: "steps 40", not "steps 40.00000".
#[test]
fn sim_summary_prints_counts_as_integers() {
    let o = run(&["sim", "--duration-s", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    for key in ["steps", "settle.iterations"] {
        let line = out
            .lines()
            .find(|l| l.split_whitespace().next() == Some(key))
            .unwrap_or_else(|| panic!("no {key} row in {out}"));
        let value = line.split_whitespace().nth(1).unwrap();
        assert!(value.parse::<u64>().is_ok(), "{key} printed as {value:?}");
    }
    // Measured quantities keep their decimals.
    let distance = out
        .lines()
        .find(|l| l.split_whitespace().next() == Some("distance_m"))
        .unwrap();
    assert!(distance.contains('.'), "{distance}");
}

/// `--fit K,n2` once said "n2 = NaN: unknown parameter".
#[test]
fn an_unknown_fit_name_is_listed_without_nan() {
    let d = scratch_dir("unknown-fit");
    let o = run_at_root(&[
        "wheel",
        "calibrate",
        "--data",
        "data/seed_testbed.csv",
        "--fit",
        "K,n2",
        "--toml",
        d.join("c.toml").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(err.contains("unknown parameter 'n2'"), "{err}");
    assert!(err.contains("valid: a0, a1"), "{err}");
    assert!(!err.contains("NaN"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}

fn sweep(out: &str) -> std::process::Output {
    run(&[
        "wheel",
        "sweep",
        "--wheel-radius-m",
        "0.06",
        "--wheel-width-m",
        "0.10",
        "--load-n",
        "48",
        "--slip",
        "0:0.9:0.1",
        "--csv",
        out,
    ])
}

/// With `--csv F` the table goes to F alone.
#[test]
fn wheel_sweep_out_writes_the_file_and_prints_no_table() {
    let d = scratch_dir("sweep-out");
    let f = d.join("sweep.csv");
    let o = sweep(f.to_str().unwrap());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), "");
    let text = std::fs::read_to_string(&f).unwrap();
    assert!(text.starts_with("slip,"), "{text}");
    assert_eq!(text.lines().count(), 11);
}

/// An output path that can't be written (its "directory" is a file) fails before the sweep,
/// with nothing printed.
#[test]
fn wheel_sweep_checks_the_output_path_before_the_work() {
    let d = scratch_dir("sweep-bad-out");
    let file = d.join("a-file");
    std::fs::write(&file, "x").unwrap();
    let bad = file.join("sweep.csv");
    let o = sweep(bad.to_str().unwrap());
    assert!(!o.status.success());
    assert_eq!(stdout(&o), "");
    let err = stderr(&o);
    assert!(err.starts_with("error: --csv ") && err.contains("sweep.csv"), "{err}");
    let dir_out = sweep(d.to_str().unwrap());
    assert!(!dir_out.status.success());
    assert!(stderr(&dir_out).contains("is a directory"), "{}", stderr(&dir_out));
}
