//! ESRI ASCII grid (Arc/Info ASCII grid, `.asc`).
//!
//! A header of `key value` lines, then the values row by row from the north:
//!
//! ```text
//! ncols         4
//! nrows         3
//! xllcorner     500000.0      (or xllcenter)
//! yllcorner     4300000.0     (or yllcenter)
//! cellsize      2.0           (or dx and dy, as GDAL writes for non-square cells)
//! NODATA_value  -9999         (optional)
//! 10.0 10.5 11.0 11.5
//! ...
//! ```
//!
//! `xllcorner`/`yllcorner` give the outer corner of the south-west pixel, so its centre is
//! half a cell further in; `xllcenter`/`yllcenter` give the centre itself.

use std::path::Path;

use rover_physics::terrain::HeightMap;

use super::{NorthUp, bad, to_map};
use crate::error::{IoError, Result, read_text};

/// The text of `map` as an ESRI ASCII grid: centre-registered (`xllcenter`, `yllcenter`),
/// `cellsize` for square cells or `dx`/`dy` otherwise, rows from the north, heights in
/// shortest round-trip decimal form (reading the text back gives the same bits).
pub fn format_esri_ascii(map: &HeightMap) -> String {
    use std::fmt::Write;
    let g = map.grid();
    let mut s = String::new();
    let _ = writeln!(s, "ncols {}\nnrows {}", g.nx(), g.ny());
    let _ = writeln!(s, "xllcenter {}\nyllcenter {}", g.x0_m(), g.y0_m());
    if g.dx_m() == g.dy_m() {
        let _ = writeln!(s, "cellsize {}", g.dx_m());
    } else {
        let _ = writeln!(s, "dx {}\ndy {}", g.dx_m(), g.dy_m());
    }
    for row in map.heights_m().chunks_exact(g.nx()).rev() {
        let line: Vec<String> = row.iter().map(f64::to_string).collect();
        s.push_str(&line.join(" "));
        s.push('\n');
    }
    s
}

/// Write `map` to `path` as an ESRI ASCII grid (see [`format_esri_ascii`]), atomically.
pub fn write_esri_ascii(map: &HeightMap, path: &Path) -> Result<()> {
    crate::error::write_file(path, format_esri_ascii(map).as_bytes())
}

/// Read an ESRI ASCII grid file.
pub fn read_esri_ascii(path: &Path) -> Result<HeightMap> {
    parse_esri_ascii(&read_text(path)?, path)
}

fn data_error(path: &Path, line: usize, message: String) -> IoError {
    IoError::Data {
        path: path.to_path_buf(),
        line,
        message,
    }
}

/// Parse the text of an ESRI ASCII grid; `path` names it in errors.
pub fn parse_esri_ascii(text: &str, path: &Path) -> Result<HeightMap> {
    let mut header: Vec<(String, f64, usize)> = Vec::new();
    let mut lines = text.lines().enumerate().peekable();
    // Header: lines whose first token starts with a letter.
    while let Some((k, line)) = lines.peek() {
        let mut it = line.split_whitespace();
        let Some(key) = it.next() else {
            lines.next();
            continue;
        };
        if !key.starts_with(|c: char| c.is_ascii_alphabetic()) {
            break;
        }
        let line_no = k + 1;
        let value = it
            .next()
            .ok_or_else(|| data_error(path, line_no, format!("header `{key}` has no value")))?;
        let v: f64 = value
            .parse()
            .map_err(|_| data_error(path, line_no, format!("header `{key}` = `{value}` is not a number")))?;
        if let Some(extra) = it.next() {
            return Err(data_error(
                path,
                line_no,
                format!("header `{key}` has an extra token `{extra}`"),
            ));
        }
        header.push((key.to_ascii_lowercase(), v, line_no));
        lines.next();
    }
    let get = |key: &str| header.iter().find(|(k, _, _)| k == key).map(|(_, v, l)| (*v, *l));
    for (k, _, l) in &header {
        const KNOWN: [&str; 10] = [
            "ncols",
            "nrows",
            "xllcorner",
            "yllcorner",
            "xllcenter",
            "yllcenter",
            "cellsize",
            "dx",
            "dy",
            "nodata_value",
        ];
        if !KNOWN.contains(&k.as_str()) {
            return Err(data_error(path, *l, format!("unknown header `{k}`")));
        }
        if header.iter().filter(|(o, _, _)| o == k).count() > 1 {
            return Err(data_error(path, *l, format!("header `{k}` given twice")));
        }
    }
    let count = |key: &str| -> Result<usize> {
        let (v, l) = get(key).ok_or_else(|| bad(path, format!("header `{key}` is missing")))?;
        if v.fract() != 0.0 || !(1.0..=1e8).contains(&v) {
            return Err(data_error(
                path,
                l,
                format!("`{key}` = {v} must be a whole number in [1, 1e8]"),
            ));
        }
        Ok(v as usize)
    };
    let (ncols, nrows) = (count("ncols")?, count("nrows")?);
    super::check_cells(path, ncols, nrows)?;
    let (dx, dy) = match (get("cellsize"), get("dx"), get("dy")) {
        (Some((c, _)), None, None) => (c, c),
        (None, Some((dx, _)), Some((dy, _))) => (dx, dy),
        _ => return Err(bad(path, "give either `cellsize` or both `dx` and `dy`")),
    };
    let origin = |corner: &str, center: &str, d: f64| -> Result<f64> {
        match (get(corner), get(center)) {
            (Some((c, _)), None) => Ok(c + 0.5 * d),
            (None, Some((c, _))) => Ok(c),
            (Some(_), Some(_)) => Err(bad(path, format!("give `{corner}` or `{center}`, not both"))),
            (None, None) => Err(bad(path, format!("header `{corner}` (or `{center}`) is missing"))),
        }
    };
    let x_west = origin("xllcorner", "xllcenter", dx)?;
    let y_south = origin("yllcorner", "yllcenter", dy)?;
    let nodata = get("nodata_value").map(|(v, _)| v);

    let n = ncols * nrows;
    // The header's size is not trusted for the allocation: the values themselves must be there.
    let mut values = Vec::with_capacity(n.min(1 << 20));
    let mut last_line = header.last().map_or(0, |h| h.2);
    for (k, line) in lines {
        for tok in line.split_whitespace() {
            if values.len() == n {
                return Err(data_error(
                    path,
                    k + 1,
                    format!("more than {nrows} × {ncols} = {n} values"),
                ));
            }
            let v: f64 = tok
                .parse()
                .map_err(|_| data_error(path, k + 1, format!("value `{tok}` is not a number")))?;
            values.push(v);
        }
        last_line = k + 1;
    }
    if values.len() < n {
        return Err(data_error(
            path,
            last_line,
            format!("truncated: {} of {nrows} × {ncols} = {n} values", values.len()),
        ));
    }
    let g = NorthUp {
        ncols,
        nrows,
        x_west_m: x_west,
        y_south_m: y_south,
        dx_m: dx,
        dy_m: dy,
    };
    to_map(path, g, values, |v| nodata == Some(v))
}
