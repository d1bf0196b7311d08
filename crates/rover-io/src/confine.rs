//! Every write and every removal of a run stays inside its output directory.
//!
//! A locked output directory ([`crate::run::RunDir`]) is registered here while its lock is
//! held. Every path the output layer writes, creates or removes below a registered directory
//! is checked component by component with `symlink_metadata` ([`check`]): a symbolic link
//! anywhere below the directory (a `plots` replaced by a link to another folder, a
//! `link/a.txt` listed in a tampered manifest) is refused with one line, so nothing is
//! written through it, listed in a manifest or removed through it. The output directory
//! itself may be a link: the user named it.
//!
//! Paths outside every registered directory (a `--csv` file anywhere) are not checked here:
//! the user named them.
//!
//! The module also counts the file operations of the output layer, so that a test can stop
//! the process after the Nth one (the environment variable `ROVER_MDO_ABORT_AFTER_FILE_OPS`,
//! read once; [`file_op`]) and check that a run killed at any write leaves a whole run.

use std::path::{Component, Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// Output directories locked by this process.
static ROOTS: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Register a locked output directory.
pub(crate) fn register(dir: &Path) {
    ROOTS.lock().unwrap_or_else(|e| e.into_inner()).push(dir.to_path_buf());
}

/// Forget an output directory whose lock is released.
pub(crate) fn unregister(dir: &Path) {
    let mut v = ROOTS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(i) = v.iter().position(|p| p == dir) {
        v.swap_remove(i);
    }
}

fn refused(message: String) -> std::io::Error {
    std::io::Error::new(std::io::ErrorKind::InvalidInput, message)
}

/// Check `path` against the registered output directories: below one of them, it must be a
/// plain relative path (no `..`) none of whose existing components is a symbolic link.
/// Paths outside every registered directory pass.
pub fn check(path: &Path) -> std::io::Result<()> {
    let roots = ROOTS.lock().unwrap_or_else(|e| e.into_inner()).clone();
    for root in roots.iter().filter(|r| path.starts_with(r)) {
        let rel = path.strip_prefix(root).unwrap_or(path);
        check_below(root, rel)?;
    }
    Ok(())
}

/// Check that `root/rel` is a plain path inside `root` without a symbolic link among its
/// existing components.
pub fn check_below(root: &Path, rel: &Path) -> std::io::Result<()> {
    let mut p = root.to_path_buf();
    for c in rel.components() {
        let Component::Normal(name) = c else {
            return Err(refused(format!(
                "{} leaves the output directory {}: outputs stay inside it",
                root.join(rel).display(),
                root.display()
            )));
        };
        p.push(name);
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                return Err(refused(format!(
                    "{} is a symbolic link: outputs are never written or removed through a link \
                     (they stay inside {}); remove the link or choose another --out",
                    p.display(),
                    root.display()
                )));
            }
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// `dir` and its missing parents created, each checked first ([`check`]).
pub fn create_dir_all(dir: &Path) -> std::io::Result<()> {
    check(dir)?;
    if std::fs::symlink_metadata(dir).is_ok_and(|m| m.is_dir()) {
        return Ok(());
    }
    std::fs::create_dir_all(dir)?;
    file_op();
    Ok(())
}

/// The file operations done so far (writes, renames, removals of the output layer).
static OPS: AtomicU64 = AtomicU64::new(0);

/// Count one file operation; abort the process (as a SIGKILL would stop it, with no clean-up)
/// once `ROVER_MDO_ABORT_AFTER_FILE_OPS` of them are done, when that variable is set.
pub fn file_op() {
    static LIMIT: std::sync::OnceLock<Option<u64>> = std::sync::OnceLock::new();
    let limit = *LIMIT.get_or_init(|| {
        std::env::var("ROVER_MDO_ABORT_AFTER_FILE_OPS")
            .ok()
            .and_then(|v| v.parse().ok())
    });
    let n = OPS.fetch_add(1, Ordering::SeqCst) + 1;
    if limit == Some(n) {
        std::process::abort();
    }
}

/// The file operations counted so far.
pub fn file_ops() -> u64 {
    OPS.load(Ordering::SeqCst)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[cfg(unix)]
    #[test]
    fn a_link_below_a_registered_directory_is_refused_and_paths_elsewhere_pass() {
        let base = std::env::temp_dir().join(format!("rover-io-confine-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        let (out, victim) = (base.join("out"), base.join("victim"));
        std::fs::create_dir_all(&out).unwrap();
        std::fs::create_dir_all(&victim).unwrap();
        std::os::unix::fs::symlink(&victim, out.join("plots")).unwrap();
        register(&out);
        let e = check(&out.join("plots/a.svg")).unwrap_err().to_string();
        assert!(e.contains("is a symbolic link") && !e.contains('\n'), "{e}");
        assert!(check(&out.join("new/a.csv")).is_ok());
        assert!(check(&out.join("../x")).is_err());
        assert!(check(&victim.join("a.svg")).is_ok(), "outside every output directory");
        unregister(&out);
        assert!(check(&out.join("plots/a.svg")).is_ok());
        std::fs::remove_dir_all(&base).unwrap();
    }
}
