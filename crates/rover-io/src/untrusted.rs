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
    "output_tree",
    "study_json",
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
        "output_tree" => {
            output_tree(bytes);
            Ok(())
        }
        "study_json" => study_json(bytes),
        _ => return None,
    };
    Some(r.map_err(|e| {
        let line = crate::error::sanitize_line(&e.to_string());
        assert!(!line.contains('\n'), "a multi-line error: {line}");
        line
    }))
}

/// What `Study(dict)` of the Python module does with its dict once it holds only plain data:
/// the JSON text of it, turned into TOML and read as a study file.
fn study_json(bytes: &[u8]) -> crate::Result<()> {
    let p = Path::new("<dict>");
    let bad = |message: String| crate::IoError::Parse {
        path: p.to_path_buf(),
        message,
    };
    let v: serde_json::Value = serde_json::from_slice(bytes).map_err(|e| bad(e.to_string()))?;
    let t = toml::Value::try_from(v).map_err(|e| bad(format!("study dict: {e}")))?;
    let text = toml::to_string(&t).map_err(|e| bad(format!("study dict: {e}")))?;
    crate::study::study_from_text(&text, Path::new("/nonexistent-rover-mdo-fuzz/study.toml")).map(drop)
}

/// The names an output tree of [`output_tree`] is made of.
const TREE_NAMES: &[&str] = &[
    "plots",
    "link",
    "a.txt",
    "b",
    "manifest.json",
    ".rover-mdo.lock",
    ".rover-mdo.commit",
    "summary.json",
    ".staging.tmp4194999",
    "checkpoint.json",
    "report.html",
    "..",
];

/// Every file below `dir` (not following links) with its kind, length, contents and
/// modification time.
fn snapshot(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(rd) = std::fs::read_dir(&d) else { continue };
        for e in rd.filter_map(|e| e.ok()) {
            let p = e.path();
            let Ok(m) = std::fs::symlink_metadata(&p) else { continue };
            let what = if m.is_dir() {
                stack.push(p.clone());
                "dir".to_string()
            } else {
                format!(
                    "{:?} {:?} {:?}",
                    m.file_type(),
                    std::fs::read(&p).ok(),
                    m.modified().ok()
                )
            };
            out.push((p.to_string_lossy().into_owned(), what));
        }
    }
    out.sort();
    out
}

/// The manifest, replace and swap logic over a directory tree generated from `bytes` (in a
/// temporary folder): directories, files and symbolic links to a sentinel folder beside the
/// output directory, a tampered manifest and a half-done commit. Whatever the tree, nothing
/// in the sentinel folder may change; a change panics (what the fuzzer reports).
pub fn output_tree(bytes: &[u8]) {
    use crate::study::outdir::{self, StudyCommand};
    let base = std::env::temp_dir().join(format!("rover-mdo-fuzz-tree-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let (out, victim) = (base.join("out"), base.join("victim"));
    let _ = std::fs::create_dir_all(victim.join("b"));
    let _ = std::fs::create_dir_all(&out);
    let _ = std::fs::write(victim.join("a.txt"), "sentinel");
    let _ = std::fs::write(victim.join("b/c.txt"), "sentinel");
    let name = |b: u8| TREE_NAMES[b as usize % TREE_NAMES.len()];
    let mut listed: Vec<String> = Vec::new();
    let mut commit_listed: Vec<String> = Vec::new();
    let command = |b: u8| match b % 3 {
        0 => StudyCommand::Study,
        1 => StudyCommand::Sensitivity,
        _ => StudyCommand::Optimize,
    };
    for op in bytes.chunks(3).take(64) {
        let [o, a, b] = [op[0], *op.get(1).unwrap_or(&0), *op.get(2).unwrap_or(&0)];
        let rel = if b % 2 == 0 {
            name(a).to_string()
        } else {
            format!("{}/{}", name(a), name(b / 2))
        };
        let p = out.join(&rel);
        // The tree is made without writing through its own links.
        let plain = crate::confine::check_below(&out, Path::new(&rel)).is_ok();
        match o % 9 {
            0 | 1 if !plain => {}
            0 => drop(std::fs::create_dir_all(&p)),
            1 => drop(std::fs::write(&p, "x")),
            #[cfg(unix)]
            2 => drop(std::os::unix::fs::symlink(&victim, &p)),
            #[cfg(unix)]
            3 => drop(std::os::unix::fs::symlink(victim.join("a.txt"), &p)),
            #[cfg(unix)]
            4 => drop(std::os::unix::fs::symlink("../victim", &p)),
            5 => listed.push(rel),
            6 => listed.push(format!("{}/{}", victim.display(), name(a))),
            7 => commit_listed.push(rel),
            _ => listed.push(format!("../victim/{}", if a % 2 == 0 { "a.txt" } else { "b/c.txt" })),
        }
    }
    let manifest = |cmd: StudyCommand, files: &[String]| {
        serde_json::json!({"command": cmd.name(), "run_id": "fuzz", "stages": [], "files": files}).to_string()
    };
    let cmd = command(bytes.first().copied().unwrap_or(0));
    let plain = |rel: &str| crate::confine::check_below(&out, Path::new(rel)).is_ok();
    if !listed.is_empty() && plain(outdir::MANIFEST) {
        let _ = std::fs::write(out.join(outdir::MANIFEST), manifest(cmd, &listed));
    }
    let c = out.join(outdir::COMMIT_DIR);
    if !commit_listed.is_empty() && plain(outdir::COMMIT_DIR) && std::fs::create_dir_all(&c).is_ok() {
        for f in &commit_listed {
            let rel = format!("{}/{f}", outdir::COMMIT_DIR);
            if let Some(parent) = out.join(&rel).parent()
                && plain(&rel)
            {
                let _ = std::fs::create_dir_all(parent);
                let _ = std::fs::write(out.join(&rel), "new");
            }
        }
        if plain(&format!("{}/{}", outdir::COMMIT_DIR, outdir::MANIFEST)) {
            let _ = std::fs::write(c.join(outdir::MANIFEST), manifest(StudyCommand::Study, &commit_listed));
        }
    }
    // The sentinel folder as the tree left it; the run must not change it.
    let before = snapshot(&victim);
    let next = command(bytes.last().copied().unwrap_or(0));
    if let Ok(run) = crate::run::RunDir::acquire(&out) {
        if outdir::prepare(&out, next, true).is_ok()
            && let Ok(stage) = outdir::Staging::begin(&out)
        {
            let mut written = Vec::new();
            for f in ["summary.json", "plots/p.svg", "a.txt"] {
                let p = stage.path().join(f);
                if crate::error::write_file(&p, b"run").is_ok() {
                    written.push(p);
                }
            }
            let _ = stage.commit(next, run.run_id(), &written);
        }
        drop(run);
    }
    let after = snapshot(&victim);
    assert_eq!(before, after, "a file outside the output directory changed");
    let _ = std::fs::remove_dir_all(&base);
}
