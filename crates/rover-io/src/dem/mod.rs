//! Digital elevation model readers: ESRI ASCII grid (`.asc`), GeoTIFF (`.tif`, `.tiff`) and
//! PDS3 images with a detached or attached label (`.img` + `.lbl`, as LOLA DEMs ship).
//!
//! Every reader returns a [`HeightMap`] in the map frame of `rover_physics::terrain`: x east,
//! y north, z up, metres, one node per raster pixel at the pixel's centre, row 0 the southern
//! row (rasters are stored north-up, so their rows are flipped). Heights are the values the
//! file defines (after its scaling and offset); a pixel without data (NODATA, missing
//! constant, non-finite) is an error, since every node of the map needs a height: crop or
//! fill the DEM first. A truncated or inconsistent file is an [`IoError`] naming the file and
//! what is wrong, never a panic. Only projected rasters in metres are read; geographic
//! (degree) rasters must be reprojected first.

mod esri;
mod geotiff;
mod pds3;
#[cfg(test)]
mod tests;

use std::path::Path;

use rover_physics::terrain::{GridSpec, HeightMap};

pub use esri::{format_esri_ascii, parse_esri_ascii, read_esri_ascii, write_esri_ascii};
pub use geotiff::{decode_geotiff, read_geotiff};
pub use pds3::{decode_pds3, read_pds3};

use crate::error::{IoError, Result};

/// Read a DEM, choosing the reader by extension: `.asc` ESRI ASCII grid, `.tif`/`.tiff`
/// GeoTIFF, `.img`/`.lbl` PDS3 (case-insensitive).
pub fn read_dem(path: &Path) -> Result<HeightMap> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("asc") => read_esri_ascii(path),
        Some("tif" | "tiff") => read_geotiff(path),
        Some("img" | "lbl") => read_pds3(path),
        _ => Err(bad(
            path,
            "unknown DEM format: use .asc (ESRI ASCII grid), .tif/.tiff (GeoTIFF) or .img/.lbl (PDS3)",
        )),
    }
}

/// A shaded-relief plot of a height map (x east, y north, heights in metres), ready for
/// trajectories: push [`crate::plot::Series`] into `paths` and [`crate::plot::Marker`]s into
/// `markers`, then `save` it.
pub fn relief_map(map: &HeightMap, title: &str) -> crate::plot::ReliefMap {
    let g = map.grid();
    let h = map.heights_m();
    crate::plot::ReliefMap {
        title: title.to_string(),
        x_label: "x (m)".into(),
        y_label: "y (m)".into(),
        colorbar_label: "height (m)".into(),
        x: (0..g.nx()).map(|i| g.x_m(i)).collect(),
        y: (0..g.ny()).map(|j| g.y_m(j)).collect(),
        z: h.chunks_exact(g.nx()).map(<[f64]>::to_vec).collect(),
        ..crate::plot::ReliefMap::default()
    }
}

/// An error about the content of `path`.
fn bad(path: &Path, message: impl Into<String>) -> IoError {
    IoError::Parse {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

/// Read a whole DEM file (a regular file of at most
/// [`MAX_DEM_FILE_BYTES`](rover_physics::limits::MAX_DEM_FILE_BYTES)), naming it in the error.
fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    crate::input::read_bytes(path, rover_physics::limits::MAX_DEM_FILE_BYTES)
}

/// Refuse a map of `ncols × nrows` cells over the memory budget, before it is allocated.
fn check_cells(path: &Path, ncols: usize, nrows: usize) -> Result<()> {
    rover_physics::limits::check_dem_cells(ncols, nrows).map_err(|source| IoError::Invalid {
        path: path.to_path_buf(),
        source,
    })
}

/// Raster georeferencing: pixel centre `(col, row)` lies at `x = x_west + col·dx`,
/// `y = y_south + (nrows − 1 − row)·dy`, row 0 the northern row.
#[derive(Debug, Clone, Copy)]
struct NorthUp {
    ncols: usize,
    nrows: usize,
    x_west_m: f64,
    y_south_m: f64,
    dx_m: f64,
    dy_m: f64,
}

/// Build the map from north-up values (`nrows` rows of `ncols`, northern row first).
/// `missing` tells which values have no data.
fn to_map(path: &Path, g: NorthUp, values: Vec<f64>, missing: impl Fn(f64) -> bool) -> Result<HeightMap> {
    let n = g.ncols * g.nrows;
    if values.len() != n {
        return Err(bad(
            path,
            format!(
                "{} values for {} rows × {} columns = {n}",
                values.len(),
                g.nrows,
                g.ncols
            ),
        ));
    }
    let holes: Vec<usize> = values
        .iter()
        .enumerate()
        .filter(|(_, v)| missing(**v) || !v.is_finite())
        .map(|(k, _)| k)
        .collect();
    if let Some(&k) = holes.first() {
        return Err(bad(
            path,
            format!(
                "{} of {n} pixels have no data (first at row {}, column {}, counted from the north-west \
                 corner from 0): a height map needs every height, crop or fill the DEM",
                holes.len(),
                k / g.ncols,
                k % g.ncols
            ),
        ));
    }
    let grid = GridSpec::new(g.x_west_m, g.y_south_m, g.dx_m, g.dy_m, g.ncols, g.nrows).map_err(|source| {
        IoError::Invalid {
            path: path.to_path_buf(),
            source,
        }
    })?;
    let mut heights = Vec::with_capacity(n);
    for row in values.chunks_exact(g.ncols).rev() {
        heights.extend_from_slice(row);
    }
    HeightMap::new(grid, heights).map_err(|source| IoError::Invalid {
        path: path.to_path_buf(),
        source,
    })
}
