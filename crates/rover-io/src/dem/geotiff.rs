//! GeoTIFF elevation rasters (single band; float32, float64 or integer samples).
//!
//! Georeferencing from the GeoTIFF tags (GeoTIFF 1.0 specification, §2.6.1, and OGC GeoTIFF
//! 1.1): ModelPixelScale (33550) `(Sx, Sy, Sz)` and ModelTiepoint (33922) `(I, J, K, X, Y,
//! Z)`, the raster point `(I, J)` lying at model `(X, Y)`. With the GeoKeyDirectory (34735)
//! key GTRasterTypeGeoKey (1025) = 1 (PixelIsArea, the default) the tie point is a pixel's
//! outer corner, so pixel centre `(col, row)` is at `X + (col + ½ − I) Sx`,
//! `Y − (row + ½ − J) Sy`; with 2 (PixelIsPoint) the tie point is a pixel centre and the ½
//! drops out. A geographic model (GTModelTypeGeoKey 1024 = 2) or linear units other than
//! metres (ProjLinearUnitsGeoKey 3076 ≠ 9001) are refused. The GDAL_NODATA tag (42113)
//! marks pixels without data.

use std::io::Cursor;
use std::path::Path;

use rover_physics::terrain::HeightMap;
use tiff::decoder::{Decoder, DecodingResult};
use tiff::tags::Tag;

use super::{NorthUp, bad, read_bytes, to_map};
use crate::error::Result;

/// Read a GeoTIFF DEM file.
pub fn read_geotiff(path: &Path) -> Result<HeightMap> {
    decode_geotiff(&read_bytes(path)?, path)
}

const MODEL_TYPE_KEY: u16 = 1024;
const RASTER_TYPE_KEY: u16 = 1025;
const LINEAR_UNITS_KEY: u16 = 3076;
const METRE: u16 = 9001;

/// Inline (SHORT) values of the GeoKeyDirectory: `(key, value)` pairs.
fn geokeys(dir: &[u16]) -> Vec<(u16, u16)> {
    // Header: version, revision, minor revision, key count; then 4 SHORTs per key:
    // id, tag location (0: value inline), count, value or offset.
    let n = dir.get(3).copied().unwrap_or(0) as usize;
    dir.get(4..)
        .unwrap_or(&[])
        .chunks_exact(4)
        .take(n)
        .filter(|k| k[1] == 0)
        .map(|k| (k[0], k[3]))
        .collect()
}

/// Largest ASCII tag read \[bytes\]: GeoTIFF's ASCII tags (GeoAsciiParams, GDAL_NODATA,
/// descriptions) are a few hundred bytes.
const MAX_ASCII_TAG: u64 = 1 << 20;

/// Check the TIFF structure before the decoder sees it: the header, and every entry of every
/// directory in the chain, whose values must fit in the file (an ASCII tag at most
/// [`MAX_ASCII_TAG`]). The decoder prints a debug line on its own for some of these (an
/// oversized ASCII tag); here they are one error naming the tag.
fn check_structure(bytes: &[u8]) -> std::result::Result<(), String> {
    let len = bytes.len() as u64;
    let little = match bytes.get(..2) {
        Some(b"II") => true,
        Some(b"MM") => false,
        _ => return Err("not a TIFF file (no II or MM byte-order mark)".into()),
    };
    let uint = |at: u64, n: u64| -> Option<u64> {
        let at = usize::try_from(at).ok()?;
        let b = bytes.get(at..at.checked_add(n as usize)?)?;
        Some(b.iter().enumerate().fold(0u64, |acc, (i, &x)| {
            if little {
                acc | (u64::from(x) << (8 * i))
            } else {
                (acc << 8) | u64::from(x)
            }
        }))
    };
    let truncated = || "truncated TIFF header or directory".to_string();
    let big = match uint(2, 2).ok_or_else(truncated)? {
        42 => false,
        43 => true,
        m => return Err(format!("not a TIFF file (version {m}, expected 42 or 43)")),
    };
    let (count_bytes, entry_bytes, off_bytes) = if big { (8, 20, 8) } else { (2, 12, 4) };
    let mut ifd = uint(if big { 8 } else { 4 }, off_bytes).ok_or_else(truncated)?;
    let mut seen = Vec::new();
    while ifd != 0 {
        if seen.contains(&ifd) || seen.len() >= 64 {
            return Err("the chain of image directories loops or is longer than 64".into());
        }
        seen.push(ifd);
        let n = uint(ifd, count_bytes).ok_or_else(truncated)?;
        let entries = ifd + count_bytes;
        let end = n
            .checked_mul(entry_bytes)
            .and_then(|x| x.checked_add(entries))
            .filter(|&e| e + off_bytes <= len)
            .ok_or_else(|| format!("image directory at byte {ifd} claims {n} entries, past the end of the file"))?;
        for k in 0..n {
            let e = entries + k * entry_bytes;
            let tag = uint(e, 2).ok_or_else(truncated)?;
            let ty = uint(e + 2, 2).ok_or_else(truncated)?;
            let count = uint(e + 4, off_bytes).ok_or_else(truncated)?;
            let size = match ty {
                1 | 2 | 6 | 7 => 1,
                3 | 8 => 2,
                4 | 9 | 11 | 13 => 4,
                5 | 10 | 12 | 16..=18 => 8,
                _ => continue,
            };
            let total = count.saturating_mul(size);
            if total > len || (ty == 2 && count > MAX_ASCII_TAG) {
                return Err(format!(
                    "tag {tag} claims {count} values of type {ty} ({total} bytes); the file has {len}"
                ));
            }
        }
        ifd = uint(end, off_bytes).ok_or_else(truncated)?;
    }
    Ok(())
}

/// Decode GeoTIFF bytes; `path` names the file in errors.
pub fn decode_geotiff(bytes: &[u8], path: &Path) -> Result<HeightMap> {
    check_structure(bytes).map_err(|m| bad(path, format!("not a readable TIFF file: {m}")))?;
    let tiff_err = |what: &str, e: tiff::TiffError| bad(path, format!("{what}: {e}"));
    let mut dec = Decoder::new(Cursor::new(bytes)).map_err(|e| tiff_err("not a readable TIFF file", e))?;
    let (w, h) = dec.dimensions().map_err(|e| tiff_err("image size", e))?;
    super::check_cells(path, w as usize, h as usize)?;
    match dec.colortype().map_err(|e| tiff_err("sample format", e))? {
        tiff::ColorType::Gray(_) => {}
        other => return Err(bad(path, format!("a DEM needs one band per pixel, found {other:?}"))),
    }
    let scale = dec
        .find_tag(Tag::ModelPixelScaleTag)
        .map_err(|e| tiff_err("ModelPixelScale tag", e))?
        .ok_or_else(|| bad(path, "no ModelPixelScale tag (33550): the raster is not georeferenced"))?
        .into_f64_vec()
        .map_err(|e| tiff_err("ModelPixelScale tag", e))?;
    let tie = dec
        .find_tag(Tag::ModelTiepointTag)
        .map_err(|e| tiff_err("ModelTiepoint tag", e))?
        .ok_or_else(|| bad(path, "no ModelTiepoint tag (33922): the raster is not georeferenced"))?
        .into_f64_vec()
        .map_err(|e| tiff_err("ModelTiepoint tag", e))?;
    if scale.len() < 2 {
        return Err(bad(
            path,
            format!("ModelPixelScale has {} values, needs 3", scale.len()),
        ));
    }
    if tie.len() < 6 {
        return Err(bad(path, format!("ModelTiepoint has {} values, needs 6", tie.len())));
    }
    let (sx, sy) = (scale[0], scale[1]);
    if !(sx > 0.0 && sy > 0.0 && sx.is_finite() && sy.is_finite()) {
        return Err(bad(
            path,
            format!("ModelPixelScale ({sx}, {sy}) must be positive and finite"),
        ));
    }
    let keys = match dec
        .find_tag(Tag::GeoKeyDirectoryTag)
        .map_err(|e| tiff_err("GeoKeyDirectory tag", e))?
    {
        Some(v) => geokeys(&v.into_u16_vec().map_err(|e| tiff_err("GeoKeyDirectory tag", e))?),
        None => Vec::new(),
    };
    let key = |id: u16| keys.iter().find(|k| k.0 == id).map(|k| k.1);
    if key(MODEL_TYPE_KEY) == Some(2) {
        return Err(bad(
            path,
            "geographic raster (GTModelTypeGeoKey = 2, degrees): reproject it to a projected system in metres",
        ));
    }
    if let Some(u) = key(LINEAR_UNITS_KEY)
        && u != METRE
    {
        return Err(bad(
            path,
            format!("linear units code {u} (ProjLinearUnitsGeoKey); only metres (9001) are read"),
        ));
    }
    let half = match key(RASTER_TYPE_KEY) {
        None | Some(1) => 0.5,
        Some(2) => 0.0,
        Some(other) => return Err(bad(path, format!("unknown GTRasterTypeGeoKey {other}"))),
    };
    let nodata = match dec
        .find_tag(Tag::GdalNodata)
        .map_err(|e| tiff_err("GDAL_NODATA tag", e))?
    {
        Some(v) => {
            let s = v.into_string().map_err(|e| tiff_err("GDAL_NODATA tag", e))?;
            let t = s.trim_matches(|c: char| c.is_whitespace() || c == '\0');
            Some(match t.to_ascii_lowercase().as_str() {
                "nan" | "-nan" => f64::NAN,
                _ => t
                    .parse::<f64>()
                    .map_err(|_| bad(path, format!("GDAL_NODATA `{t}` is not a number")))?,
            })
        }
        None => None,
    };
    let image = dec
        .read_image()
        .map_err(|e| tiff_err("pixel data (truncated or corrupt?)", e))?;
    let values: Vec<f64> = match image {
        DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F64(v) => v,
        DecodingResult::I16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U16(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::I8(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::U8(v) => v.into_iter().map(f64::from).collect(),
        other => {
            let kind = match other {
                DecodingResult::F16(_) => "float16",
                DecodingResult::I64(_) => "int64",
                _ => "uint64",
            };
            return Err(bad(
                path,
                format!("{kind} samples are not supported; use float32, float64 or int16"),
            ));
        }
    };
    let (ncols, nrows) = (w as usize, h as usize);
    let g = NorthUp {
        ncols,
        nrows,
        x_west_m: tie[3] + (half - tie[0]) * sx,
        y_south_m: tie[4] - (half - tie[1]) * sy - (nrows as f64 - 1.0) * sy,
        dx_m: sx,
        dy_m: sy,
    };
    to_map(path, g, values, |v| match nodata {
        Some(nd) if nd.is_nan() => v.is_nan(),
        Some(nd) => v == nd,
        None => false,
    })
}
