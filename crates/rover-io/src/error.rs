//! The one error type of the I/O crate.

use std::path::PathBuf;

/// Errors reading or writing files.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The file could not be read or written.
    #[error("{path}: {source}")]
    File {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The file is not valid TOML for its schema: unknown key, wrong type, missing field.
    /// The message from the parser names the key, the line and the column.
    #[error("{path}: {message}")]
    Parse {
        /// The file (or `<embedded>` for built-in files).
        path: PathBuf,
        /// Parser message with line and column.
        message: String,
    },
    /// The file parsed, but a value is out of range or inconsistent.
    #[error("{path}: {source}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What the model rejected.
        source: rover_physics::PhysicsError,
    },
    /// The file parsed, but the value of a key is out of range or inconsistent.
    #[error("{path}: line {line}: {key}: {source}")]
    InvalidAt {
        /// The file.
        path: PathBuf,
        /// 1-based line of the key.
        line: usize,
        /// The key, with its table (`wheel.radius_m`).
        key: String,
        /// What the model rejected.
        source: rover_physics::PhysicsError,
    },
    /// A table file (CSV) has a bad cell, a missing column or too few rows.
    #[error("{path}: line {line}: {message}")]
    Data {
        /// The file.
        path: PathBuf,
        /// 1-based line number (the header is line 1).
        line: usize,
        /// What is wrong, naming the column.
        message: String,
    },
    /// A file value is out of range or inconsistent, located by its key and line.
    #[error("{path}: {}{key}: {message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
    Value {
        /// The file.
        path: PathBuf,
        /// 1-based line of the key, when the file writes it.
        line: Option<usize>,
        /// The key, with its table (`platform.mass_kg`, `states[1].slope_deg`).
        key: String,
        /// What is wrong, with the value and the valid range.
        message: String,
    },
    /// A soil named neither a preset nor an existing file.
    #[error("soil '{name}' is neither a preset ({}) nor an existing file", rover_physics::soil::PRESET_NAMES.join(", "))]
    UnknownSoil {
        /// The name or path given.
        name: String,
    },
    /// Rendering a plot failed.
    #[error("plot {path}: {message}")]
    Plot {
        /// The output file.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

/// Result alias of the I/O crate.
pub type Result<T> = std::result::Result<T, IoError>;

/// Read a whole text file (a regular file of at most
/// [`MAX_TEXT_FILE_BYTES`](rover_physics::limits::MAX_TEXT_FILE_BYTES), [`crate::input`]),
/// naming it in the error.
pub fn read_text(path: &std::path::Path) -> Result<String> {
    crate::input::read_text(path, rover_physics::limits::MAX_TEXT_FILE_BYTES)
}

/// Write a file atomically, naming it in the error.
pub fn write_file(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    crate::atomic::write_atomic(path, bytes).map_err(|source| IoError::File {
        path: path.to_path_buf(),
        source,
    })
}

/// Parse TOML text into `T`, turning the parser's message (which names the key, line and
/// column) into an [`IoError::Parse`].
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, path: &std::path::Path) -> Result<T> {
    toml::from_str(text).map_err(|e| IoError::Parse {
        path: path.to_path_buf(),
        message: e.to_string().trim_end().replace('\n', " ").replace("  ", " "),
    })
}

/// Longest run of non-blank characters an error line echoes (a CSV cell, a header, a label
/// value); longer ones are cut with an ellipsis.
pub const MAX_ECHOED_CHARS: usize = 80;

/// Longest error line \[characters\].
pub const MAX_LINE_CHARS: usize = 2000;

/// Untrusted text made fit for a one-line message: control characters escaped (`\n`,
/// `\r`, `\t`, `\u{1b}`), cut at `max_chars` with an ellipsis.
pub fn sanitize(text: &str, max_chars: usize) -> String {
    let mut out = String::new();
    for (n, c) in text.chars().enumerate() {
        if n >= max_chars {
            out.push('…');
            break;
        }
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => out.push_str(&format!("\\u{{{:x}}}", c as u32)),
            c => out.push(c),
        }
    }
    out
}

/// An error message made one readable line: control characters escaped, every run of
/// non-blank characters longer than [`MAX_ECHOED_CHARS`] cut with an ellipsis, a long
/// number (`1e300` written out in 301 digits) put in short scientific notation, and the
/// whole cut at [`MAX_LINE_CHARS`].
pub fn sanitize_line(line: &str) -> String {
    let escaped = sanitize(line, usize::MAX);
    let mut out = String::with_capacity(escaped.len().min(MAX_LINE_CHARS + 4));
    for (i, word) in escaped.split(' ').enumerate() {
        if i > 0 {
            out.push(' ');
        }
        let n = word.chars().count();
        if n > 24 {
            // A number written out in full: trailing punctuation kept.
            let core = word.trim_end_matches([',', ';', ':', ')', ']', '.']);
            if let Ok(v) = core.parse::<f64>() {
                out.push_str(&rover_physics::error::short_num(v));
                out.push_str(&word[core.len()..]);
                continue;
            }
        }
        if n > MAX_ECHOED_CHARS {
            out.extend(word.chars().take(MAX_ECHOED_CHARS));
            out.push('…');
        } else {
            out.push_str(word);
        }
    }
    if out.chars().count() > MAX_LINE_CHARS {
        out = out.chars().take(MAX_LINE_CHARS).collect();
        out.push('…');
    }
    out
}

#[cfg(test)]
mod sanitize_tests {
    use super::*;

    /// Issue G: a CSV cell or header with a newline, or a PDS3 label with a carriage
    /// return, made a multi-line or garbled error; a value like 1e300 printed as 301 digits.
    #[test]
    fn regression_g_error_text_is_one_clean_line() {
        let cell = "bad\ncell\rwith\u{1b}[31m escapes";
        let s = sanitize_line(&format!("data.csv: line 2: column `{cell}` is not a number"));
        assert!(!s.chars().any(char::is_control), "{s}");
        assert!(s.contains("bad\\ncell\\rwith\\u{1b}[31m"), "{s}");
        let long = "x".repeat(5000);
        let s = sanitize_line(&format!("header `{long}` is unknown"));
        assert!(s.chars().count() < 200 && s.contains('…'), "{s}");
        let digits = format!("{}", 1e300);
        let s = sanitize_line(&format!("mass_kg = {digits}, out of range"));
        assert_eq!(s, "mass_kg = 1e300, out of range");
        assert_eq!(sanitize("a\tb", 2), "a\\t…");
        let paragraph = "word ".repeat(1000);
        assert!(sanitize_line(&paragraph).chars().count() <= MAX_LINE_CHARS + 1);
    }
}
