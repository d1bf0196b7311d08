//! Reading named numeric columns from a CSV text, with errors that name the file, the line
//! and the column.
//!
//! The header line names the columns (any order; extra columns are ignored); lines starting
//! with `#` are comments; cells may be padded with spaces. Required cells must hold a finite
//! number; optional cells may also be empty.

use crate::error::{IoError, Result};
use std::path::Path;

/// The sign a column's values must have.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sign {
    /// > 0.
    Positive,
    /// ≥ 0.
    NonNegative,
    /// Any finite value.
    Any,
}

/// One column to read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Column {
    /// Header name.
    pub name: &'static str,
    /// Sign constraint.
    pub sign: Sign,
    /// Whether an empty cell is allowed (read as `None`).
    pub optional: bool,
}

impl Column {
    /// A required column.
    pub const fn required(name: &'static str, sign: Sign) -> Column {
        Column {
            name,
            sign,
            optional: false,
        }
    }
    /// A column whose cells may be empty.
    pub const fn optional(name: &'static str, sign: Sign) -> Column {
        Column {
            name,
            sign,
            optional: true,
        }
    }
}

/// One data row: the line number (1-based, the header is line 1) and the cells in the
/// order of the columns asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct Row<const N: usize> {
    /// Line in the file.
    pub line: usize,
    /// Cells; `None` only for an empty optional cell.
    pub cells: [Option<f64>; N],
}

/// The reader of the project's input tables: a header line, rows of any length, cells
/// trimmed, `#` lines comments.
pub(crate) fn reader(text: &str) -> csv::Reader<&[u8]> {
    csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes())
}

/// Read the named columns of a CSV text. `path` names the file in errors.
pub fn read_table<const N: usize>(text: &str, path: &Path, columns: [Column; N]) -> Result<Vec<Row<N>>> {
    let data = |line: usize, message: String| IoError::Data {
        path: path.to_path_buf(),
        line,
        message,
    };
    let mut rdr = reader(text);
    // Line numbers from the byte offset (the csv crate's own count skips blank lines); a
    // record's position may fall on blank or comment lines before it, which are skipped.
    let line_at = |byte: u64| {
        let b = text.as_bytes();
        let mut i = (byte as usize).min(b.len());
        loop {
            while i < b.len() && (b[i] == b'\n' || b[i] == b'\r') {
                i += 1;
            }
            if i < b.len() && b[i] == b'#' {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
            } else {
                break;
            }
        }
        1 + b[..i].iter().filter(|&&c| c == b'\n').count()
    };
    let csv_err = |e: csv::Error| {
        let line = e.position().map(|p| line_at(p.byte())).unwrap_or(1);
        data(line, e.to_string())
    };
    let header = rdr.headers().map_err(csv_err)?.clone();
    let header_line = line_at(0);
    let mut index = [0usize; N];
    for (k, c) in columns.iter().enumerate() {
        index[k] = header.iter().position(|h| h == c.name).ok_or_else(|| {
            data(
                header_line,
                format!(
                    "missing column '{}' (the header has: {}; expected: {})",
                    c.name,
                    header.iter().collect::<Vec<_>>().join(", "),
                    columns.iter().map(|c| c.name).collect::<Vec<_>>().join(", ")
                ),
            )
        })?;
    }
    let mut rows = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(csv_err)?;
        let line = rec.position().map(|p| line_at(p.byte())).unwrap_or(0);
        let mut cells = [None; N];
        for (k, c) in columns.iter().enumerate() {
            let col = index[k] + 1;
            let cell = rec.get(index[k]).unwrap_or("");
            if cell.is_empty() {
                if c.optional {
                    continue;
                }
                return Err(data(line, format!("column '{}' (column {col}) is empty", c.name)));
            }
            let v: f64 = cell.parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(|| {
                data(
                    line,
                    format!("column '{}' (column {col}): '{cell}' is not a finite number", c.name),
                )
            })?;
            let bad = match c.sign {
                Sign::Positive if v <= 0.0 => Some("must be > 0"),
                Sign::NonNegative if v < 0.0 => Some("is negative (must be ≥ 0)"),
                _ => None,
            };
            if let Some(why) = bad {
                return Err(data(line, format!("column '{}' (column {col}): {v} {why}", c.name)));
            }
            cells[k] = Some(v);
        }
        rows.push(Row { line, cells });
    }
    if rows.is_empty() {
        return Err(data(header_line, "no data rows after the header".into()));
    }
    Ok(rows)
}
