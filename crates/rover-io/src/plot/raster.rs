//! Grids drawn as images: heatmaps and shaded-relief maps.

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::common::{self, Draw, DrawResult, check_axis, check_grid, check_range, font, pe};
use super::{Heatmap, ReliefMap};

/// At most this many drawn cells along each axis; larger grids are block-averaged so that
/// an SVG stays small (a 2000×2000 DEM would otherwise be four million rectangles).
const MAX_CELLS: usize = 320;

/// Colour of cells without a finite value.
const NO_DATA: RGBColor = RGBColor(215, 215, 215);

/// Draw the cells of a grid with edges `ex` (columns) and `ey` (rows), colour `cell(row,
/// col)` (`None`: no data), block-averaging to at most [`MAX_CELLS`] per axis.
fn draw_cells<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    ex: &[f64],
    ey: &[f64],
    cell: impl Fn(usize, usize) -> Option<RGBColor>,
) -> DrawResult {
    let (nx, ny) = (ex.len() - 1, ey.len() - 1);
    let bx = nx.div_ceil(MAX_CELLS);
    let by = ny.div_ceil(MAX_CELLS);
    let mut rects = Vec::with_capacity(nx.div_ceil(bx) * ny.div_ceil(by));
    for i0 in (0..ny).step_by(by) {
        let i1 = (i0 + by).min(ny);
        for j0 in (0..nx).step_by(bx) {
            let j1 = (j0 + bx).min(nx);
            let (mut r, mut g, mut b, mut k) = (0u32, 0u32, 0u32, 0u32);
            for i in i0..i1 {
                for j in j0..j1 {
                    if let Some(c) = cell(i, j) {
                        r += u32::from(c.0);
                        g += u32::from(c.1);
                        b += u32::from(c.2);
                        k += 1;
                    }
                }
            }
            let color = if k == 0 {
                NO_DATA
            } else {
                let avg = |s: u32| ((s + k / 2) / k) as u8;
                RGBColor(avg(r), avg(g), avg(b))
            };
            rects.push(Rectangle::new([(ex[j0], ey[i0]), (ex[j1], ey[i1])], color.filled()));
        }
    }
    chart.draw_series(rects).map_err(pe)?;
    Ok(())
}

/// A chart over the cell edges of `x`, `y`, with its mesh drawn; with `x_ticks` the x axis
/// has no numeric labels (the caller writes its own).
fn grid_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    (x_label, y_label): (&str, &str),
    ex: &[f64],
    ey: &[f64],
    x_ticks: bool,
) -> std::result::Result<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, String> {
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(70)
        .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])
        .map_err(pe)?;
    let mut mesh = chart.configure_mesh();
    mesh.disable_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(font(13))
        .axis_desc_style(font(15));
    if x_ticks {
        mesh.x_labels(0);
    }
    mesh.draw().map_err(pe)?;
    Ok(chart)
}

/// Pixels around a grid chart's plot area: left (margin and y labels), right, top, bottom
/// (x labels and margin).
const GRID_MARGIN_PX: (u32, u32, u32, u32) = (12 + 70, 12, 12, 48 + 12);

impl Heatmap {
    fn z_limits(&self) -> Option<(f64, f64)> {
        self.z_range
            .or_else(|| common::finite_min_max(self.z.iter().flat_map(|r| r.iter().copied())))
    }
}

impl Draw for Heatmap {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn check(&self) -> DrawResult {
        check_axis("x", &self.x, 1)?;
        check_axis("y", &self.y, 1)?;
        check_grid(&self.z, self.x.len(), self.y.len())?;
        if !self.x_tick_labels.is_empty() && self.x_tick_labels.len() != self.x.len() {
            return Err(format!(
                "x_tick_labels has {} labels but x has {} values",
                self.x_tick_labels.len(),
                self.x.len()
            ));
        }
        check_range("z_range", self.z_range)?;
        if self.z_limits().is_none() {
            return Err(format!("heatmap `{}` has no finite z value", self.title));
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let (lo, hi) = self.z_limits().ok_or("no finite z value")?;
        let (lo, hi) = if hi > lo { (lo, hi) } else { common::padded(lo, hi) };
        let body = common::titled(area, &self.title, 22)?;
        let main = common::colorbar(&body, &self.colorbar_label, (lo, hi), |v| common::viridis(v, lo, hi))?;
        let ex = common::cell_edges(&self.x);
        let ey = common::cell_edges(&self.y);
        let ticks = !self.x_tick_labels.is_empty();
        let mut chart = grid_chart(&main, (&self.x_label, &self.y_label), &ex, &ey, ticks)?;
        draw_cells(&mut chart, &ex, &ey, |i, j| {
            let v = self.z[i][j];
            v.is_finite().then(|| common::viridis(v, lo, hi))
        })?;
        if ticks {
            // One label under each column centre ("Jan", "Feb", … or 1, 2, …).
            use plotters::style::text_anchor::{HPos, Pos, VPos};
            let base = main.get_base_pixel();
            let style = font(13).pos(Pos::new(HPos::Center, VPos::Top));
            for (&x, label) in self.x.iter().zip(&self.x_tick_labels) {
                let (px, py) = chart.backend_coord(&(x, ey[0]));
                main.draw(&Text::new(
                    label.as_str(),
                    (px - base.0, py - base.1 + 6),
                    style.clone(),
                ))
                .map_err(pe)?;
            }
        }
        let image = [((ex[0], ey[0]), (ex[ex.len() - 1], ey[ey.len() - 1]))];
        common::record_panel(&chart, "heatmap", &self.title, &[], &[], &image);
        Ok(())
    }
}

/// Hypsometric tint stops (low to high) of the relief map.
const TINTS: [(f64, (u8, u8, u8)); 5] = [
    (0.0, (48, 72, 120)),
    (0.25, (70, 140, 100)),
    (0.5, (205, 195, 130)),
    (0.75, (160, 115, 80)),
    (1.0, (245, 245, 245)),
];

/// Elevation tint of `v` over `[lo, hi]`.
fn tint(v: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let k = TINTS.iter().position(|s| s.0 >= t).unwrap_or(TINTS.len() - 1).max(1);
    let (t0, c0) = TINTS[k - 1];
    let (t1, c1) = TINTS[k];
    let f = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
    let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
    RGBColor(mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2))
}

/// Sun azimuth (clockwise from +y, "north") and elevation of the hill shade, the
/// cartographic convention (light from the upper left).
const SUN_AZIMUTH_DEG: f64 = 315.0;
const SUN_ELEVATION_DEG: f64 = 45.0;

/// Derivative of `z` along one grid line at index `k` with coordinates `c`: central
/// difference inside, one-sided at the ends, `None` where a needed value is not finite.
fn derivative(c: &[f64], k: usize, z: impl Fn(usize) -> f64) -> Option<f64> {
    let (a, b) = (k.saturating_sub(1), (k + 1).min(c.len() - 1));
    let d = (z(b) - z(a)) / (c[b] - c[a]);
    d.is_finite().then_some(d)
}

impl ReliefMap {
    fn z_limits(&self) -> Option<(f64, f64)> {
        common::finite_min_max(self.z.iter().flat_map(|r| r.iter().copied()))
    }

    /// Lambertian hill shade in [0, 1] of cell (i, j): the cosine between the surface
    /// normal (-∂z/∂x, -∂z/∂y, 1) and the direction to the sun.
    pub(super) fn shade(&self, i: usize, j: usize) -> Option<f64> {
        let zx = derivative(&self.x, j, |c| self.z[i][c])?;
        let zy = derivative(&self.y, i, |r| self.z[r][j])?;
        let (az, el) = (SUN_AZIMUTH_DEG.to_radians(), SUN_ELEVATION_DEG.to_radians());
        let sun = (az.sin() * el.cos(), az.cos() * el.cos(), el.sin());
        let norm = (zx * zx + zy * zy + 1.0).sqrt();
        Some(((-zx * sun.0 - zy * sun.1 + sun.2) / norm).max(0.0))
    }
}

impl Draw for ReliefMap {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn check(&self) -> DrawResult {
        check_axis("x", &self.x, 2)?;
        check_axis("y", &self.y, 2)?;
        check_grid(&self.z, self.x.len(), self.y.len())?;
        if self.z_limits().is_none() {
            return Err(format!("relief map `{}` has no finite height", self.title));
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let (lo, hi) = self.z_limits().ok_or("no finite height")?;
        let (lo, hi) = if hi > lo { (lo, hi) } else { common::padded(lo, hi) };
        let body = common::titled(area, &self.title, 22)?;
        // The legend in a strip above the map, never over it.
        let entries = common::series_entries(&self.paths, &self.markers, 1, 3);
        let (legend, body) = common::split_legend(&body, &entries, GRID_MARGIN_PX.0 as i32)?;
        let main = common::colorbar(&body, &self.colorbar_label, (lo, hi), |v| tint(v, lo, hi))?;
        let ex = common::cell_edges(&self.x);
        let ey = common::cell_edges(&self.y);
        // Equal scales: a metre is as long across as up, the plot area shrunk and centred to
        // the map's aspect.
        let (mw, mh) = main.dim_in_pixel();
        let (l, r, t, b) = GRID_MARGIN_PX;
        let (pw, ph) = (f64::from(mw) - f64::from(l + r), f64::from(mh) - f64::from(t + b));
        let (lx, ly) = (ex[ex.len() - 1] - ex[0], ey[ey.len() - 1] - ey[0]);
        if pw < 16.0 || ph < 16.0 {
            return Err(format!(
                "relief map `{}`: {mw} x {mh} px leaves no room for the map",
                self.title
            ));
        }
        let scale = (pw / lx).min(ph / ly);
        let w2 = (scale * lx).round().max(1.0) as u32 + l + r;
        let h2 = (scale * ly).round().max(1.0) as u32 + t + b;
        let main = main.shrink(((mw - w2.min(mw)) / 2, (mh - h2.min(mh)) / 2), (w2.min(mw), h2.min(mh)));
        let mut chart = grid_chart(&main, (&self.x_label, &self.y_label), &ex, &ey, false)?;
        draw_cells(&mut chart, &ex, &ey, |i, j| {
            let v = self.z[i][j];
            if !v.is_finite() {
                return None;
            }
            let c = tint(v, lo, hi);
            // Shade multiplies the tint; 0.3 keeps slopes facing away from the sun readable.
            let s = 0.3 + 0.7 * self.shade(i, j).unwrap_or(SUN_ELEVATION_DEG.to_radians().sin());
            let f = |u: u8| (f64::from(u) * s).round().clamp(0.0, 255.0) as u8;
            Some(RGBColor(f(c.0), f(c.1), f(c.2)))
        })?;
        for (k, path) in self.paths.iter().enumerate() {
            common::draw_series(&mut chart, path, common::color(k + 1), 3)?;
        }
        common::draw_markers(&mut chart, &self.markers, &self.paths, 3)?;
        if let Some((strip, layout)) = &legend {
            common::draw_legend_strip(strip, layout, &entries)?;
        }
        let (points, lines) = common::series_boxes(&self.paths, &self.markers, 3);
        let image = [((ex[0], ey[0]), (ex[ex.len() - 1], ey[ey.len() - 1]))];
        common::record_panel(&chart, "relief", &self.title, &points, &lines, &image);
        Ok(())
    }
}
