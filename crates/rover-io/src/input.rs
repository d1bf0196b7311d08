//! The one reader of input files: every file the tool reads (study, soil, wheel, rover and
//! scenario files, CSV data, DEMs, checkpoints, manifests) goes through [`read_bytes`], which
//! reads a regular file and stops at a byte limit.
//!
//! - A FIFO, a device (`/dev/zero`), a socket or a directory is refused before it is read: a
//!   FIFO is opened without blocking (`O_NONBLOCK`) and the file type is checked on the open
//!   file, so a writer that never comes, or a file that never ends, cannot hang the run.
//! - A file larger than its limit (`rover_physics::limits::MAX_TEXT_FILE_BYTES`,
//!   `MAX_DEM_FILE_BYTES`) is refused with its size and the limit; the read stops one byte
//!   past the limit whatever the file claims, so a file that grows while it is read is bounded
//!   too.

use std::io::Read;
use std::path::Path;

use crate::error::{IoError, Result};

/// `O_NONBLOCK` on Linux (every architecture but Alpha, SPARC and PA-RISC, which the tool
/// does not target): opening a FIFO without a writer returns at once.
#[cfg(target_os = "linux")]
const O_NONBLOCK: i32 = 0o4000;

fn refuse(path: &Path, message: String) -> IoError {
    IoError::Parse {
        path: path.to_path_buf(),
        message,
    }
}

/// What a file that is not a regular file is, for the message.
fn kind(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a regular file"
    }
}

/// Refuse what is not a regular file, naming what it is.
fn regular(path: &Path, meta: &std::fs::Metadata) -> Result<()> {
    if meta.is_file() {
        return Ok(());
    }
    Err(refuse(
        path,
        format!(
            "is {}, not a regular file: give the path of a file",
            kind(meta.file_type())
        ),
    ))
}

/// Read the whole of `path`, a regular file of at most `limit` bytes.
pub fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let io = |source| IoError::File {
        path: path.to_path_buf(),
        source,
    };
    // The type first (following links: an input may be a link to a data set), so that a
    // FIFO is never opened at all where the platform cannot open it without blocking.
    let meta = std::fs::metadata(path).map_err(io)?;
    regular(path, &meta)?;
    let mut opts = std::fs::OpenOptions::new();
    opts.read(true);
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::fs::OpenOptionsExt;
        opts.custom_flags(O_NONBLOCK);
    }
    let f = opts.open(path).map_err(io)?;
    // Again on the open file: the path may have been replaced in between.
    let meta = f.metadata().map_err(io)?;
    regular(path, &meta)?;
    let too_large = |size: u64| {
        refuse(
            path,
            format!(
                "is {} bytes, over the limit of {limit} bytes for this kind of input (docs/limits.md)",
                rover_physics::error::short_num(size as f64)
            ),
        )
    };
    if meta.len() > limit {
        return Err(too_large(meta.len()));
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    f.take(limit.saturating_add(1)).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

/// Read `path` as UTF-8 text, a regular file of at most `limit` bytes.
pub fn read_text(path: &Path, limit: u64) -> Result<String> {
    let bytes = read_bytes(path, limit)?;
    String::from_utf8(bytes).map_err(|_| IoError::File {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, "stream did not contain valid UTF-8"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("rover-io-input-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn reads_a_regular_file_within_its_limit_and_refuses_a_larger_one() {
        let d = dir("limit");
        let f = d.join("a.toml");
        std::fs::write(&f, b"0123456789").unwrap();
        assert_eq!(read_text(&f, 10).unwrap(), "0123456789");
        let e = read_text(&f, 9).unwrap_err().to_string();
        assert!(e.contains("over the limit of 9 bytes") && !e.contains('\n'), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// A FIFO blocked forever and `/dev/zero` filled the memory; both are refused at once.
    #[cfg(unix)]
    #[test]
    fn regression_4_a_fifo_a_device_or_a_directory_is_refused_without_reading() {
        let d = dir("kinds");
        let fifo = d.join("data.csv");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let e = read_text(&fifo, 1 << 20).unwrap_err().to_string();
            assert!(e.contains("is a FIFO, not a regular file"), "{e}");
        }
        let e = read_bytes(Path::new("/dev/zero"), 1 << 30).unwrap_err().to_string();
        assert!(e.contains("is a device, not a regular file"), "{e}");
        let e = read_bytes(&d, 1 << 30).unwrap_err().to_string();
        assert!(e.contains("is a directory"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
