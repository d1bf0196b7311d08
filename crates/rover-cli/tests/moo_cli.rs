//! `rover-mdo moo`: a run writes a result file that `score` reads; a resumed run writes the
//! same population as an uninterrupted one; bad flags give one-line errors.

mod common;

use common::{run, scratch_file};

use std::path::PathBuf;

fn population(path: &PathBuf) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with("# wall_s"))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn run_score_and_resume() {
    let full = scratch_file("full.csv");
    let part = scratch_file("part.csv");
    let resumed = scratch_file("resumed.csv");
    let cp = scratch_file("cp.json");
    let ok = |args: &[&str]| {
        let out = run(args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let s = |p: &PathBuf| p.to_str().unwrap().to_string();
    ok(&[
        "moo",
        "run",
        "bnh",
        "--preset",
        "seed",
        "--gen",
        "12",
        "--seed",
        "3",
        "--quiet",
        "--csv",
        &s(&full),
    ]);
    ok(&[
        "moo",
        "run",
        "bnh",
        "--preset",
        "seed",
        "--gen",
        "5",
        "--seed",
        "3",
        "--threads",
        "2",
        "--quiet",
        "--checkpoint",
        &s(&cp),
        "--csv",
        &s(&part),
    ]);
    ok(&[
        "moo",
        "run",
        "--resume",
        &s(&cp),
        "--gen",
        "12",
        "--threads",
        "1",
        "--quiet",
        "--csv",
        &s(&resumed),
    ]);
    assert_eq!(population(&full), population(&resumed));
    let text = std::fs::read_to_string(&full).unwrap();
    assert!(text.contains("# n_eval: 600\n") && text.contains("# pm_prob_var: 0.04\n"));
    let score = ok(&["moo", "score", &s(&full), "--format", "csv"]);
    let row: Vec<&str> = score.lines().nth(1).unwrap().split(',').collect();
    assert_eq!(row[1], "bnh");
    let ratio: f64 = row[5].parse().unwrap();
    assert!(ratio > 0.5 && ratio <= 1.0, "{ratio}");
    for p in [full, part, resumed, cp] {
        let _ = std::fs::remove_file(p);
    }
}

#[test]
fn bad_flags_are_one_line_errors() {
    for (args, needle) in [
        (
            vec!["moo", "run", "zdt1", "--pop", "2", "--csv", "x.csv"],
            "pop_size = 2",
        ),
        (
            vec!["moo", "run", "zdt1", "--pop", "9", "--csv", "x.csv"],
            "must be even",
        ),
        (
            vec!["moo", "run", "zdt1", "--pm-prob-var", "1.5", "--csv", "x.csv"],
            "pm_prob_var = 1.5",
        ),
        (
            vec!["moo", "run", "zdt1", "--sbx-eta", "-1", "--csv", "x.csv"],
            "sbx_eta = -1",
        ),
        (vec!["moo", "run", "nope", "--csv", "x.csv"], "unknown"),
    ] {
        let out = run(&args);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(needle) && err.trim().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
}
