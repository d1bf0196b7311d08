//! End-to-end checks of `rover-mdo power`: outputs and one-line errors.

mod common;

use common::run_text as run;

const SITE: [&str; 6] = ["power", "--lat-deg", "44.12", "--lon-deg", "-19.51", "--start"];

#[test]
fn csv_rows_carry_the_documented_columns() {
    let mut a = SITE.to_vec();
    a.extend(["2027-01-07T20:24:00Z", "--days", "1", "--step", "6h", "--format", "csv"]);
    let (ok, out, err) = run(&a);
    assert!(ok, "{err}");
    let mut lines = out.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time_utc,sun_elevation_deg,sun_azimuth_deg,incidence_deg,irradiance_w_m2,power_w"
    );
    assert_eq!(lines.count(), 5);
    assert!(err.contains("summary: energy_per_lunar_day_wh"), "{err}");
}

#[test]
fn json_summary_of_a_lunar_day() {
    let mut a = SITE.to_vec();
    a.extend(["2027-01-07T20:24:00Z", "--format", "json", "--summary-only"]);
    let (ok, out, err) = run(&a);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let s = &v["summary"];
    for k in [
        "sunrise_utc",
        "sunset_utc",
        "daylight_h",
        "mean_power_w",
        "max_power_w",
        "energy_per_lunar_day_wh",
    ] {
        assert!(!s[k].is_null(), "{k} missing in {s}");
    }
    let daylight = s["daylight_h"].as_f64().unwrap();
    assert!((340.0..370.0).contains(&daylight), "{daylight}");
    assert!(v.get("rows").is_none());
}

#[test]
fn seed_model_counts_hours() {
    let (ok, out, err) = run(&[
        "power",
        "--lat-deg",
        "44.12",
        "--model",
        "seed",
        "--days",
        "1",
        "--step",
        "12h",
        "--format",
        "csv",
    ]);
    assert!(ok, "{err}");
    assert!(out.starts_with("time_h,"), "{out}");
}

#[test]
fn bad_input_is_one_clear_line() {
    let cases: [(&[&str], &str); 6] = [
        (&["power", "--lat-deg", "95", "--model", "seed"], "latitude_deg = 95"),
        (
            &["power", "--lat-deg", "10", "--model", "seed", "--efficiency", "1.5"],
            "efficiency = 1.5",
        ),
        (
            &["power", "--lat-deg", "10", "--model", "seed", "--panel-area-m2", "-1"],
            "panel_area_m2 = -1",
        ),
        (
            &["power", "--lat-deg", "10", "--start", "2027-13-07T20:24:00Z"],
            "start.month = 13",
        ),
        (
            &["power", "--lat-deg", "10", "--model", "seed", "--step", "0s"],
            "step_s = 0",
        ),
        (
            &["power", "--lat-deg", "10", "--model", "seed", "--step", "-1h"],
            "step_s = -3600",
        ),
    ];
    for (args, needle) in cases {
        let (ok, _, err) = run(args);
        assert!(!ok, "{args:?} succeeded");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let (ok, _, err) = run(&["power", "--lat-deg", "10", "--start", "next tuesday"]);
    assert!(!ok && err.contains("start") && err.contains("next tuesday"), "{err}");
}

#[test]
fn map_writes_csv() {
    let dir = std::env::temp_dir().join(format!("rover-mdo-map-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let (ok, out, err) = run(&[
        "power",
        "map",
        "--year",
        "2027",
        "--lat-step-deg",
        "30",
        "--step",
        "6h",
        "--out",
        d,
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("noon maximum"), "{out}");
    let csv = std::fs::read_to_string(dir.join("energy_map.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "year,month,latitude_deg,noon_max_power_w,lunar_day_energy_wh,daily_energy_wh,mean_power_w,sunlit_fraction"
    );
    assert_eq!(csv.lines().count(), 1 + 12 * 7);
    for f in [
        "noon_max_power.png",
        "noon_max_power.svg",
        "daily_energy.png",
        "daily_energy.svg",
    ] {
        let len = std::fs::metadata(dir.join(f)).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{f}: {len} bytes");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn series_plot_is_written() {
    let path = std::env::temp_dir().join(format!("rover-mdo-power-{}.svg", std::process::id()));
    let p = path.to_str().unwrap();
    let (ok, _, err) = run(&[
        "power",
        "--lat-deg",
        "44.12",
        "--model",
        "seed",
        "--summary-only",
        "--plot",
        p,
    ]);
    assert!(ok, "{err}");
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.starts_with("<svg") || svg.contains("<svg"), "not an SVG");
    let _ = std::fs::remove_file(&path);
}
