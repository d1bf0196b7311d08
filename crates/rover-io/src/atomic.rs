//! Atomic file output: write to a temporary file beside the target, then rename.
//!
//! Every temporary file in flight is registered, so that an interrupted run removes them
//! ([`remove_in_flight`], called on SIGINT and SIGTERM by the command line), and one left by
//! a killed run is recognised by its name, `.NAME.tmpPID` ([`temp_owner`]), and removed by
//! the next run in that directory (`crate::run::RunDir`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

/// Temporary files being written now.
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Set once the process is shutting down: no new temporary file is started.
static SHUTTING_DOWN: AtomicBool = AtomicBool::new(false);

/// Register a temporary file as in flight; refused once the process is shutting down.
pub fn register_temp(path: &Path) -> std::io::Result<()> {
    let mut v = IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner());
    if SHUTTING_DOWN.load(Ordering::SeqCst) {
        return Err(std::io::Error::new(
            std::io::ErrorKind::Interrupted,
            "the run is being interrupted",
        ));
    }
    v.push(path.to_path_buf());
    Ok(())
}

/// Forget a temporary file (renamed into place or removed).
pub fn unregister_temp(path: &Path) {
    let mut v = IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(i) = v.iter().position(|p| p == path) {
        v.swap_remove(i);
    }
}

/// Remove every temporary file in flight and refuse new ones; returns how many were
/// removed. For the handler of SIGINT and SIGTERM, before the process exits.
pub fn remove_in_flight() -> usize {
    SHUTTING_DOWN.store(true, Ordering::SeqCst);
    let mut v = IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner());
    let n = v.iter().filter(|p| std::fs::remove_file(p).is_ok()).count();
    v.clear();
    n
}

/// The process id in the name of a temporary file of [`write_atomic`] (`.NAME.tmpPID`);
/// `None` for any other name.
pub fn temp_owner(file_name: &str) -> Option<u32> {
    let rest = file_name.strip_prefix('.')?;
    let (_, pid) = rest.rsplit_once(".tmp")?;
    if pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    pid.parse().ok()
}

/// Remove the temporary files (`.NAME.tmpPID`, regular files) of dead processes in `dir`;
/// returns them.
pub fn remove_dead_temps(dir: &Path) -> Vec<PathBuf> {
    let mut removed = Vec::new();
    let Ok(rd) = std::fs::read_dir(dir) else {
        return removed;
    };
    for e in rd.filter_map(|e| e.ok()) {
        let name = e.file_name();
        let Some(pid) = name.to_str().and_then(temp_owner) else {
            continue;
        };
        if !alive(pid) && e.file_type().is_ok_and(|t| t.is_file()) && std::fs::remove_file(e.path()).is_ok() {
            tracing::warn!(file = %e.path().display(), pid, "removed a temporary file left by an interrupted run");
            removed.push(e.path());
        }
    }
    removed
}

/// [`remove_dead_temps`] once per directory and process.
fn remove_dead_temps_once(dir: &Path) {
    static DONE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
    let mut done = DONE.lock().unwrap_or_else(|e| e.into_inner());
    if !done.iter().any(|d| d == dir) {
        done.push(dir.to_path_buf());
        drop(done);
        remove_dead_temps(dir);
    }
}

/// Whether process `pid` is alive (Linux: `/proc/PID`; elsewhere assumed alive, so that
/// nothing of a running process is ever removed).
pub fn alive(pid: u32) -> bool {
    pid == std::process::id() || !Path::new("/proc/self").exists() || Path::new("/proc").join(pid.to_string()).exists()
}

/// Write `bytes` to `path` atomically: a reader sees either the old file or the whole new
/// one, never a half-written file. Parent directories are created. On any error (a full
/// disk, say) the temporary file is removed.
///
/// Below a locked output directory no component of `path` may be a symbolic link
/// ([`crate::confine`]). The temporary file is created exclusively (a link or a file
/// planted under its name is removed, never followed), and the first write into a directory
/// removes the temporary files that killed processes left there.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    crate::confine::check(path)?;
    crate::confine::create_dir_all(&dir)?;
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "path has no file name"))?;
    remove_dead_temps_once(&dir);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    register_temp(&tmp)?;
    let result = (|| {
        let mut f = match std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                std::fs::remove_file(&tmp)?;
                std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp)?
            }
            r => r?,
        };
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        crate::confine::file_op();
        std::fs::rename(&tmp, path)?;
        crate::confine::file_op();
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    unregister_temp(&tmp);
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_and_replaces_without_leaving_temporaries() {
        let dir = std::env::temp_dir().join(format!("rover-io-atomic-{}", std::process::id()));
        let path = dir.join("sub").join("out.txt");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"two");
        let leftovers: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
        // Other tests of this process write at the same time: only this test's own
        // temporaries must be gone from the list.
        assert!(!IN_FLIGHT.lock().unwrap().iter().any(|p| p.starts_with(&dir)));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// Issue E: a failed write (here: the target is a directory, so the rename fails after
    /// the data were written, as a full disk fails the write) left its `.NAME.tmpPID`.
    #[test]
    fn regression_e_a_failed_write_removes_its_temporary_file() {
        let dir = std::env::temp_dir().join(format!("rover-io-atomic-fail-{}", std::process::id()));
        let target = dir.join("plot.svg");
        std::fs::create_dir_all(target.join("occupied")).unwrap();
        assert!(write_atomic(&target, &[b'x'; 45_000]).is_err());
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["plot.svg"], "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn temporary_names_give_their_owner() {
        assert_eq!(temp_owner(".summary.json.tmp4242"), Some(4242));
        assert_eq!(temp_owner(".a.tmp.tmp7"), Some(7));
        assert_eq!(temp_owner("summary.json"), None);
        assert_eq!(temp_owner(".x.tmp"), None);
        assert_eq!(temp_owner(".x.tmp12a"), None);
    }
}
