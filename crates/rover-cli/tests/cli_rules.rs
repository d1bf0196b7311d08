//! What a user meets first: the soil looked up the same way by every command, the
//! `wheel calibrate` errors in the order a user fixes them, the tool's own help, and
//! suggestions that name the current flags.

mod common;

use common::{run_at_root, scratch_dir, stderr, stdout};

fn out(args: &[&str]) -> String {
    let o = run_at_root(args);
    assert!(o.status.success(), "rover-mdo {}: {}", args.join(" "), stderr(&o));
    stdout(&o)
}

/// Each command that takes a soil, with the soil's name in `{}`; the run's stdout must not
/// depend on the name's case.
#[test]
fn regression_every_command_that_takes_a_soil_reads_a_preset_name_in_any_case() {
    let d = scratch_dir("soil-case");
    let at = |name: &str| d.join(name).to_str().unwrap().to_string();
    let commands: Vec<Vec<String>> = vec![
        vec![
            "wheel",
            "--soil",
            "{}",
            "--wheel-radius-m",
            "0.06",
            "--wheel-width-m",
            "0.1",
            "--load-n",
            "48",
            "--slip",
            "0.3",
            "--format",
            "json",
        ],
        vec![
            "wheel",
            "sweep",
            "--soil",
            "{}",
            "--wheel-radius-m",
            "0.06",
            "--wheel-width-m",
            "0.1",
            "--load-n",
            "48",
            "--slip",
            "0:0.6:0.3",
            "--format",
            "csv",
        ],
        vec!["soil", "show", "{}", "--format", "toml"],
        vec!["testbed", "--soil", "{}", "--slip-step", "0.3", "--out", "{out}"],
        vec![
            "wheel",
            "calibrate",
            "--data",
            "data/seed_testbed.csv",
            "--fit",
            "K",
            "--soil",
            "{}",
            "--toml",
            "{out}/cal.toml",
        ],
        vec!["wheel", "validate", "--data", "data/seed_testbed.csv", "--soil", "{}"],
        vec![
            "soil",
            "fit",
            "--shear-peak",
            "data/kls1_shear_peak.csv",
            "--base-soil",
            "{}",
            "--name",
            "s",
            "--toml",
            "{out}/soil.toml",
        ],
        vec![
            "sim",
            "--preset",
            "flat",
            "--soil",
            "{}",
            "--duration-s",
            "2",
            "--summary-json",
            "{out}/s.json",
        ],
    ]
    .into_iter()
    .map(|c| c.into_iter().map(String::from).collect())
    .collect();
    for (i, cmd) in commands.iter().enumerate() {
        let mut results = Vec::new();
        for name in ["kls1", "KLS1"] {
            let dir = at(&format!("{i}-{name}"));
            std::fs::create_dir_all(&dir).unwrap();
            let args: Vec<String> = cmd
                .iter()
                .map(|a| a.replace("{}", name).replace("{out}", &dir))
                .collect();
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            results.push(out(&args).replace(&dir, "DIR"));
        }
        assert_eq!(results[0], results[1], "{cmd:?}");
    }
    let o = run_at_root(&[
        "wheel",
        "--soil",
        "kls9",
        "--wheel-radius-m",
        "0.06",
        "--wheel-width-m",
        "0.1",
        "--load-n",
        "48",
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("'kls9' is neither a preset"), "{}", stderr(&o));
}

#[test]
fn regression_wheel_calibrate_reports_a_missing_data_file_before_a_missing_output() {
    let o = run_at_root(&["wheel", "calibrate", "--data", "missing.csv", "--fit", "K,n1"]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("missing.csv") && e.contains("--data"), "{e}");
    assert!(!e.contains("--out"), "{e}");
    // With the data there, the output is what is missing.
    let o = run_at_root(&["wheel", "calibrate", "--data", "data/seed_testbed.csv", "--fit", "K,n1"]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("give --out DIR or --toml FILE"),
        "{e}"
    );
    // The usage line marks neither as required: either does.
    let help = out(&["wheel", "calibrate", "--help"]);
    let usage = help.lines().find(|l| l.starts_with("Usage:")).unwrap();
    assert!(usage.contains("[OPTIONS]") && !usage.contains("--out <OUT>"), "{usage}");
    assert!(
        help.contains("This or --toml") && help.contains("This or --out"),
        "{help}"
    );
}

#[test]
fn rover_mdo_help_says_what_the_tool_does_and_lists_the_main_commands() {
    let help = out(&["--help"]);
    assert!(!help.contains("The rover-mdo command-line tool."), "{help}");
    assert!(help.contains("solar-powered planetary rovers"), "{help}");
    for cmd in ["wheel", "soil", "power", "sim", "study", "testbed"] {
        assert!(help.contains(&format!("\n  {cmd} ")), "{cmd} missing from:\n{help}");
    }
    let short = out(&["-h"]);
    assert!(short.lines().next().unwrap().contains("planetary rovers"), "{short}");
}

#[test]
fn regression_a_near_miss_flag_suggests_the_current_name_not_a_deprecated_alias() {
    for (cmd, wrong, current) in [
        (vec!["wheel"], "--radius-m", "--wheel-radius-m"),
        (vec!["wheel"], "--width-m", "--wheel-width-m"),
        (vec!["wheel", "sweep"], "--radius-m", "--wheel-radius-m"),
    ] {
        let mut args = cmd.clone();
        args.extend([wrong, "0.06"]);
        let o = run_at_root(&args);
        assert!(!o.status.success());
        let e = stderr(&o);
        assert!(e.contains(&format!("'{current}'")), "{args:?}: {e}");
    }
}
