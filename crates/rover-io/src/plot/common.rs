//! Backend selection, the embedded font, data checks and drawing helpers shared by the charts.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use plotters_backend::{BackendColor, BackendCoord, DrawingErrorKind};

use super::{PALETTE, plot_error};
use crate::error::Result;

/// Result of a drawing step; the message is turned into an `IoError::Plot` naming the file.
pub type DrawResult = std::result::Result<(), String>;

/// The embedded text font (DejaVu Sans, Bitstream Vera licence).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// The font family every chart uses; registered with the embedded font.
pub const FAMILY: &str = "sans-serif";

/// Drawing interface of the chart types (not nameable outside the crate).
pub trait Draw {
    /// Image size in pixels.
    fn size(&self) -> (u32, u32);
    /// Check the data; the message names the field that is wrong.
    fn check(&self) -> DrawResult;
    /// Draw on `area` (already filled white). Called only after `check` passed.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// Register the embedded font with plotters once per process.
pub(super) fn ensure_font() -> DrawResult {
    static REGISTERED: OnceLock<DrawResult> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(FAMILY, FontStyle::Normal, FONT)
                .map_err(|_| "the embedded font could not be parsed".to_string())
        })
        .clone()
}

/// Turn a backend or drawing-area error into its message.
pub fn pe<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

fn check_size(size: (u32, u32)) -> DrawResult {
    const LIMIT: u32 = 16_384;
    if size.0 < 64 || size.1 < 64 || size.0 > LIMIT || size.1 > LIMIT {
        return Err(format!(
            "size {}x{} px is out of range [64, {LIMIT}] px in each direction",
            size.0, size.1
        ));
    }
    Ok(())
}

fn prepare<C: Draw + ?Sized>(chart: &C) -> DrawResult {
    ensure_font()?;
    check_size(chart.size())?;
    chart.check()
}

fn render<DB: DrawingBackend, C: Draw + ?Sized>(chart: &C, root: DrawingArea<DB, Shift>) -> DrawResult {
    root.fill(&WHITE).map_err(pe)?;
    chart.draw(&root)?;
    root.present().map_err(pe)
}

/// [`render`], recording the layout and dumping it for `file` when [`LAYOUT_ENV`] is set.
fn render_logged<DB: DrawingBackend, C: Draw + ?Sized>(
    chart: &C,
    root: DrawingArea<DB, Shift>,
    file: &Path,
) -> DrawResult {
    if !dumping() {
        return render(chart, root);
    }
    let (result, panels) = with_recording(|| render(chart, root));
    if result.is_ok() {
        dump_layout(file, chart.size(), &panels);
    }
    result
}

/// The panels of `chart` as drawn: plot areas, legend boxes and data boxes in pixels.
pub fn layout<C: Draw + ?Sized>(chart: &C) -> Result<Vec<PanelLayout>> {
    let label = Path::new("<svg>");
    prepare(chart).map_err(|m| plot_error(label, m))?;
    let mut text = String::new();
    let (result, panels) = with_recording(|| {
        render(
            chart,
            SVGBackend::with_string(&mut text, chart.size()).into_drawing_area(),
        )
    });
    result.map_err(|m| plot_error(label, m))?;
    Ok(panels)
}

/// The chart as an SVG document.
pub fn svg_string<C: Draw + ?Sized>(chart: &C) -> Result<String> {
    let label = Path::new("<svg>");
    prepare(chart).map_err(|m| plot_error(label, m))?;
    let mut text = String::new();
    render_logged(
        chart,
        SVGBackend::with_string(&mut text, chart.size()).into_drawing_area(),
        label,
    )
    .map_err(|m| plot_error(label, m))?;
    Ok(text)
}

/// Output formats, picked from the file extension.
enum Format {
    Svg,
    Png,
}

fn format_of(path: &Path) -> Result<Format> {
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("svg") => Ok(Format::Svg),
        Some("png") => Ok(Format::Png),
        Some(other) => Err(plot_error(
            path,
            format!("unsupported extension `.{other}`: use `.svg` or `.png`"),
        )),
        None => Err(plot_error(path, "no file extension: use `.svg` or `.png`")),
    }
}

/// A private temporary file removed when dropped.
struct TempFile(PathBuf);

impl TempFile {
    fn new(ext: &str) -> Self {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.subsec_nanos())
            .unwrap_or(0);
        let path = std::env::temp_dir().join(format!("rover-mdo-plot-{}-{n}-{nanos}.{ext}", std::process::id()));
        // Removed on SIGINT/SIGTERM too (registration only fails once the process is
        // shutting down; the render then fails on its own).
        let _ = crate::atomic::register_temp(&path);
        Self(path)
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
        crate::atomic::unregister_temp(&self.0);
    }
}

/// Render `chart` into `path` (SVG or PNG by extension), atomically.
pub fn save<C: Draw + ?Sized>(chart: &C, path: &Path) -> Result<()> {
    let format = format_of(path)?;
    prepare(chart).map_err(|m| plot_error(path, m))?;
    let bytes = match format {
        Format::Svg => {
            let mut text = String::new();
            render_logged(
                chart,
                SVGBackend::with_string(&mut text, chart.size()).into_drawing_area(),
                path,
            )
            .map_err(|m| plot_error(path, m))?;
            text.into_bytes()
        }
        Format::Png => {
            // The bitmap backend encodes PNG only into a file: render into a private
            // temporary file, then move its bytes atomically into place.
            let tmp = TempFile::new("png");
            render_logged(
                chart,
                PngBackend(BitMapBackend::new(&tmp.0, chart.size())).into_drawing_area(),
                path,
            )
            .map_err(|m| plot_error(path, m))?;
            std::fs::read(&tmp.0).map_err(|source| crate::IoError::File {
                path: tmp.0.clone(),
                source,
            })?
        }
    };
    crate::error::write_file(path, &bytes)
}

/// Draw `title` (if any) centred at the top of `area` in `size` px and return the area
/// below it.
pub fn titled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    size: u32,
) -> std::result::Result<DrawingArea<DB, Shift>, String> {
    if title.is_empty() {
        return Ok(area.clone());
    }
    let body = area.titled(title, font(size)).map_err(pe)?;
    // A little air between the title and what follows.
    Ok(body.margin(4, 0, 0, 0))
}

/// Palette colour number `i` (cycled).
pub fn color(i: usize) -> RGBColor {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    RGBColor(r, g, b)
}

/// Text style of the family at `size` px.
pub fn font(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

/// Whether a point has both coordinates finite.
pub fn finite(p: &(f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

/// Check an explicit axis range: finite and `min < max`.
pub fn check_range(field: &str, range: Option<(f64, f64)>) -> DrawResult {
    if let Some((a, b)) = range
        && !(a.is_finite() && b.is_finite() && a < b)
    {
        return Err(format!("{field} = ({a}, {b}) must be finite with min < max"));
    }
    Ok(())
}

/// The range `[lo, hi]` of data widened by 5 % each side; a single value gets ±5 % of its
/// magnitude (±0.5 around zero).
pub fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let span = hi - lo;
    if span > 0.0 && span.is_finite() {
        (lo - 0.05 * span, hi + 0.05 * span)
    } else {
        let half = if lo == 0.0 { 0.5 } else { 0.05 * lo.abs() };
        (lo - half, hi + half)
    }
}

/// Min and max of the finite values, `None` if there is none.
pub fn finite_min_max(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    values.filter(|v| v.is_finite()).fold(None, |acc, v| match acc {
        None => Some((v, v)),
        Some((a, b)) => Some((a.min(v), b.max(v))),
    })
}

/// Check grid coordinates: at least `min_len`, finite, strictly increasing.
pub fn check_axis(field: &str, values: &[f64], min_len: usize) -> DrawResult {
    if values.len() < min_len {
        return Err(format!("{field} has {} values, needs at least {min_len}", values.len()));
    }
    if let Some((i, v)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(format!("{field}[{i}] = {v} is not finite"));
    }
    if let Some(i) = (1..values.len()).find(|&i| values[i] <= values[i - 1]) {
        return Err(format!(
            "{field} must be strictly increasing, but {field}[{}] = {} >= {field}[{i}] = {}",
            i - 1,
            values[i - 1],
            values[i]
        ));
    }
    Ok(())
}

/// Check that `z` has `ny` rows of `nx` values.
pub fn check_grid(z: &[Vec<f64>], nx: usize, ny: usize) -> DrawResult {
    if z.len() != ny {
        return Err(format!("z has {} rows but y has {ny} values", z.len()));
    }
    if let Some((i, row)) = z.iter().enumerate().find(|(_, r)| r.len() != nx) {
        return Err(format!("z[{i}] has {} values but x has {nx}", row.len()));
    }
    Ok(())
}

/// Cell edges around strictly increasing centres: half-way between neighbours, the outer
/// edges half a spacing out (±0.5 for a single centre).
pub fn cell_edges(c: &[f64]) -> Vec<f64> {
    match c.len() {
        0 => Vec::new(),
        1 => vec![c[0] - 0.5, c[0] + 0.5],
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(c[0] - 0.5 * (c[1] - c[0]));
            e.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
            e
        }
    }
}

/// Colour of `v` on the viridis map over `[lo, hi]` (clamped to the ends).
pub fn viridis(v: f64, lo: f64, hi: f64) -> RGBColor {
    let t = if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    ViridisRGB::get_color(t)
}

/// Split `area` into the plot area and a colour-bar strip on the right, draw the bar for
/// `[lo, hi]` with `map`, and return the plot area.
pub fn colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    label: &str,
    (lo, hi): (f64, f64),
    map: impl Fn(f64) -> RGBColor,
) -> std::result::Result<DrawingArea<DB, Shift>, String> {
    let (w, _) = area.dim_in_pixel();
    let bar_w = 130.min(w / 3);
    let (main, bar) = area.split_horizontally(w - bar_w);
    let mut chart = ChartBuilder::on(&bar)
        .margin_top(12)
        .margin_bottom(60)
        .margin_right(10)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..1.0, lo..hi)
        .map_err(pe)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_desc(label)
        .y_labels(8)
        .label_style(font(13))
        .axis_desc_style(font(14))
        .draw()
        .map_err(pe)?;
    const STEPS: usize = 128;
    let dz = (hi - lo) / STEPS as f64;
    chart
        .draw_series((0..STEPS).map(|k| {
            let a = lo + dz * k as f64;
            Rectangle::new([(0.0, a), (1.0, a + dz)], map(a + 0.5 * dz).filled())
        }))
        .map_err(pe)?;
    Ok(main)
}

/// Draw markers (large black symbols with their names) on a chart; their legend entries come
/// from [`series_entries`]. Non-finite markers are skipped.
pub fn draw_markers<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    markers: &[super::Marker],
    series: &[super::Series],
    width: u32,
) -> DrawResult
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let area: PxRect = [xs.start, ys.start, xs.end - 1, ys.end - 1];
    let shown: Vec<(usize, &super::Marker)> = markers.iter().enumerate().filter(|(_, m)| finite(&m.point)).collect();
    // The symbols first, so that no label is placed over another marker.
    let symbols: Vec<PxRect> = shown
        .iter()
        .map(|(_, m)| {
            let (x, y) = chart.backend_coord(&m.point);
            [x - 8, y - 8, x + 8, y + 8]
        })
        .collect();
    // The pixels the series drew, so that a label avoids covering data where it can.
    let (points, lines) = series_boxes(series, &[], width);
    let data = data_pixels(chart, &points, &lines, area);
    let mut labels: Vec<PxRect> = Vec::new();
    for (k, m) in &shown {
        let (x, y) = chart.backend_coord(&m.point);
        let (w, h) = chart
            .plotting_area()
            .estimate_text_size(&m.name, &font(14))
            .map_or((7 * m.name.chars().count() as u32, 14), |s| s);
        let (w, h) = (w as i32, h as i32);
        let offset = label_offset((x, y), (w, h), area, &symbols, &labels, &data);
        labels.push([x + offset.0, y + offset.1, x + offset.0 + w, y + offset.1 + h]);
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(m.point)
                    + Polygon::new(symbol(*k), BLACK.filled())
                    + Text::new(m.name.clone(), offset, font(14)),
            ))
            .map_err(pe)?;
    }
    record_labels(&labels);
    Ok(())
}

/// Where to put a marker's label of size `size` (px) relative to its symbol at `at`: of
/// right-above, right-below, left-above, left-below, above and below, the one inside the
/// plot area that covers no other label or marker and the fewest data pixels (the first
/// such on a tie); failing that, the one that leaves the least outside, moved inside.
fn label_offset(
    at: (i32, i32),
    size: (i32, i32),
    area: PxRect,
    symbols: &[PxRect],
    placed: &[PxRect],
    data: &[PxRect],
) -> (i32, i32) {
    let (w, h) = size;
    let candidates = [
        (12, -h - 6),
        (12, 6),
        (-12 - w, -h - 6),
        (-12 - w, 6),
        (-w / 2, -h - 12),
        (-w / 2, 12),
    ];
    let bx = |o: (i32, i32)| [at.0 + o.0, at.1 + o.1, at.0 + o.0 + w, at.1 + o.1 + h];
    let hits = |a: &PxRect, b: &PxRect| a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3];
    let outside = |r: &PxRect| {
        (area[0] - r[0]).max(0) + (r[2] - area[2]).max(0) + (area[1] - r[1]).max(0) + (r[3] - area[3]).max(0)
    };
    let own = [at.0 - 8, at.1 - 8, at.0 + 8, at.1 + 8];
    let clash =
        |r: &PxRect| placed.iter().any(|p| hits(r, p)) || symbols.iter().filter(|s| **s != own).any(|s| hits(r, s));
    let covered = |r: &PxRect| data.iter().filter(|d| hits(r, d)).count();
    if let Some(o) = candidates
        .iter()
        .filter(|o| {
            let r = bx(**o);
            outside(&r) == 0 && !clash(&r)
        })
        .min_by_key(|o| covered(&bx(**o)))
    {
        return *o;
    }
    let best = candidates
        .iter()
        .min_by_key(|o| {
            let r = bx(**o);
            (outside(&r), clash(&r))
        })
        .copied()
        .unwrap_or((12, 6));
    // Moved inside the plot area as far as it goes.
    let r = bx(best);
    let dx = (area[0] - r[0]).max(0) - (r[2] - area[2]).max(0);
    let dy = (area[1] - r[1]).max(0) - (r[3] - area[3]).max(0);
    (best.0 + dx, best.1 + dy)
}

/// Tick label text for an axis spanning `range`: as many decimals as the tick spacing
/// (about a tenth of the span) needs, so that neighbouring ticks never print alike.
pub fn tick_formatter(range: (f64, f64)) -> impl Fn(&f64) -> String {
    let span = (range.1 - range.0).abs();
    let step = if span > 0.0 && span.is_finite() {
        span / 10.0
    } else {
        1.0
    };
    let decimals = (-step.log10().floor()).clamp(0.0, 12.0) as usize;
    let big = range.0.abs().max(range.1.abs());
    move |v: &f64| {
        if big >= 1e5 || (big < 1e-4 && big > 0.0) {
            format!("{v:.1e}")
        } else {
            let s = format!("{v:.decimals$}");
            // No "-0.000".
            if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
                s.trim_start_matches('-').to_string()
            } else {
                s
            }
        }
    }
}

/// Outline, relative to its centre, of marker symbol number `k`: triangle, square, diamond,
/// cross, cycled.
fn symbol(k: usize) -> Vec<(i32, i32)> {
    let s = 8;
    let t = 2; // half the bar width of the cross
    match k % 4 {
        0 => vec![(0, -s), (-s, s - 2), (s, s - 2)],
        1 => vec![(1 - s, 1 - s), (s - 1, 1 - s), (s - 1, s - 1), (1 - s, s - 1)],
        2 => vec![(0, -s), (s, 0), (0, s), (-s, 0)],
        _ => vec![
            (-s, -s + t),
            (-s + t, -s),
            (0, -t),
            (s - t, -s),
            (s, -s + t),
            (t, 0),
            (s, s - t),
            (s - t, s),
            (0, t),
            (-s + t, s),
            (-s, s - t),
            (-t, 0),
        ],
    }
}

/// Split a series into runs of consecutive finite points (a line is broken at NaN/∞).
pub fn finite_runs(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut cur = Vec::new();
    for p in points {
        if finite(p) {
            cur.push(*p);
        } else if !cur.is_empty() {
            runs.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        runs.push(cur);
    }
    runs
}

/// Draw one series in `color` (nothing for a series without finite points); its legend
/// entry comes from [`series_entries`].
pub fn draw_series<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    series: &super::Series,
    color: RGBColor,
    width: u32,
) -> DrawResult
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    use super::Style;
    let line = color.stroke_width(width);
    for run in finite_runs(&series.points) {
        match series.style {
            Style::Line | Style::LinePoints => {
                chart.draw_series(LineSeries::new(run.clone(), line)).map_err(pe)?;
            }
            Style::Dashed => {
                chart
                    .draw_series(DashedLineSeries::new(run.clone(), 8, 5, line))
                    .map_err(pe)?;
            }
            Style::Points => {
                chart
                    .draw_series(run.iter().map(|&p| Circle::new(p, 4, color.filled())))
                    .map_err(pe)?;
            }
            Style::Rings => {
                chart
                    .draw_series(run.iter().map(|&p| Circle::new(p, 6, color.mix(0.8).stroke_width(1))))
                    .map_err(pe)?;
            }
        }
        if series.style == Style::LinePoints {
            chart
                .draw_series(run.iter().map(|&p| Circle::new(p, 3, color.filled())))
                .map_err(pe)?;
        }
    }
    Ok(())
}

/// The data boxes of series and markers for [`record_panel`]: points with their half-size,
/// polylines with their half-width.
pub fn series_boxes<'s>(
    series: &'s [super::Series],
    markers: &[super::Marker],
    width: u32,
) -> (Vec<PointBox>, Vec<LineBox<'s>>) {
    use super::Style;
    let mut points = Vec::new();
    let mut lines = Vec::new();
    for s in series {
        match s.style {
            Style::Points => points.extend(s.points.iter().map(|&p| (p, 4))),
            Style::Rings => points.extend(s.points.iter().map(|&p| (p, 6))),
            Style::LinePoints => points.extend(s.points.iter().map(|&p| (p, 3))),
            Style::Line | Style::Dashed => {}
        }
        if !matches!(s.style, Style::Points | Style::Rings) {
            lines.push((s.points.as_slice(), (width as i32 + 1) / 2));
        }
    }
    points.extend(markers.iter().map(|m| (m.point, 8)));
    (points, lines)
}

// ---------------------------------------------------------------------------------------
// Legends: a strip between the title and the plot, so that a legend never covers data.

/// What a legend entry shows before its name.
#[derive(Debug, Clone, Copy)]
pub enum Swatch {
    /// A series in its style and colour, with its line width.
    Series(super::Style, RGBColor, u32),
    /// Marker symbol number `k` (black).
    Marker(usize),
    /// A filled bar in its colour.
    Bar(RGBColor),
}

/// One entry of a legend.
#[derive(Debug, Clone)]
pub struct LegendEntry {
    /// The text.
    pub name: String,
    /// Its symbol.
    pub swatch: Swatch,
}

/// Entries of a chart's series (those with a finite point) and markers, in drawing order;
/// `first_color` is the palette number of the first series.
pub fn series_entries(
    series: &[super::Series],
    markers: &[super::Marker],
    first_color: usize,
    width: u32,
) -> Vec<LegendEntry> {
    let mut e: Vec<LegendEntry> = series
        .iter()
        .enumerate()
        .filter(|(_, s)| s.points.iter().any(finite))
        .map(|(i, s)| LegendEntry {
            name: s.name.clone(),
            swatch: Swatch::Series(s.style, color(i + first_color), width),
        })
        .collect();
    e.extend(
        markers
            .iter()
            .enumerate()
            .filter(|(_, m)| finite(&m.point))
            .map(|(k, m)| LegendEntry {
                name: m.name.clone(),
                swatch: Swatch::Marker(k),
            }),
    );
    e
}

const LEGEND_FONT: u32 = 14;
const LEGEND_ROW_PX: i32 = 20;
const LEGEND_SWATCH_PX: i32 = 22;
const LEGEND_GAP_PX: i32 = 18;

/// The optional legend strip with its layout, and the area left for the plot.
pub type LegendSplit<DB> = (Option<(DrawingArea<DB, Shift>, LegendLayout)>, DrawingArea<DB, Shift>);

/// A data point and the half-size of its drawn symbol in pixels.
pub type PointBox = ((f64, f64), i32);
/// A polyline and its half-width in pixels.
pub type LineBox<'s> = (&'s [(f64, f64)], i32);
/// A data rectangle (bar, image) by two corners in data coordinates.
pub type DataRect = ((f64, f64), (f64, f64));

/// A legend laid out in rows: each entry's offset from the strip's top-left corner, and the
/// strip's height.
pub struct LegendLayout {
    offsets: Vec<(i32, i32)>,
    widths: Vec<i32>,
    height: u32,
}

/// Split `area` into a legend strip at its top (entries flowing in rows from `left` px, the
/// left edge of the plot area below it) and the rest. No strip without entries.
pub fn split_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    left: i32,
) -> std::result::Result<LegendSplit<DB>, String> {
    if entries.is_empty() {
        return Ok((None, area.clone()));
    }
    let (w, h) = area.dim_in_pixel();
    let right = w as i32 - 12;
    let (mut x, mut row) = (left, 0);
    let mut offsets = Vec::with_capacity(entries.len());
    let mut widths = Vec::with_capacity(entries.len());
    for e in entries {
        let (tw, _) = area.estimate_text_size(&e.name, &font(LEGEND_FONT)).map_err(pe)?;
        let ew = LEGEND_SWATCH_PX + 6 + tw as i32;
        if x > left && x + ew > right {
            row += 1;
            x = left;
        }
        offsets.push((x, 4 + row * LEGEND_ROW_PX));
        widths.push(ew);
        x += ew + LEGEND_GAP_PX;
    }
    let height = (8 + (row + 1) * LEGEND_ROW_PX) as u32;
    if height + 64 > h {
        return Err(format!(
            "{} legend entries don't fit a chart {w} x {h} px high",
            entries.len()
        ));
    }
    let (strip, rest) = area.split_vertically(height);
    Ok((
        Some((
            strip,
            LegendLayout {
                offsets,
                widths,
                height,
            },
        )),
        rest,
    ))
}

/// Draw the legend in its strip and record its box.
pub fn draw_legend_strip<DB: DrawingBackend>(
    strip: &DrawingArea<DB, Shift>,
    layout: &LegendLayout,
    entries: &[LegendEntry],
) -> DrawResult {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    let style = font(LEGEND_FONT).pos(Pos::new(HPos::Left, VPos::Center));
    for (e, &(x, y)) in entries.iter().zip(&layout.offsets) {
        let cy = y + LEGEND_ROW_PX / 2;
        match e.swatch {
            Swatch::Series(s, c, width) => {
                use super::Style;
                let line = c.stroke_width(width);
                match s {
                    Style::Line | Style::LinePoints => {
                        strip
                            .draw(&PathElement::new(vec![(x, cy), (x + LEGEND_SWATCH_PX, cy)], line))
                            .map_err(pe)?;
                    }
                    Style::Dashed => {
                        for (a, b) in [(0, 8), (13, LEGEND_SWATCH_PX)] {
                            strip
                                .draw(&PathElement::new(vec![(x + a, cy), (x + b, cy)], line))
                                .map_err(pe)?;
                        }
                    }
                    Style::Points | Style::Rings => {}
                }
                if matches!(s, Style::Points | Style::LinePoints) {
                    strip
                        .draw(&Circle::new((x + LEGEND_SWATCH_PX / 2, cy), 4, c.filled()))
                        .map_err(pe)?;
                }
                if s == Style::Rings {
                    strip
                        .draw(&Circle::new((x + LEGEND_SWATCH_PX / 2, cy), 6, c.stroke_width(1)))
                        .map_err(pe)?;
                }
            }
            Swatch::Marker(k) => {
                let c = (x + LEGEND_SWATCH_PX / 2, cy);
                let pts: Vec<(i32, i32)> = symbol(k).into_iter().map(|(a, b)| (c.0 + a, c.1 + b)).collect();
                strip.draw(&Polygon::new(pts, BLACK.filled())).map_err(pe)?;
            }
            Swatch::Bar(c) => {
                strip
                    .draw(&Rectangle::new(
                        [(x + 4, cy - 6), (x + LEGEND_SWATCH_PX - 4, cy + 6)],
                        c.filled(),
                    ))
                    .map_err(pe)?;
            }
        }
        strip
            .draw(&Text::new(
                e.name.clone(),
                (x + LEGEND_SWATCH_PX + 6, cy),
                style.clone(),
            ))
            .map_err(pe)?;
    }
    let base = strip.get_base_pixel();
    let x0 = layout.offsets.iter().map(|o| o.0).min().unwrap_or(0);
    let x1 = layout
        .offsets
        .iter()
        .zip(&layout.widths)
        .map(|(o, w)| o.0 + w)
        .max()
        .unwrap_or(0);
    record_legend([base.0 + x0, base.1 + 2, base.0 + x1, base.1 + layout.height as i32 - 2]);
    Ok(())
}

// ---------------------------------------------------------------------------------------
// Layout records: where each panel put its legend and its data, in image pixels, so that
// tests can check that no legend covers data (and that maps are drawn to equal scale).

/// A rectangle in image pixels: x0, y0, x1, y1 (x right, y down, inclusive).
pub type PxRect = [i32; 4];

/// Where one panel (a chart, or one panel of a figure) drew its pieces.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PanelLayout {
    /// `line`, `bar`, `heatmap` or `relief`.
    pub kind: &'static str,
    /// The panel's title.
    pub title: String,
    /// The plot area (inside the axes).
    pub plot_area: PxRect,
    /// The data range drawn over the plot area: x0, x1, y0, y1 in data units.
    pub range: [f64; 4],
    /// The legend box, if any.
    pub legend: Option<PxRect>,
    /// Boxes of the drawn data: points, samples along lines (every pixel), bars, images.
    pub data: Vec<PxRect>,
    /// Boxes of the markers' labels.
    pub labels: Vec<PxRect>,
}

thread_local! {
    static RECORD: std::cell::RefCell<Option<Vec<PanelLayout>>> = const { std::cell::RefCell::new(None) };
    static PENDING_LABELS: std::cell::RefCell<Vec<PxRect>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Keep the label boxes of the panel being drawn for its [`record_panel`].
fn record_labels(labels: &[PxRect]) {
    if recording() {
        PENDING_LABELS.with(|l| l.borrow_mut().extend_from_slice(labels));
    }
}

fn recording() -> bool {
    RECORD.with(|r| r.borrow().is_some())
}

fn record_legend(rect: PxRect) {
    RECORD.with(|r| {
        if let Some(v) = r.borrow_mut().as_mut() {
            // The legend is drawn before its panel is recorded: it opens the next record.
            v.push(PanelLayout {
                legend: Some(rect),
                ..PanelLayout::default()
            });
        }
    });
}

/// Record a panel drawn on `chart`: its plot area, range and data boxes. `points` are data
/// points with their half-size in pixels, `lines` polylines with their half-width, `rects`
/// data rectangles (bars, images) in data coordinates.
pub fn record_panel<DB: DrawingBackend, X, Y>(
    chart: &ChartContext<'_, DB, Cartesian2d<X, Y>>,
    kind: &'static str,
    title: &str,
    points: &[PointBox],
    lines: &[LineBox<'_>],
    rects: &[DataRect],
) where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    if !recording() {
        return;
    }
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let area = [xs.start, ys.start, xs.end - 1, ys.end - 1];
    let mut data = data_pixels(chart, points, lines, area);
    let clip = |r: PxRect| clip_to(area, r);
    let px = |p: &(f64, f64)| chart.backend_coord(p);
    for (a, b) in rects {
        let (p, q) = (px(a), px(b));
        data.extend(clip([p.0.min(q.0), p.1.min(q.1), p.0.max(q.0), p.1.max(q.1)]));
    }
    let (xr, yr) = (chart.x_range(), chart.y_range());
    let (x0, x1, y0, y1) = (xr.start, xr.end, yr.start, yr.end);
    RECORD.with(|r| {
        if let Some(v) = r.borrow_mut().as_mut() {
            let panel = PanelLayout {
                kind,
                title: title.to_string(),
                plot_area: area,
                range: [x0, x1, y0, y1],
                legend: None,
                data,
                labels: PENDING_LABELS.with(|l| std::mem::take(&mut *l.borrow_mut())),
            };
            // Complete the record the panel's legend opened, if any.
            match v.last_mut() {
                Some(last) if last.kind.is_empty() => {
                    let legend = last.legend;
                    *last = PanelLayout { legend, ..panel };
                }
                _ => v.push(panel),
            }
        }
    });
}

/// The part of `r` inside `area`, if any.
fn clip_to(area: PxRect, r: PxRect) -> Option<PxRect> {
    let c = [
        r[0].max(area[0]),
        r[1].max(area[1]),
        r[2].min(area[2]),
        r[3].min(area[3]),
    ];
    (c[0] <= c[2] && c[1] <= c[3]).then_some(c)
}

/// Pixel boxes of drawn points (each with its half-size) and of every pixel along drawn
/// lines, clipped to the plot area `area`.
fn data_pixels<DB: DrawingBackend, X, Y>(
    chart: &ChartContext<'_, DB, Cartesian2d<X, Y>>,
    points: &[PointBox],
    lines: &[LineBox<'_>],
    area: PxRect,
) -> Vec<PxRect>
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let clip = |r: PxRect| clip_to(area, r);
    let px = |p: &(f64, f64)| chart.backend_coord(p);
    let mut data = Vec::new();
    for (p, half) in points.iter().filter(|(p, _)| finite(p)) {
        let (x, y) = px(p);
        data.extend(clip([x - half, y - half, x + half, y + half]));
    }
    for (line, half) in lines {
        for run in finite_runs(line) {
            for w in run.windows(2) {
                let (a, b) = (px(&w[0]), px(&w[1]));
                let n = (a.0 - b.0).abs().max((a.1 - b.1).abs()).max(1);
                for k in 0..=n {
                    let t = f64::from(k) / f64::from(n);
                    let x = a.0 + (t * f64::from(b.0 - a.0)).round() as i32;
                    let y = a.1 + (t * f64::from(b.1 - a.1)).round() as i32;
                    data.extend(clip([x - half, y - half, x + half, y + half]));
                }
            }
            if run.len() == 1 {
                let (x, y) = px(&run[0]);
                data.extend(clip([x - half, y - half, x + half, y + half]));
            }
        }
    }
    data
}

/// Run `f` with layout recording on and return what the charts drawn in it recorded.
pub fn with_recording<T>(f: impl FnOnce() -> T) -> (T, Vec<PanelLayout>) {
    let previous = RECORD.with(|r| r.replace(Some(Vec::new())));
    let out = f();
    let panels = RECORD.with(|r| r.replace(previous)).unwrap_or_default();
    (out, panels)
}

/// The environment variable that makes every saved or inlined chart append its layout, as
/// one JSON line, to the file it names (for the legend tests of the command line).
pub const LAYOUT_ENV: &str = "ROVER_MDO_PLOT_LAYOUT";

/// Append the layout of a chart written to `file` to the file named by [`LAYOUT_ENV`].
fn dump_layout(file: &Path, size: (u32, u32), panels: &[PanelLayout]) {
    use std::io::Write;
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let Some(target) = std::env::var_os(LAYOUT_ENV) else {
        return;
    };
    let panels: Vec<serde_json::Value> = panels
        .iter()
        .map(|p| {
            serde_json::json!({
                "kind": p.kind,
                "title": p.title,
                "plot_area": p.plot_area,
                "range": p.range,
                "legend": p.legend,
                "data": p.data,
                "labels": p.labels,
            })
        })
        .collect();
    let line = serde_json::json!({ "file": file.display().to_string(), "size": [size.0, size.1], "panels": panels });
    let _guard = LOCK.lock();
    if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(target) {
        let _ = writeln!(f, "{line}");
    }
}

/// Whether layouts are dumped (the environment variable is set).
fn dumping() -> bool {
    std::env::var_os(LAYOUT_ENV).is_some()
}

// ---------------------------------------------------------------------------------------
// PNG text: plotters 0.3.7 places each glyph's ink box at the pen position, dropping the
// glyph's left side bearing, so narrow glyphs with wide bearings shift left ("20: 24: 00").
// This backend draws text with the bearing applied and delegates everything else.

/// The bitmap backend with correct glyph placement.
pub struct PngBackend<'a>(pub BitMapBackend<'a>);

impl<'a> DrawingBackend for PngBackend<'a> {
    type ErrorType = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }
    fn ensure_prepared(&mut self) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.ensure_prepared()
    }
    fn present(&mut self) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_pixel(point, color)
    }
    fn draw_line<S: plotters_backend::BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_line(from, to, style)
    }
    fn draw_rect<S: plotters_backend::BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_path(path, style)
    }
    fn draw_circle<S: plotters_backend::BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: plotters_backend::BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.fill_polygon(vert, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        (iw, ih): (u32, u32),
        src: &[u8],
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.0.blit_bitmap(pos, (iw, ih), src)
    }

    /// The default text drawing of plotters-backend, with the glyphs of the embedded font
    /// rasterized at pen position + left side bearing.
    fn draw_text<TStyle: plotters_backend::BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        use ab_glyph::{Font, ScaleFont};
        use plotters_backend::text_anchor::{HPos, VPos};
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let ((min_x, min_y), (max_x, max_y)) = style
            .layout_box(text)
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (width, height) = (max_x - min_x, max_y - min_y);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let trans = style.transform();
        let (w, h) = self.get_size();
        let face = ab_glyph::FontRef::try_from_slice(FONT).map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let size = style.size() as f32;
        let font = face.as_scaled(size);
        let mut pen = 0f32;
        let mut prev = None;
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                pen += font.kern(p, id);
            }
            prev = Some(id);
            if let Some(outline) = font.outline_glyph(font.scaled_glyph(c)) {
                let bounds = outline.px_bounds();
                let x_shift = (pen + bounds.min.x).round() as i32;
                let y_shift = (size / 2.0 + bounds.min.y) as i32;
                let mut pixels = Vec::new();
                outline.draw(|x, y, a| pixels.push((x as i32 + x_shift, y as i32 + y_shift, a)));
                for (x, y, a) in pixels {
                    let (x, y) = trans.transform(x + dx - min_x, y + dy - min_y);
                    let (x, y) = (pos.0 + x, pos.1 + y);
                    if x >= 0 && x < w as i32 && y >= 0 && y < h as i32 {
                        let c = BackendColor {
                            alpha: color.alpha * f64::from(a),
                            rgb: color.rgb,
                        };
                        self.0.draw_pixel((x, y), c)?;
                    }
                }
            }
            pen += font.h_advance(id);
        }
        Ok(())
    }
}
