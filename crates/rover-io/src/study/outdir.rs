//! Which run wrote a study's output directory, so that one directory never holds the
//! outputs of two runs: `manifest.json` names the command, the run id, the stages that ran
//! and every file written.
//!
//! - A run whose command covers the previous one's (`study` covers everything; `optimize`
//!   and `sensitivity` cover themselves) replaces it: once its own files are written, the
//!   previous run's files that it did not write again are removed.
//! - A run that does not cover the previous one (`sensitivity` into a directory of an
//!   `optimize` run) is refused before any work, unless it is asked to replace the previous
//!   outputs (`--replace`); they are then removed when the new run's are swapped in.
//!
//! A run's outputs replace the previous run's as a whole ([`Staging`]): they are written into
//! a staging folder inside the directory (`.staging.tmpPID`), which is renamed to
//! `.rover-mdo.commit` once complete (the commit point: before it the previous run is
//! untouched and the staging folder is a leftover the next run removes); the files are then
//! moved into place, the previous run's other files removed and the new manifest moved in
//! last. A run killed after the commit point is completed by the next lock of the directory
//! ([`recover`]), before anything else, so the directory holds the previous run or the new
//! one, never a mixture once locked again.
//!
//! Only files the manifest lists are ever removed, and only plain relative paths inside the
//! directory that pass through no symbolic link ([`crate::confine::check_below`]).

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
    if std::fs::symlink_metadata(&path).is_ok() {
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
    if std::fs::symlink_metadata(dir.join("summary.json")).is_ok() {
        return Ok(Some(Manifest {
            command: StudyCommand::Study,
            run_id: "unknown".into(),
            stages: StudyCommand::Study.stages().iter().map(|s| s.to_string()).collect(),
            files: Vec::new(),
        }));
    }
    Ok(None)
}

/// A manifest path that is a plain relative path inside the directory, through no
/// symbolic link.
fn inside(dir: &Path, rel: &str) -> Option<PathBuf> {
    let p = Path::new(rel);
    let plain = !rel.is_empty() && p.components().all(|c| matches!(c, Component::Normal(_)));
    (plain && crate::confine::check_below(dir, p).is_ok()).then(|| dir.join(p))
}

fn file_error(path: &Path) -> impl FnOnce(std::io::Error) -> IoError + '_ {
    move |source| IoError::File {
        path: path.to_path_buf(),
        source,
    }
}

fn remove_listed(dir: &Path, files: &[String], keep: &[String]) -> Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    for f in files.iter().filter(|f| !keep.contains(f)) {
        let Some(p) = inside(dir, f) else {
            tracing::warn!(file = %crate::error::sanitize(f, 120), "manifest entry outside the directory (or through a link): left alone");
            continue;
        };
        if std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_file()) {
            std::fs::remove_file(&p).map_err(file_error(&p))?;
            crate::confine::file_op();
            removed.push(p);
        }
    }
    Ok(removed)
}

/// Check, before any work, that a run of `cmd` may write into `dir`. A run that does not
/// cover the previous one is refused unless `replace` is given; with it, returns the
/// previous run's files the new run will remove when its outputs are swapped in (nothing is
/// removed before: a run that fails leaves the previous one whole).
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
    Ok(prev.files.iter().filter_map(|f| inside(dir, f)).collect())
}

/// The manifest of a run of `cmd` that wrote `files` (relative to the directory).
fn manifest_json(cmd: StudyCommand, run_id: &str, files: Vec<String>) -> String {
    let m = Manifest {
        command: cmd,
        run_id: run_id.to_string(),
        stages: cmd.stages().iter().map(|s| s.to_string()).collect(),
        files,
    };
    let mut js = serde_json::to_string_pretty(&m).unwrap_or_default();
    js.push('\n');
    js
}

/// The files of a run written in `base`, relative to it, with the optimization's checkpoint
/// (written while it runs, into the directory itself) when there is one.
fn listed_files(dir: &Path, base: &Path, cmd: StudyCommand, written: &[PathBuf]) -> Result<Vec<String>> {
    let rel = |p: &Path| p.strip_prefix(base).unwrap_or(p).to_string_lossy().replace('\\', "/");
    let mut files: Vec<String> = written.iter().map(|p| rel(p)).collect();
    if cmd != StudyCommand::Sensitivity
        && std::fs::symlink_metadata(dir.join(CHECKPOINT)).is_ok_and(|m| m.is_file())
        && !files.iter().any(|f| f == CHECKPOINT)
    {
        files.push(CHECKPOINT.into());
    }
    // Never list a path that leaves the directory or passes through a link.
    for f in &files {
        crate::confine::check_below(dir, Path::new(f)).map_err(file_error(&dir.join(f)))?;
    }
    Ok(files)
}

/// The optimization's checkpoint, written into the directory while the optimization runs
/// (so that `--resume` finds it whatever happens next), not staged.
const CHECKPOINT: &str = "checkpoint.json";

/// The folder a committed run is moved from.
pub const COMMIT_DIR: &str = ".rover-mdo.commit";

/// A run's outputs being written into a staging folder inside the output directory, to be
/// swapped in as a whole ([`commit`](Self::commit)). Dropped without a commit, the folder is
/// removed.
#[derive(Debug)]
pub struct Staging {
    dir: PathBuf,
    path: PathBuf,
    committed: bool,
}

impl Staging {
    /// A fresh staging folder in `dir` (`.staging.tmpPID`).
    pub fn begin(dir: &Path) -> Result<Staging> {
        let path = dir.join(format!(".staging.tmp{}", std::process::id()));
        crate::confine::check(&path).map_err(file_error(&path))?;
        if std::fs::symlink_metadata(&path).is_ok() {
            std::fs::remove_dir_all(&path).map_err(file_error(&path))?;
        }
        crate::confine::create_dir_all(&path).map_err(file_error(&path))?;
        Ok(Staging {
            dir: dir.to_path_buf(),
            path,
            committed: false,
        })
    }

    /// The staging folder: write the outputs here, with the layout they have in the
    /// directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Swap the staged outputs `written` (paths inside the staging folder) in as a whole,
    /// with the manifest of a run of `cmd`: the previous run's files not written again are
    /// removed. Returns the files in the directory, the manifest last.
    pub fn commit(mut self, cmd: StudyCommand, run_id: &str, written: &[PathBuf]) -> Result<Vec<PathBuf>> {
        let files = listed_files(&self.dir, &self.path, cmd, written)?;
        write_file(
            &self.path.join(MANIFEST),
            manifest_json(cmd, run_id, files.clone()).as_bytes(),
        )?;
        // A commit left by a killed run is completed first, so that the new one is the last.
        recover(&self.dir)?;
        let commit = self.dir.join(COMMIT_DIR);
        crate::confine::check(&commit).map_err(file_error(&commit))?;
        std::fs::rename(&self.path, &commit).map_err(file_error(&commit))?;
        crate::confine::file_op();
        self.committed = true;
        recover(&self.dir)?;
        let mut out: Vec<PathBuf> = files.iter().map(|f| self.dir.join(f)).collect();
        out.push(self.dir.join(MANIFEST));
        Ok(out)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.path);
        }
    }
}

/// Complete the swap of a committed run (`.rover-mdo.commit` in `dir`): move its files into
/// place, remove the previous run's files it did not write again, move its manifest in and
/// remove the folder. Every step can be repeated, so a run killed here is completed by the
/// next. Returns whether there was a commit to complete.
pub fn recover(dir: &Path) -> Result<bool> {
    let commit = dir.join(COMMIT_DIR);
    match std::fs::symlink_metadata(&commit) {
        Ok(m) if m.is_dir() => {}
        Ok(_) => {
            std::fs::remove_file(&commit).map_err(file_error(&commit))?;
            return Ok(false);
        }
        Err(_) => return Ok(false),
    }
    let new_manifest = commit.join(MANIFEST);
    if std::fs::symlink_metadata(&new_manifest).is_ok_and(|m| m.is_file()) {
        let text = crate::error::read_text(&new_manifest)?;
        let new: Manifest = serde_json::from_str(&text).map_err(|e| IoError::Parse {
            path: new_manifest.clone(),
            message: format!("not a study manifest ({})", crate::error::sanitize(&e.to_string(), 120)),
        })?;
        for f in &new.files {
            let from = commit.join(f);
            if crate::confine::check_below(&commit, Path::new(f)).is_err()
                || !std::fs::symlink_metadata(&from).is_ok_and(|m| m.is_file())
            {
                continue; // moved already, or the checkpoint (never staged)
            }
            let Some(to) = inside(dir, f) else {
                tracing::warn!(file = %crate::error::sanitize(f, 120), "committed file outside the directory (or through a link): left out");
                continue;
            };
            if let Some(parent) = to.parent() {
                crate::confine::create_dir_all(parent).map_err(file_error(parent))?;
            }
            std::fs::rename(&from, &to).map_err(file_error(&to))?;
            crate::confine::file_op();
        }
        // The previous run's files (its manifest is still in place until the next step).
        if let Ok(Some(prev)) = previous_run(dir) {
            remove_listed(dir, &prev.files, &new.files)?;
        }
        let to = dir.join(MANIFEST);
        std::fs::rename(&new_manifest, &to).map_err(file_error(&to))?;
        crate::confine::file_op();
        tracing::debug!(run = %crate::error::sanitize(&new.run_id, 40), "outputs swapped in");
    }
    std::fs::remove_dir_all(&commit).map_err(file_error(&commit))?;
    crate::confine::file_op();
    Ok(true)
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

    /// A whole run of `cmd` writing `files` (relative paths), staged and swapped in.
    fn run(d: &Path, cmd: StudyCommand, run_id: &str, files: &[&str]) {
        let stage = Staging::begin(d).unwrap();
        std::fs::create_dir_all(stage.path().join("plots")).unwrap();
        let w: Vec<PathBuf> = files.iter().map(|f| touch(stage.path(), f)).collect();
        stage.commit(cmd, run_id, &w).unwrap();
    }

    #[test]
    fn regression_sensitivity_after_optimize_is_refused_naming_the_previous_run() {
        let d = dir("refuse");
        run(
            &d,
            StudyCommand::Optimize,
            "run-1",
            &["pareto_front.csv", "report.html"],
        );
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
    fn replace_removes_the_previous_outputs_when_the_new_run_is_swapped_in() {
        let d = dir("replace");
        run(
            &d,
            StudyCommand::Optimize,
            "run-1",
            &["pareto_front.csv", "plots/pareto.svg"],
        );
        let to_remove = prepare(&d, StudyCommand::Sensitivity, true).unwrap();
        assert_eq!(to_remove.len(), 2, "{to_remove:?}");
        assert!(
            d.join("pareto_front.csv").exists(),
            "nothing removed before the run is done"
        );
        let stage = Staging::begin(&d).unwrap();
        let w = vec![touch(stage.path(), "sensitivity.csv")];
        stage.commit(StudyCommand::Sensitivity, "run-2", &w).unwrap();
        assert!(!d.join("pareto_front.csv").exists() && !d.join("plots/pareto.svg").exists());
        assert!(d.join("sensitivity.csv").exists() && !d.join(COMMIT_DIR).exists());
        let m = previous_run(&d).unwrap().unwrap();
        assert_eq!(
            (m.run_id.as_str(), m.files.as_slice()),
            ("run-2", &["sensitivity.csv".to_string()][..])
        );
        let _ = std::fs::remove_dir_all(&d);
    }

    /// A run killed after its commit point is completed by the next, which then swaps its
    /// own in; one killed before it leaves the previous run whole.
    #[test]
    fn a_swap_cut_short_is_completed_by_the_next_and_a_staging_cut_short_changes_nothing() {
        let d = dir("swap");
        run(&d, StudyCommand::Study, "run-1", &["a.csv", "old.csv"]);
        // Committed, not moved: as a kill right after the commit point leaves it.
        let commit = d.join(COMMIT_DIR);
        std::fs::create_dir_all(commit.join("plots")).unwrap();
        std::fs::write(commit.join("a.csv"), "new").unwrap();
        std::fs::write(commit.join("plots/p.svg"), "new").unwrap();
        std::fs::write(
            commit.join(MANIFEST),
            manifest_json(StudyCommand::Study, "run-2", vec!["a.csv".into(), "plots/p.svg".into()]),
        )
        .unwrap();
        assert!(recover(&d).unwrap());
        assert_eq!(std::fs::read_to_string(d.join("a.csv")).unwrap(), "new");
        assert!(!d.join("old.csv").exists() && d.join("plots/p.svg").exists() && !commit.exists());
        assert_eq!(previous_run(&d).unwrap().unwrap().run_id, "run-2");
        assert!(!recover(&d).unwrap());
        // Staged, not committed.
        let stage = Staging::begin(&d).unwrap();
        touch(stage.path(), "a.csv");
        drop(stage);
        assert_eq!(std::fs::read_to_string(d.join("a.csv")).unwrap(), "new");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_covering_run_removes_the_files_it_did_not_write_again() {
        let d = dir("stale");
        run(&d, StudyCommand::Study, "run-1", &["scenarios.csv", "report.html"]);
        // The next study has its scenarios switched off.
        run(&d, StudyCommand::Study, "run-2", &["report.html"]);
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
        run(&d, StudyCommand::Study, "y", &[]);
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
