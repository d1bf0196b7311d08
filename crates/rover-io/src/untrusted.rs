//! Every parser of untrusted input behind one entry point, for the fuzz targets (`fuzz/`)
//! and the regression test that feeds them the inputs the fuzzer found
//! (`tests/fuzz_regressions.rs`): a parser must return a value or an error, never panic,
//! hang or abort, whatever the bytes.

use std::path::Path;

/// The fuzz targets, one per parser: the name of its directory in `fuzz/corpus/` and
/// `fuzz/regressions/`, and of its binary in `fuzz/fuzz_targets/`.
pub const TARGETS: &[&str] = &[
    "study_toml",
    "soil_toml",
    "wheel_toml",
    "rover_toml",
    "scenario_toml",
    "esri_ascii",
    "geotiff",
    "pds3",
    "soil_test_csv",
    "calibration_csv",
    "nsga2_csv",
    "checkpoint",
];

/// Feed `bytes` to the parser of `target` (and the validation that follows it); `Err` holds
/// the parser's error as the command line would print it. `None` for an unknown target.
///
/// An error must be one line: the check is part of the contract (a panic is what the fuzzer
/// reports).
pub fn parse(target: &str, bytes: &[u8]) -> Option<Result<(), String>> {
    let text = || String::from_utf8_lossy(bytes).into_owned();
    let p = Path::new("input");
    let r: crate::Result<()> = match target {
        "study_toml" => {
            // A study names other files relative to itself: resolve them in a directory
            // that has none, so that the input alone decides.
            let t = text();
            crate::study::study_from_text(&t, Path::new("/nonexistent-rover-mdo-fuzz/study.toml")).map(|s| {
                let _ = crate::study::fingerprint::resolved_settings(&s.spec);
            })
        }
        "soil_toml" => crate::soil_file::SoilFile::parse(&text(), p).map(drop),
        "wheel_toml" => crate::wheel_file::WheelFile::parse(&text(), p).map(|w| {
            let _ = w.contact.resolve();
            if let (Some(r), Some(b)) = (w.radius_m, w.width_m) {
                let _ = rover_physics::wheel::WheelGeometry::smooth(r, b);
            }
        }),
        "rover_toml" => {
            let t = text();
            crate::rover_file::RoverFile::parse(&t, p).and_then(|f| f.resolve(&t, p).map(drop))
        }
        "scenario_toml" => {
            let t = text();
            crate::scenario_file::ScenarioFile::parse(&t, p).and_then(|f| f.check(&t, p))
        }
        "esri_ascii" => crate::dem::parse_esri_ascii(&text(), Path::new("input.asc")).map(drop),
        "geotiff" => crate::dem::decode_geotiff(bytes, Path::new("input.tif")).map(drop),
        "pds3" => crate::dem::decode_pds3(bytes, Path::new("/nonexistent-rover-mdo-fuzz/input.img")).map(drop),
        "soil_test_csv" => {
            let t = text();
            crate::fit_data::parse_pressure_sinkage(&t, p)
                .map(drop)
                .and(crate::fit_data::parse_shear_peak(&t, p).map(drop))
                .and(crate::fit_data::parse_shear_curve(&t, p).map(drop))
        }
        "calibration_csv" => crate::calibration_data::parse_test_points(&text(), p).map(drop),
        "nsga2_csv" => crate::moo_files::RunFile::parse(&text(), p).map(|r| {
            let _ = r.feasible_objectives();
            let _ = r.to_csv();
        }),
        "checkpoint" => crate::moo_files::parse_checkpoint(&text(), p).map(|cp| {
            // What `moo run --resume` does with it: the problem, the parameters, and the
            // state's consistency with both (no generation is run).
            let s = cp.state;
            if let Some(problem) = rover_design::moo::TestProblem::new(&s.problem) {
                let params = rover_design::moo::Nsga2Params {
                    n_gen: s.generation.max(1),
                    ..s.params.clone()
                };
                if let Ok(algo) = rover_design::moo::Nsga2::new(params) {
                    let _ = algo.resume(&problem, s, &mut rover_design::moo::NoObserver);
                }
            }
        }),
        _ => return None,
    };
    Some(r.map_err(|e| {
        let line = crate::error::sanitize_line(&e.to_string());
        assert!(!line.contains('\n'), "a multi-line error: {line}");
        line
    }))
}
