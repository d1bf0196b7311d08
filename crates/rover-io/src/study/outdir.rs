//! Which run wrote a study's output directory, so that one directory never holds the
//! outputs of two runs: `manifest.json` names the command, the run id, the stages that ran
//! and every file written.
//!
//! - A run whose command covers the previous one's (`study` covers everything; `optimize`
//!   and `sensitivity` cover themselves) replaces it: once its own files are written, the
//!   previous run's files that it did not write again are removed.
//! - A run that does not cover the previous one (`sensitivity` into a directory of an
//!   `optimize` run) is refused before any work, unless it is asked to replace the previous
//!   outputs (`--replace`), which removes them first.
//!
//! Only files the manifest lists are ever removed, and only plain relative paths inside the
//! directory.

use crate::error::{IoError, Result, write_file};
use serde::{Deserialize, Serialize};
use std::path::{Component, Path, PathBuf};

/// The manifest's file name.
pub const MANIFEST: &str = "manifest.json";

/// The command that ran a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StudyCommand {
    /// `rover-mdo study` (and the Python `Study.run`): every stage.
    Study,
    /// `rover-mdo sensitivity`: site power and the sensitivity analysis.
    Sensitivity,
    /// `rover-mdo optimize`: site power and the optimization.
    Optimize,
}

impl StudyCommand {
    /// The command's name.
    pub fn name(self) -> &'static str {
        match self {
            StudyCommand::Study => "study",
            StudyCommand::Sensitivity => "sensitivity",
            StudyCommand::Optimize => "optimize",
        }
    }

    /// The stages it runs, in order.
    pub fn stages(self) -> &'static [&'static str] {
        match self {
            StudyCommand::Study => &[
                "site power",
                "sensitivity",
                "optimization",
                "scenarios",
                "other formulation",
                "testbed",
            ],
            StudyCommand::Sensitivity => &["site power", "sensitivity"],
            StudyCommand::Optimize => &["site power", "optimization"],
        }
    }

    /// Whether a run of `self` rewrites every kind of output a run of `prev` wrote.
    pub fn covers(self, prev: StudyCommand) -> bool {
        self == StudyCommand::Study || self == prev
    }
}

/// `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The command.
    pub command: StudyCommand,
    /// The run id.
    pub run_id: String,
    /// The stages that ran.
    pub stages: Vec<String>,
    /// Every file written, relative to the directory.
    pub files: Vec<String>,
}

/// The manifest of the run that wrote `dir`. A directory without one but with a
/// `summary.json` was written by an older release's `study`; one with neither holds no run.
pub fn previous_run(dir: &Path) -> Result<Option<Manifest>> {
    let path = dir.join(MANIFEST);
    if path.exists() {
        let text = crate::error::read_text(&path)?;
        let m: Manifest = serde_json::from_str(&text).map_err(|e| IoError::Parse {
            path: path.clone(),
            message: format!(
                "not a study manifest ({}); remove it, or choose another --out",
                crate::error::sanitize(&e.to_string(), 120)
            ),
        })?;
        return Ok(Some(m));
    }
    if dir.join("summary.json").exists() {
        return Ok(Some(Manifest {
            command: StudyCommand::Study,
            run_id: "unknown".into(),
            stages: StudyCommand::Study.stages().iter().map(|s| s.to_string()).collect(),
            files: Vec::new(),
        }));
    }
    Ok(None)
}

/// A manifest path that is a plain relative path inside the directory.
fn inside(dir: &Path, rel: &str) -> Option<PathBuf> {
    let p = Path::new(rel);
    let plain = !rel.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)));
    plain.then(|| dir.join(p))
}

fn remove_listed(dir: &Path, files: &[String], keep: &[String]) -> Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    for f in files.iter().filter(|f| !keep.contains(f)) {
        if let Some(p) = inside(dir, f)
            && p.is_file()
        {
            std::fs::remove_file(&p).map_err(|source| IoError::File {
                path: p.clone(),
                source,
            })?;
            removed.push(p);
        }
    }
    Ok(removed)
}

/// Check, before any work, that a run of `cmd` may write into `dir`; with `replace`, remove
/// the previous run's outputs when they would otherwise stay beside this run's. Returns the
/// files removed.
pub fn prepare(dir: &Path, cmd: StudyCommand, replace: bool) -> Result<Vec<PathBuf>> {
    let Some(prev) = previous_run(dir)? else {
        return Ok(Vec::new());
    };
    if cmd.covers(prev.command) {
        return Ok(Vec::new());
    }
    if !replace {
        let mut listed: Vec<&str> = prev.files.iter().map(String::as_str).take(4).collect();
        if prev.files.len() > 4 {
            listed.push("…");
        }
        return Err(IoError::Parse {
            path: dir.to_path_buf(),
            message: format!(
                "holds the outputs of `rover-mdo {}` (run {}: {}); `rover-mdo {}` writes only {} and would leave its report beside them. Choose another --out, or pass --replace to remove them first",
                prev.command.name(),
                crate::error::sanitize(&prev.run_id, 40),
                crate::error::sanitize(&listed.join(", "), 120),
                cmd.name(),
                cmd.stages().join(" and "),
            ),
        });
    }
    let mut removed = remove_listed(dir, &prev.files, &[])?;
    let m = dir.join(MANIFEST);
    if m.exists() {
        std::fs::remove_file(&m).map_err(|source| IoError::File {
            path: m.clone(),
            source,
        })?;
        removed.push(m);
    }
    Ok(removed)
}

/// After a run wrote `written` (absolute paths inside `dir`): remove what the previous run
/// wrote and this one did not, and write this run's manifest. Returns the manifest's path.
pub fn finish(dir: &Path, cmd: StudyCommand, run_id: &str, written: &[PathBuf]) -> Result<PathBuf> {
    let rel = |p: &Path| p.strip_prefix(dir).unwrap_or(p).to_string_lossy().replace('\\', "/");
    let mut files: Vec<String> = written.iter().map(|p| rel(p)).collect();
    // The optimization's checkpoint is written while it runs, outside the output writer.
    if cmd != StudyCommand::Sensitivity && dir.join("checkpoint.json").is_file() {
        files.push("checkpoint.json".into());
    }
    if let Some(prev) = previous_run(dir)?
        && cmd.covers(prev.command)
    {
        remove_listed(dir, &prev.files, &files)?;
    }
    let m = Manifest {
        command: cmd,
        run_id: run_id.to_string(),
        stages: cmd.stages().iter().map(|s| s.to_string()).collect(),
        files,
    };
    let path = dir.join(MANIFEST);
    let mut js = serde_json::to_string_pretty(&m).unwrap_or_default();
    js.push('\n');
    write_file(&path, js.as_bytes())?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rover-mdo-outdir-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("plots")).unwrap();
        d
    }

    fn touch(d: &Path, rel: &str) -> PathBuf {
        let p = d.join(rel);
        std::fs::write(&p, "x").unwrap();
        p
    }

    #[test]
    fn regression_sensitivity_after_optimize_is_refused_naming_the_previous_run() {
        let d = dir("refuse");
        let w = vec![touch(&d, "pareto_front.csv"), touch(&d, "report.html")];
        finish(&d, StudyCommand::Optimize, "run-1", &w).unwrap();
        let e = prepare(&d, StudyCommand::Sensitivity, false).unwrap_err().to_string();
        assert!(e.contains("`rover-mdo optimize`"), "{e}");
        assert!(
            e.contains("run-1") && e.contains("pareto_front.csv") && e.contains("--replace"),
            "{e}"
        );
        assert!(d.join("pareto_front.csv").exists(), "a refusal removes nothing");
        // The same command, or the whole study, may replace it.
        assert!(prepare(&d, StudyCommand::Optimize, false).unwrap().is_empty());
        assert!(prepare(&d, StudyCommand::Study, false).unwrap().is_empty());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn replace_removes_the_previous_outputs_before_the_run() {
        let d = dir("replace");
        let w = vec![touch(&d, "pareto_front.csv"), touch(&d, "plots/pareto.svg")];
        finish(&d, StudyCommand::Optimize, "run-1", &w).unwrap();
        let removed = prepare(&d, StudyCommand::Sensitivity, true).unwrap();
        assert_eq!(removed.len(), 3, "{removed:?}");
        assert!(!d.join("pareto_front.csv").exists() && !d.join("plots/pareto.svg").exists());
        assert!(previous_run(&d).unwrap().is_none());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_covering_run_removes_the_files_it_did_not_write_again() {
        let d = dir("stale");
        let w = vec![touch(&d, "scenarios.csv"), touch(&d, "report.html")];
        finish(&d, StudyCommand::Study, "run-1", &w).unwrap();
        // The next study has its scenarios switched off.
        let w2 = vec![touch(&d, "report.html")];
        finish(&d, StudyCommand::Study, "run-2", &w2).unwrap();
        assert!(!d.join("scenarios.csv").exists() && d.join("report.html").exists());
        let m = previous_run(&d).unwrap().unwrap();
        assert_eq!((m.run_id.as_str(), m.files.len()), ("run-2", 1));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_tampered_manifest_never_removes_a_file_outside_the_directory() {
        let d = dir("tamper");
        let outside = std::env::temp_dir().join(format!("rover-mdo-outdir-victim-{}", std::process::id()));
        std::fs::write(&outside, "keep").unwrap();
        let m = Manifest {
            command: StudyCommand::Optimize,
            run_id: "x".into(),
            stages: vec![],
            files: vec![
                outside.to_string_lossy().into_owned(),
                format!("../{}", outside.file_name().unwrap().to_string_lossy()),
            ],
        };
        std::fs::write(d.join(MANIFEST), serde_json::to_string(&m).unwrap()).unwrap();
        prepare(&d, StudyCommand::Sensitivity, true).unwrap();
        finish(&d, StudyCommand::Study, "y", &[]).unwrap();
        assert!(outside.exists());
        let _ = std::fs::remove_file(&outside);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn an_older_release_s_study_directory_counts_as_a_study() {
        let d = dir("older");
        touch(&d, "summary.json");
        assert_eq!(previous_run(&d).unwrap().unwrap().command, StudyCommand::Study);
        assert!(prepare(&d, StudyCommand::Optimize, false).is_err());
        let _ = std::fs::remove_dir_all(&d);
    }
}
