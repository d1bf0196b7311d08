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

/// Write `bytes` to `path` atomically: a reader sees either the old file or the whole new
/// one, never a half-written file. Parent directories are created. On any error (a full
/// disk, say) the temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir)?;
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "path has no file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    register_temp(&tmp)?;
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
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
        assert!(IN_FLIGHT.lock().unwrap().is_empty());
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
