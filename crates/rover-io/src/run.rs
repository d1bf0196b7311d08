//! One run per output directory: an advisory lock on the directory, a run id, and the
//! clean-up of what a killed run left there.
//!
//! [`RunDir::acquire`] creates the directory, takes an exclusive advisory lock on its
//! `.rover-mdo.lock` (the operating system's `flock`, through the `fs4` crate; it is
//! released when the process ends, however it ends) and
//! removes the temporary files (`.NAME.tmpPID`, [`crate::atomic`]) that a killed run left
//! in the directory and its `plots/`. A second run on the same directory is refused at once
//! with the run id and the process id of the one holding it.
//!
//! The run id (`20261219T201530Z-4242`: the UTC start and the process id) is stamped in
//! `summary.json`, the report and the checkpoint, so that files of two runs can never be
//! taken for one.

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::error::{IoError, Result};

/// Name of the lock file in an output directory.
pub const LOCK_FILE: &str = ".rover-mdo.lock";

/// A locked output directory; the lock is held while this value lives.
#[derive(Debug)]
pub struct RunDir {
    dir: PathBuf,
    run_id: String,
    removed: Vec<PathBuf>,
    created: Vec<PathBuf>,
    lock_created: bool,
    _lock: File,
}

/// A fresh run id: the UTC time of the start and the process id.
pub fn new_run_id() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days as i64);
    format!(
        "{y:04}{m:02}{d:02}T{:02}{:02}{:02}Z-{}",
        rem / 3600,
        rem / 60 % 60,
        rem % 60,
        std::process::id()
    )
}

/// Gregorian date of a day count since 1970-01-01 (H. Hinnant's `civil_from_days`).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

fn io(path: &Path, source: std::io::Error) -> IoError {
    IoError::File {
        path: path.to_path_buf(),
        source,
    }
}

/// `O_NOFOLLOW` on Linux: opening a symbolic link fails instead of following it (0o400000
/// on x86 and RISC-V, 0o100000 on ARM; the check of the path before the open covers the
/// rest).
#[cfg(all(target_os = "linux", any(target_arch = "arm", target_arch = "aarch64")))]
const O_NOFOLLOW: i32 = 0o100000;
#[cfg(all(target_os = "linux", not(any(target_arch = "arm", target_arch = "aarch64"))))]
const O_NOFOLLOW: i32 = 0o400000;

/// The subdirectories the commands write into; a link in their place is refused at once.
pub const OUTPUT_SUBDIRS: &[&str] = &["plots"];

fn refused(dir: &Path, message: String) -> IoError {
    IoError::Parse {
        path: dir.to_path_buf(),
        message,
    }
}

/// Open the lock file without following a link: created exclusively when missing, else the
/// existing regular file with a single name. Returns the file and whether it was created.
fn open_lock(dir: &Path, path: &Path) -> Result<(File, bool)> {
    if std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink()) {
        return Err(refused(
            dir,
            format!("{LOCK_FILE} is a symbolic link: the lock file is never followed; remove it"),
        ));
    }
    let mut opts = OpenOptions::new();
    opts.read(true).write(true);
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::OpenOptionsExt;
        opts.custom_flags(O_NOFOLLOW);
    }
    let (f, created) = match opts.clone().create_new(true).open(path) {
        Ok(f) => (f, true),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => (opts.open(path).map_err(|e| io(path, e))?, false),
        Err(e) => return Err(io(path, e)),
    };
    let meta = f.metadata().map_err(|e| io(path, e))?;
    #[cfg(unix)]
    let links = std::os::unix::fs::MetadataExt::nlink(&meta);
    #[cfg(not(unix))]
    let links = 1;
    if !meta.is_file() || links != 1 {
        return Err(refused(
            dir,
            format!("{LOCK_FILE} is not a plain file of its own (another file type, or a hard link); remove it"),
        ));
    }
    Ok((f, created))
}

impl RunDir {
    /// Create `dir` if needed, lock it for this run and clean what a killed run left.
    pub fn acquire(dir: &Path) -> Result<RunDir> {
        Self::acquire_with_id(dir, new_run_id())
    }

    /// [`acquire`](Self::acquire) with a given run id.
    pub fn acquire_with_id(dir: &Path, run_id: String) -> Result<RunDir> {
        // The directories this run creates, removed again when it ends having written nothing.
        let created: Vec<PathBuf> = dir
            .ancestors()
            .filter(|a| !a.as_os_str().is_empty())
            .take_while(|a| std::fs::symlink_metadata(a).is_err())
            .map(Path::to_path_buf)
            .collect();
        std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
        let path = dir.join(LOCK_FILE);
        let (mut f, mut lock_created) = open_lock(dir, &path)?;
        match fs4::fs_std::FileExt::try_lock_exclusive(&f) {
            Ok(true) => {}
            Ok(false) => {
                let mut holder = String::new();
                let _ = (&f).take(200).read_to_string(&mut holder);
                let holder = crate::error::sanitize(holder.trim(), 80);
                return Err(IoError::Parse {
                    path: dir.to_path_buf(),
                    message: format!(
                        "output directory is in use by another run ({}); wait for it to end or choose another --out",
                        if holder.is_empty() {
                            "run id unknown".to_string()
                        } else {
                            holder
                        }
                    ),
                });
            }
            Err(e) => return Err(io(&path, e)),
        }
        // A run that ended having written nothing removes its lock file: the lock taken may
        // be on a file just removed, so it must still be the one under the name.
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            let same = |a: &std::fs::Metadata, b: &std::fs::Metadata| a.ino() == b.ino() && a.dev() == b.dev();
            let held = f.metadata().map_err(|e| io(&path, e))?;
            if !std::fs::symlink_metadata(&path).is_ok_and(|m| same(&m, &held)) {
                drop(f);
                let (g, c) = open_lock(dir, &path)?;
                if !fs4::fs_std::FileExt::try_lock_exclusive(&g).unwrap_or(false) {
                    return Err(refused(
                        dir,
                        "output directory is in use by another run; wait for it to end or choose another --out".into(),
                    ));
                }
                (f, lock_created) = (g, c);
            }
        }
        for sub in OUTPUT_SUBDIRS {
            crate::confine::check_below(dir, Path::new(sub)).map_err(|e| refused(dir, e.to_string()))?;
        }
        // The holder's identity, for the message of a second run.
        let stamp = format!("run {run_id}, pid {}\n", std::process::id());
        let _ = f
            .set_len(0)
            .and_then(|()| f.rewind())
            .and_then(|()| f.write_all(stamp.as_bytes()));
        crate::confine::register(dir);
        let mut run = RunDir {
            dir: dir.to_path_buf(),
            run_id,
            removed: Vec::new(),
            created,
            lock_created,
            _lock: f,
        };
        // A run killed while it swapped its outputs in is completed first.
        crate::study::outdir::recover(dir)?;
        run.removed = clean_leftovers(dir);
        Ok(run)
    }

    /// The run id.
    pub fn run_id(&self) -> &str {
        &self.run_id
    }

    /// The directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Temporary files of killed runs removed when the lock was taken.
    pub fn removed_leftovers(&self) -> &[PathBuf] {
        &self.removed
    }
}

impl Drop for RunDir {
    /// Release the directory. A run that wrote nothing (refused before any work) leaves no
    /// lock file it created and no directory it created.
    fn drop(&mut self) {
        crate::confine::unregister(&self.dir);
        let only_lock = std::fs::read_dir(&self.dir).is_ok_and(|rd| {
            rd.filter_map(|e| e.ok())
                .all(|e| e.file_name() == std::ffi::OsStr::new(LOCK_FILE))
        });
        if !(only_lock && self.lock_created) {
            return;
        }
        let _ = std::fs::remove_file(self.dir.join(LOCK_FILE));
        for d in &self.created {
            if std::fs::remove_dir(d).is_err() {
                break;
            }
        }
    }
}

/// Remove the temporary files and staging folders (`.NAME.tmpPID`) of dead processes in
/// `dir` and its subdirectories (one level: `plots/`, never through a link); returns them.
/// A temporary file of a live process (a command that does not lock, writing here now) is
/// left alone.
fn clean_leftovers(dir: &Path) -> Vec<PathBuf> {
    let mut removed = Vec::new();
    let mut dirs = vec![dir.to_path_buf()];
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.filter_map(|e| e.ok()) {
            if !e.file_type().is_ok_and(|t| t.is_dir()) {
                continue;
            }
            match e.file_name().to_str().and_then(crate::atomic::temp_owner) {
                Some(pid) if !crate::atomic::alive(pid) => {
                    if std::fs::remove_dir_all(e.path()).is_ok() {
                        tracing::warn!(folder = %e.path().display(), pid, "removed the staging folder of an interrupted run");
                        removed.push(e.path());
                    }
                }
                Some(_) => {}
                None => dirs.push(e.path()),
            }
        }
    }
    for d in dirs {
        removed.extend(crate::atomic::remove_dead_temps(&d));
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("rover-io-run-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    /// Issue E: two runs on one output directory both went ahead; the second is refused,
    /// naming the first, and may go ahead once the first is done.
    #[test]
    fn regression_e_a_second_run_on_a_locked_directory_is_refused() {
        let d = dir("lock");
        let first = RunDir::acquire_with_id(&d, "first".into()).unwrap();
        let e = RunDir::acquire_with_id(&d, "second".into()).unwrap_err().to_string();
        assert!(e.contains("in use by another run") && e.contains("run first"), "{e}");
        assert!(!e.contains('\n'), "{e}");
        drop(first);
        let again = RunDir::acquire_with_id(&d, "third".into()).unwrap();
        assert_eq!(again.run_id(), "third");
        drop(again);
        // The runs wrote nothing: the directory they created is gone with its lock file.
        assert!(!d.exists());
    }

    /// A lock file that is a link to a file elsewhere was truncated and overwritten.
    #[cfg(unix)]
    #[test]
    fn regression_2_a_symlinked_or_hard_linked_lock_file_is_refused_untouched() {
        let d = dir("locklink");
        std::fs::create_dir_all(&d).unwrap();
        let victim = std::env::temp_dir().join(format!("rover-io-run-victim-{}", std::process::id()));
        std::fs::write(&victim, "keep").unwrap();
        std::os::unix::fs::symlink(&victim, d.join(LOCK_FILE)).unwrap();
        let e = RunDir::acquire(&d).unwrap_err().to_string();
        assert!(e.contains("is a symbolic link") && !e.contains('\n'), "{e}");
        std::fs::remove_file(d.join(LOCK_FILE)).unwrap();
        std::fs::hard_link(&victim, d.join(LOCK_FILE)).unwrap();
        let e = RunDir::acquire(&d).unwrap_err().to_string();
        assert!(e.contains("hard link"), "{e}");
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep");
        std::fs::remove_file(&victim).unwrap();
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// Issue E: every killed run left `.NAME.tmpPID` files; the next run removes those of
    /// dead processes and keeps everything else.
    #[test]
    fn regression_e_leftovers_of_a_killed_run_are_removed_by_the_next() {
        let d = dir("leftovers");
        std::fs::create_dir_all(d.join("plots")).unwrap();
        // Process ids above the kernel's limit (2²² on Linux) are never alive.
        let dead = 4_194_999u32;
        for f in [
            format!(".summary.json.tmp{dead}"),
            format!("plots/.pareto.svg.tmp{dead}"),
        ] {
            std::fs::write(d.join(f), b"partial").unwrap();
        }
        let live = format!(".other.csv.tmp{}", std::process::id());
        std::fs::write(d.join(&live), b"mine").unwrap();
        std::fs::write(d.join("summary.json"), b"{}").unwrap();
        let run = RunDir::acquire(&d).unwrap();
        assert_eq!(run.removed_leftovers().len(), 2, "{:?}", run.removed_leftovers());
        assert!(d.join(&live).exists() && d.join("summary.json").exists());
        assert!(!d.join(format!(".summary.json.tmp{dead}")).exists());
        drop(run);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn run_ids_carry_the_utc_start_and_the_process() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(20_806), (2026, 12, 19));
        let id = new_run_id();
        assert!(id.ends_with(&format!("Z-{}", std::process::id())), "{id}");
        assert_eq!(id.find('T'), Some(8), "{id}");
    }
}
