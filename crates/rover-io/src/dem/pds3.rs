//! PDS3 image DEMs (`.IMG`) with a detached (`.LBL`) or attached label, as LOLA gridded
//! data records ship.
//!
//! Keywords read (PDS3 Standards Reference and Planetary Science Data Dictionary):
//!
//! - top level: `^IMAGE` (`"FILE.IMG"`, `("FILE.IMG", record)`, `record`, or `n <BYTES>`),
//!   `RECORD_BYTES` (needed when the pointer counts records);
//! - `OBJECT = IMAGE`: `LINES`, `LINE_SAMPLES`, `SAMPLE_TYPE` (MSB/LSB signed or unsigned
//!   integers, `PC_REAL`, `IEEE_REAL` and their aliases), `SAMPLE_BITS` (8, 16, 32; 32 or 64
//!   for reals), `SCALING_FACTOR` (default 1), `OFFSET` (default 0), `MISSING_CONSTANT`
//!   (optional, also as PDS based integer `16#FF7FFFFB#`), `BANDS` (must be 1),
//!   `LINE_PREFIX_BYTES`, `LINE_SUFFIX_BYTES` (default 0), `UNIT` (metres, the default, or
//!   kilometres);
//! - `OBJECT = IMAGE_MAP_PROJECTION`: `MAP_SCALE` (`<KM/PIXEL>`, the PDS default unit, or
//!   `<METERS/PIXEL>`), `LINE_PROJECTION_OFFSET`, `SAMPLE_PROJECTION_OFFSET`.
//!
//! Height = (raw · SCALING_FACTOR + OFFSET) · unit (LOLA LDEMs: 0.5 m per count and OFFSET = 1737400 m,
//! so the heights are radii; [`HeightMap::shifted`] refers them to a datum). Pixel centre
//! `(SAMPLE, LINE)`, counted from 1 at the upper-left corner, is at
//! `x = (SAMPLE − SAMPLE_PROJECTION_OFFSET − 1) · MAP_SCALE`,
//! `y = −(LINE − LINE_PROJECTION_OFFSET − 1) · MAP_SCALE` in the projection plane (the
//! convention of the LOLA data set map projection description, DSMAP.CAT, revised
//! 2010-12-15, and of the PDS data dictionary).

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use rover_physics::terrain::HeightMap;

use super::{NorthUp, bad, read_bytes, to_map};
use crate::error::Result;

/// Read a PDS3 DEM from its label (`.lbl`) or its image (`.img`, with a detached label of the
/// same name beside it or an attached label at its start).
pub fn read_pds3(path: &Path) -> Result<HeightMap> {
    let is_label = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("lbl"));
    if is_label {
        let text = crate::error::read_text(path)?;
        let label = Label::parse(&text, path)?;
        return read_with_label(&label, path, None);
    }
    // An image: a detached label beside it, or an attached one.
    for ext in ["lbl", "LBL", "Lbl"] {
        let lbl = path.with_extension(ext);
        if lbl.is_file() {
            let text = crate::error::read_text(&lbl)?;
            let label = Label::parse(&text, &lbl)?;
            return read_with_label(&label, &lbl, Some(path));
        }
    }
    decode_pds3(&read_bytes(path)?, path)
}

/// Decode a PDS3 image with an attached label from its bytes; `path` names it in errors
/// (and a detached image file a pointer names is looked up beside it).
pub fn decode_pds3(bytes: &[u8], path: &Path) -> Result<HeightMap> {
    if !bytes.starts_with(b"PDS_VERSION_ID") {
        return Err(bad(
            path,
            "no detached label (.lbl beside the image) and no attached label (file does not start with PDS_VERSION_ID)",
        ));
    }
    let end = find_label_end(bytes).ok_or_else(|| bad(path, "attached label has no END line"))?;
    let text = String::from_utf8_lossy(&bytes[..end]);
    let label = Label::parse(&text, path)?;
    decode(&label, path, path, bytes)
}

/// End of an attached label: just after the line holding `END` alone.
fn find_label_end(bytes: &[u8]) -> Option<usize> {
    let mut start = 0;
    while start < bytes.len() {
        let stop = bytes[start..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |p| start + p + 1);
        if String::from_utf8_lossy(&bytes[start..stop]).trim() == "END" {
            return Some(stop);
        }
        start = stop;
    }
    None
}

/// Keywords of a label: top-level ones by name, those inside an object as `OBJECT.NAME`
/// (innermost object).
struct Label {
    values: HashMap<String, String>,
}

impl Label {
    fn parse(text: &str, path: &Path) -> Result<Self> {
        let mut values = HashMap::new();
        let mut stack: Vec<String> = Vec::new();
        let mut lines = text.lines().enumerate();
        while let Some((k, raw)) = lines.next() {
            let line = strip_comment(raw);
            let line = line.trim();
            if line.is_empty() {
                continue;
            }
            if line == "END" {
                break;
            }
            let Some((key, value)) = line.split_once('=') else {
                return Err(bad(path, format!("label line {}: `{line}` is not KEY = VALUE", k + 1)));
            };
            let key = key.trim().to_ascii_uppercase();
            let mut value = value.trim().to_string();
            // Values continued over several lines: quoted text and lists.
            let open = |v: &str| {
                (v.starts_with('"') && (v.len() == 1 || !v[1..].contains('"')))
                    || (v.starts_with('(') && !v.contains(')'))
                    || (v.starts_with('{') && !v.contains('}'))
            };
            while open(&value) {
                let Some((_, more)) = lines.next() else {
                    return Err(bad(path, format!("label: value of `{key}` is not closed")));
                };
                value.push(' ');
                value.push_str(strip_comment(more).trim());
            }
            match key.as_str() {
                "OBJECT" => stack.push(value.to_ascii_uppercase()),
                "END_OBJECT" => {
                    stack.pop();
                }
                _ => {
                    let full = match stack.last() {
                        Some(obj) => format!("{obj}.{key}"),
                        None => key,
                    };
                    values.entry(full).or_insert(value);
                }
            }
        }
        Ok(Self { values })
    }

    fn get(&self, key: &str) -> Option<&str> {
        self.values.get(key).map(String::as_str)
    }
}

fn strip_comment(line: &str) -> &str {
    match line.find("/*") {
        Some(p) => &line[..p],
        None => line,
    }
}

/// A value without quotes and with its unit split off: `0.0592 <KM/PIXEL>` → ("0.0592",
/// Some("KM/PIXEL")).
fn split_unit(v: &str) -> (&str, Option<&str>) {
    match v.find('<') {
        Some(p) => (v[..p].trim(), Some(v[p + 1..].trim_end_matches('>').trim())),
        None => (v.trim(), None),
    }
}

/// A number, also in PDS based-integer notation `radix#digits#`.
fn number(v: &str) -> Option<f64> {
    let v = v.trim().trim_matches('"');
    if v.contains('#') {
        return based_bits(v).map(|n| n as f64);
    }
    v.parse().ok()
}

/// A based integer's raw bits (for `MISSING_CONSTANT = 16#FF7FFFFB#` of real images). The
/// PDS3 standard allows radixes 2 to 16; anything outside 2–36 (what `from_str_radix`
/// accepts) is not a based integer.
fn based_bits(v: &str) -> Option<u64> {
    let (radix, rest) = v.trim().split_once('#')?;
    let radix: u32 = radix.trim().parse().ok()?;
    if !(2..=36).contains(&radix) {
        return None;
    }
    u64::from_str_radix(rest.trim_end_matches('#'), radix).ok()
}

fn required<'a>(label: &'a Label, key: &str, path: &Path) -> Result<&'a str> {
    label
        .get(key)
        .ok_or_else(|| bad(path, format!("label has no {}", key.replace('.', " object keyword "))))
}

fn num(label: &Label, key: &str, path: &Path) -> Result<f64> {
    let v = required(label, key, path)?;
    let (n, _) = split_unit(v);
    number(n)
        .filter(|x| x.is_finite())
        .ok_or_else(|| bad(path, format!("{key} = `{v}` is not a number")))
}

fn num_or(label: &Label, key: &str, default: f64, path: &Path) -> Result<f64> {
    if label.get(key).is_some() {
        num(label, key, path)
    } else {
        Ok(default)
    }
}

fn count(label: &Label, key: &str, default: Option<usize>, path: &Path) -> Result<usize> {
    if label.get(key).is_none()
        && let Some(d) = default
    {
        return Ok(d);
    }
    let v = num(label, key, path)?;
    if v.fract() != 0.0 || !(0.0..=1e9).contains(&v) {
        return Err(bad(path, format!("{key} = {v} must be a whole number in [0, 1e9]")));
    }
    Ok(v as usize)
}

/// Where the image data start: `(file, byte offset)`.
fn pointer(label: &Label, label_path: &Path, image: Option<&Path>) -> Result<(Option<PathBuf>, u64)> {
    let v = required(label, "^IMAGE", label_path)?;
    let record_bytes = || -> Result<u64> { Ok(count(label, "RECORD_BYTES", None, label_path)? as u64) };
    let offset = |spec: &str| -> Result<u64> {
        let (n, unit) = split_unit(spec);
        let n = number(n)
            .filter(|x| *x >= 1.0 && x.fract() == 0.0)
            .ok_or_else(|| bad(label_path, format!("^IMAGE offset `{spec}` must be a whole number ≥ 1")))?
            as u64;
        match unit {
            Some(u) if u.eq_ignore_ascii_case("BYTES") => Ok(n - 1),
            _ => (n - 1).checked_mul(record_bytes()?).ok_or_else(|| {
                bad(
                    label_path,
                    format!("^IMAGE offset `{spec}` records × RECORD_BYTES overflows a file offset"),
                )
            }),
        }
    };
    let dir = label_path.parent().unwrap_or(Path::new(""));
    let file = |name: &str| -> Result<PathBuf> {
        if let Some(img) = image {
            return Ok(img.to_path_buf());
        }
        // A pointer names a file in the label's folder: no folder, no `..`, no absolute path.
        let plain = !name.is_empty()
            && name != "."
            && name != ".."
            && !name.contains(['/', '\\', '\0'])
            && !(name.len() >= 2 && name.as_bytes()[1] == b':');
        if !plain {
            return Err(bad(
                label_path,
                format!(
                    "^IMAGE names `{}`: a pointer must name a file in the label's folder",
                    crate::error::sanitize(name, crate::error::MAX_ECHOED_CHARS)
                ),
            ));
        }
        // PDS file names are upper case; a copy may have been lower-cased.
        let candidates = [name.to_string(), name.to_ascii_lowercase(), name.to_ascii_uppercase()];
        Ok(candidates
            .iter()
            .map(|n| dir.join(n))
            .find(|p| p.is_file())
            .unwrap_or_else(|| dir.join(name)))
    };
    let v = v.trim();
    if let Some(inner) = v.strip_prefix('(').and_then(|s| s.strip_suffix(')')) {
        let (name, off) = inner
            .split_once(',')
            .ok_or_else(|| bad(label_path, format!("^IMAGE = `{v}` is not (\"FILE\", offset)")))?;
        Ok((Some(file(name.trim().trim_matches('"'))?), offset(off.trim())?))
    } else if v.starts_with('"') {
        Ok((Some(file(v.trim_matches('"'))?), 0))
    } else {
        Ok((None, offset(v)?))
    }
}

fn read_with_label(label: &Label, label_path: &Path, image: Option<&Path>) -> Result<HeightMap> {
    let (file, _) = pointer(label, label_path, image)?;
    // The map's memory, before the image is read.
    let lines = count(label, "IMAGE.LINES", None, label_path)?;
    let samples = count(label, "IMAGE.LINE_SAMPLES", None, label_path)?;
    super::check_cells(label_path, samples, lines)?;
    match file {
        Some(f) => {
            let bytes = read_bytes(&f)?;
            decode(label, label_path, &f, &bytes)
        }
        None => {
            // Attached label read through its .lbl name: the data are in the label file.
            let bytes = read_bytes(label_path)?;
            decode(label, label_path, label_path, &bytes)
        }
    }
}

/// Sample decoding: byte order, kind, width.
#[derive(Clone, Copy)]
enum Kind {
    Signed,
    Unsigned,
    Real,
}

fn sample_type(t: &str) -> Option<(Kind, bool)> {
    let t = t.trim().trim_matches('"').to_ascii_uppercase();
    // (kind, big endian)
    Some(match t.as_str() {
        "MSB_INTEGER" | "INTEGER" | "SUN_INTEGER" | "MAC_INTEGER" => (Kind::Signed, true),
        "LSB_INTEGER" | "PC_INTEGER" | "VAX_INTEGER" => (Kind::Signed, false),
        "MSB_UNSIGNED_INTEGER" | "UNSIGNED_INTEGER" | "SUN_UNSIGNED_INTEGER" | "MAC_UNSIGNED_INTEGER" => {
            (Kind::Unsigned, true)
        }
        "LSB_UNSIGNED_INTEGER" | "PC_UNSIGNED_INTEGER" | "VAX_UNSIGNED_INTEGER" => (Kind::Unsigned, false),
        "IEEE_REAL" | "REAL" | "FLOAT" | "SUN_REAL" | "MAC_REAL" => (Kind::Real, true),
        "PC_REAL" => (Kind::Real, false),
        _ => return None,
    })
}

/// Raw sample value and its bit pattern (for comparing with a based-integer missing constant).
fn raw(bytes: &[u8], kind: Kind, big: bool) -> (f64, u64) {
    let mut buf = [0u8; 8];
    let n = bytes.len();
    if big {
        buf[8 - n..].copy_from_slice(bytes);
    } else {
        for (k, b) in bytes.iter().enumerate() {
            buf[7 - k] = *b;
        }
    }
    let bits = u64::from_be_bytes(buf);
    let value = match (kind, n) {
        (Kind::Unsigned, _) => bits as f64,
        (Kind::Signed, 1) => f64::from(bits as u8 as i8),
        (Kind::Signed, 2) => f64::from(bits as u16 as i16),
        (Kind::Signed, _) => f64::from(bits as u32 as i32),
        (Kind::Real, 4) => f64::from(f32::from_bits(bits as u32)),
        (Kind::Real, _) => f64::from_bits(bits),
    };
    (value, bits)
}

fn decode(label: &Label, label_path: &Path, data_path: &Path, bytes: &[u8]) -> Result<HeightMap> {
    let lp = label_path;
    let (_, start) = pointer(label, lp, Some(data_path))?;
    let lines = count(label, "IMAGE.LINES", None, lp)?;
    let samples = count(label, "IMAGE.LINE_SAMPLES", None, lp)?;
    super::check_cells(lp, samples, lines)?;
    if lines < 2 || samples < 2 {
        return Err(bad(
            lp,
            format!("image of {lines} × {samples} pixels: a height map needs at least 2 × 2"),
        ));
    }
    let bands = count(label, "IMAGE.BANDS", Some(1), lp)?;
    if bands != 1 {
        return Err(bad(lp, format!("IMAGE BANDS = {bands}: a DEM has one band")));
    }
    let st = required(label, "IMAGE.SAMPLE_TYPE", lp)?;
    let (kind, big) = sample_type(st).ok_or_else(|| bad(lp, format!("IMAGE SAMPLE_TYPE = {st} is not supported")))?;
    let bits = count(label, "IMAGE.SAMPLE_BITS", None, lp)?;
    let width_ok = match kind {
        Kind::Real => bits == 32 || bits == 64,
        _ => bits == 8 || bits == 16 || bits == 32,
    };
    if !width_ok {
        return Err(bad(
            lp,
            format!("IMAGE SAMPLE_BITS = {bits} does not fit SAMPLE_TYPE = {st}"),
        ));
    }
    let sb = bits / 8;
    let prefix = count(label, "IMAGE.LINE_PREFIX_BYTES", Some(0), lp)?;
    let suffix = count(label, "IMAGE.LINE_SUFFIX_BYTES", Some(0), lp)?;
    let factor = num_or(label, "IMAGE.SCALING_FACTOR", 1.0, lp)?;
    let offset = num_or(label, "IMAGE.OFFSET", 0.0, lp)?;
    // LOLA's polar float DEMs give kilometres (UNIT = KILOMETER, OFFSET = 1737.4).
    let unit_m = match label
        .get("IMAGE.UNIT")
        .map(|u| u.trim_matches('"').to_ascii_uppercase())
    {
        None => 1.0,
        Some(u) => match u.as_str() {
            "METER" | "METERS" | "M" | "METRE" | "METRES" => 1.0,
            "KILOMETER" | "KILOMETERS" | "KM" | "KILOMETRE" | "KILOMETRES" => 1000.0,
            _ => {
                return Err(bad(
                    lp,
                    format!("IMAGE UNIT = {u}: heights must be in metres or kilometres"),
                ));
            }
        },
    };
    let missing = label.get("IMAGE.MISSING_CONSTANT").map(|v| (based_bits(v), number(v)));

    let (scale_text, unit) = split_unit(required(label, "IMAGE_MAP_PROJECTION.MAP_SCALE", lp)?);
    let scale = number(scale_text).ok_or_else(|| {
        bad(
            lp,
            format!("IMAGE_MAP_PROJECTION MAP_SCALE = `{scale_text}` is not a number"),
        )
    })?;
    let to_m = match unit.map(str::to_ascii_uppercase).as_deref() {
        None | Some("KM/PIXEL" | "KM/PIX" | "KILOMETERS/PIXEL") => 1000.0,
        Some("METERS/PIXEL" | "M/PIXEL" | "METERS/PIX" | "M/PIX" | "METRES/PIXEL") => 1.0,
        Some(other) => {
            return Err(bad(
                lp,
                format!("MAP_SCALE unit <{other}> is not KM/PIXEL or METERS/PIXEL"),
            ));
        }
    };
    let scale_m = scale * to_m;
    let line_off = num(label, "IMAGE_MAP_PROJECTION.LINE_PROJECTION_OFFSET", lp)?;
    let sample_off = num(label, "IMAGE_MAP_PROJECTION.SAMPLE_PROJECTION_OFFSET", lp)?;

    let row_bytes = prefix + samples * sb + suffix;
    let need = (start as u128) + (lines as u128) * (row_bytes as u128);
    if need > bytes.len() as u128 {
        return Err(bad(
            data_path,
            format!(
                "truncated: the label asks for {lines} lines × {row_bytes} bytes from byte {start} \
                 ({need} bytes), the file has {}",
                bytes.len()
            ),
        ));
    }
    let start = start as usize;
    let mut values = Vec::with_capacity(lines * samples);
    for r in 0..lines {
        let row = &bytes[start + r * row_bytes + prefix..start + r * row_bytes + prefix + samples * sb];
        for s in row.chunks_exact(sb) {
            let (v, b) = raw(s, kind, big);
            let is_missing = match missing {
                // A based integer gives the sample's bit pattern (LOLA: 16#FF7FFFFB# for reals).
                Some((Some(mb), _)) => b == mb,
                Some((None, Some(mv))) => v == mv,
                _ => false,
            };
            values.push(if is_missing {
                f64::NAN
            } else {
                (v * factor + offset) * unit_m
            });
        }
    }
    let g = NorthUp {
        ncols: samples,
        nrows: lines,
        // Column c = SAMPLE − 1, row r = LINE − 1.
        x_west_m: -sample_off * scale_m,
        y_south_m: (line_off - (lines as f64 - 1.0)) * scale_m,
        dx_m: scale_m,
        dy_m: scale_m,
    };
    to_map(data_path, g, values, |v| v.is_nan())
}
