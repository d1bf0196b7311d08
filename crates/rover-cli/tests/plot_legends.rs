//! Every plot the command line and the study report draw, checked from the plot layer's own
//! record of where it put each legend box and each data point, line pixel, bar and image
//! (`ROVER_MDO_PLOT_LAYOUT`): no legend covers data, no legend leaves its image, and maps
//! are drawn to equal scale.

mod common;

use common::scratch_dir;
use std::path::Path;
use std::process::Command;

type Rect = [i64; 4];

fn rect(v: &serde_json::Value) -> Rect {
    let a: Vec<i64> = v.as_array().unwrap().iter().map(|x| x.as_i64().unwrap()).collect();
    [a[0], a[1], a[2], a[3]]
}

fn overlap(a: &Rect, b: &Rect) -> bool {
    a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3]
}

/// Run `rover-mdo ARGS` from the repository root with the layout dump on; the charts it drew.
fn charts(name: &str, args: &[&str]) -> Vec<serde_json::Value> {
    let log = scratch_dir(name).join("layout.jsonl");
    let o = Command::new(env!("CARGO_BIN_EXE_rover-mdo"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .env("ROVER_MDO_PLOT_LAYOUT", &log)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "rover-mdo {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    text.lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

/// Check every chart; returns (charts, legends, marker labels) checked.
fn check(what: &str, charts: &[serde_json::Value]) -> (usize, usize, usize) {
    assert!(!charts.is_empty(), "{what}: no chart drawn");
    let mut legends = 0;
    let mut labelled = 0;
    for c in charts {
        let file = c["file"].as_str().unwrap();
        let size = c["size"].as_array().unwrap();
        let (w, h) = (size[0].as_i64().unwrap(), size[1].as_i64().unwrap());
        for p in c["panels"].as_array().unwrap() {
            let title = p["title"].as_str().unwrap();
            let kind = p["kind"].as_str().unwrap();
            assert!(!kind.is_empty(), "{what}: {file}: a legend without its panel");
            let data: Vec<Rect> = p["data"].as_array().unwrap().iter().map(rect).collect();
            assert!(!data.is_empty(), "{what}: {file}: `{title}` recorded no data");
            if !p["legend"].is_null() {
                legends += 1;
                let l = rect(&p["legend"]);
                assert!(
                    l[0] >= 0 && l[1] >= 0 && l[2] < w && l[3] < h,
                    "{what}: {file}: the legend {l:?} of `{title}` leaves the {w}×{h} image"
                );
                if let Some(d) = data.iter().find(|d| overlap(&l, d)) {
                    panic!("{what}: {file}: the legend {l:?} of `{title}` covers data at {d:?}");
                }
            }
            // Marker labels: inside the plot area, clear of each other.
            let labels: Vec<Rect> = p["labels"]
                .as_array()
                .map_or(Vec::new(), |v| v.iter().map(rect).collect());
            let area = rect(&p["plot_area"]);
            for (i, l) in labels.iter().enumerate() {
                assert!(
                    l[0] >= area[0] && l[1] >= area[1] && l[2] <= area[2] && l[3] <= area[3],
                    "{what}: {file}: a marker label {l:?} of `{title}` leaves the plot area {area:?}"
                );
                if let Some(o) = labels[i + 1..].iter().find(|o| overlap(l, o)) {
                    panic!("{what}: {file}: marker labels {l:?} and {o:?} of `{title}` overlap");
                }
            }
            labelled += labels.len();
            if kind == "relief" {
                let a = rect(&p["plot_area"]);
                let r: Vec<f64> = p["range"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect();
                let (lx, ly) = (r[1] - r[0], r[3] - r[2]);
                let (sx, sy) = ((a[2] - a[0] + 1) as f64 / lx, (a[3] - a[1] + 1) as f64 / ly);
                assert!(
                    (sx - sy).abs() <= 2.0 / lx.min(ly),
                    "{what}: {file}: `{title}` at {sx} px/m across and {sy} px/m up"
                );
            }
        }
    }
    (charts.len(), legends, labelled)
}

#[test]
fn legends_cover_no_data_in_the_study_report() {
    let d = scratch_dir("study-out");
    let c = charts("study", &["study", "--quick", "--quiet", "--out", d.to_str().unwrap()]);
    let (n, legends, labels) = check("study --quick", &c);
    // plots/*.svg and the same charts inline in report.html.
    assert!(
        n >= 10 && legends >= 5 && labels >= 10,
        "{n} charts, {legends} legends, {labels} labels"
    );
    // The seed formulation's Pareto plot, with the seed's reported points in its second panel.
    let d = scratch_dir("study-seed-out");
    let c = charts(
        "study-seed",
        &[
            "study",
            "--quick",
            "--quiet",
            "--formulation",
            "seed",
            "--no-compare",
            "--out",
            d.to_str().unwrap(),
        ],
    );
    let pareto: Vec<serde_json::Value> = c
        .into_iter()
        .filter(|c| c["file"].as_str().unwrap().ends_with("pareto.svg"))
        .collect();
    assert!(
        !d.join("plots/front_projections.svg").exists(),
        "with the seed's two objectives the Pareto plot is the one projection"
    );
    let (_, _, labels) = check("study --formulation seed", &pareto);
    assert!(labels >= 6, "{labels} labels in the Pareto plot");
}

#[test]
fn legends_cover_no_data_in_the_command_line_plots() {
    let d = scratch_dir("cli-out");
    let f = |name: &str| d.join(name).to_str().unwrap().to_string();
    let runs: Vec<(&str, Vec<String>)> = vec![
        (
            "testbed",
            vec![
                "testbed".into(),
                "--out".into(),
                f("testbed"),
                "--slip-step".into(),
                "0.1".into(),
            ],
        ),
        (
            "wheel sweep",
            "wheel sweep --wheel-radius-m 0.06 --wheel-width-m 0.10 --load-n 48,80 --slip 0:0.9:0.1 --plot"
                .split(' ')
                .map(String::from)
                .chain([f("sweep.svg")])
                .collect(),
        ),
        (
            "soil fit",
            "soil fit --pressure-sinkage data/kls1_bevameter.csv --shear-peak data/kls1_shear_peak.csv \
             --shear-curve data/kls1_shear_curve.csv --base-soil kls1-bevameter --name fitted --toml"
                .split_whitespace()
                .map(String::from)
                .chain([f("soil.toml"), "--plot".into(), f("fit.png")])
                .collect(),
        ),
        (
            "wheel calibrate",
            "wheel calibrate --data data/seed_testbed.csv --fit K,n1 --toml"
                .split(' ')
                .map(String::from)
                .chain([f("cal.toml"), "--plot".into(), f("cal.svg")])
                .collect(),
        ),
        (
            "power",
            "power --lat-deg 44.12 --lon-deg -19.51 --start 2027-01-07T20:24:00Z --days 3 --summary-only --plot"
                .split(' ')
                .map(String::from)
                .chain([f("power.png")])
                .collect(),
        ),
        (
            "power map",
            "power map --year 2027 --lat-step-deg 30 --out"
                .split(' ')
                .map(String::from)
                .chain([f("map")])
                .collect(),
        ),
        (
            "sim",
            "sim --scenario side-2.2 --duration-s 20 --plot"
                .split(' ')
                .map(String::from)
                .chain([f("side.svg")])
                .collect(),
        ),
        (
            "sim craters",
            "sim --terrain craters --rocks 0.02 --seed 7 --speed --duration-s 20 --plot"
                .split(' ')
                .map(String::from)
                .chain([f("craters.png")])
                .collect(),
        ),
    ];
    let (mut total, mut legends) = (0, 0);
    for (what, args) in &runs {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (n, l, _) = check(what, &charts(&what.replace(' ', "-"), &args));
        total += n;
        legends += l;
    }
    assert!(total >= 12 && legends >= 8, "{total} charts, {legends} legends");
    assert!(Path::new(&f("craters.png")).exists());
}
