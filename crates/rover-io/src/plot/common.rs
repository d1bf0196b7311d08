//! Backend selection, the embedded font, data checks and drawing helpers shared by the charts.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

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
fn ensure_font() -> DrawResult {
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

/// The chart as an SVG document.
pub fn svg_string<C: Draw + ?Sized>(chart: &C) -> Result<String> {
    let label = Path::new("<svg>");
    prepare(chart).map_err(|m| plot_error(label, m))?;
    let mut text = String::new();
    render(
        chart,
        SVGBackend::with_string(&mut text, chart.size()).into_drawing_area(),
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
            render(
                chart,
                SVGBackend::with_string(&mut text, chart.size()).into_drawing_area(),
            )
            .map_err(|m| plot_error(path, m))?;
            text.into_bytes()
        }
        Format::Png => {
            // The bitmap backend encodes PNG only into a file: render into a private
            // temporary file, then move its bytes atomically into place.
            let tmp = TempFile::new("png");
            render(chart, BitMapBackend::new(&tmp.0, chart.size()).into_drawing_area())
                .map_err(|m| plot_error(path, m))?;
            std::fs::read(&tmp.0).map_err(|source| crate::IoError::File {
                path: tmp.0.clone(),
                source,
            })?
        }
    };
    crate::error::write_file(path, &bytes)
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
        .margin_top(50)
        .margin_bottom(55)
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

/// Draw markers (large black symbols with their names) on a chart and give them legend
/// entries. Non-finite markers are skipped.
pub fn draw_markers<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    markers: &[super::Marker],
) -> DrawResult
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    for (k, m) in markers.iter().enumerate().filter(|(_, m)| finite(&m.point)) {
        let name = m.name.clone();
        chart
            .draw_series(std::iter::once(
                EmptyElement::at(m.point)
                    + Polygon::new(symbol(k), BLACK.filled())
                    + Text::new(name, (12, -18), font(14)),
            ))
            .map_err(pe)?
            .label(m.name.clone())
            .legend(move |(x, y)| EmptyElement::at((x + 10, y)) + Polygon::new(symbol(k), BLACK.filled()));
    }
    Ok(())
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

/// Draw one series in `color` and register its legend entry. Nothing is drawn (and no legend
/// entry made) for a series without finite points.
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
    let runs = finite_runs(&series.points);
    if runs.is_empty() {
        return Ok(());
    }
    let line = color.stroke_width(width);
    let style = series.style;
    let mut first = true;
    for run in runs {
        let anno = match style {
            Style::Line | Style::LinePoints => chart.draw_series(LineSeries::new(run.clone(), line)).map_err(pe)?,
            Style::Dashed => chart
                .draw_series(DashedLineSeries::new(run.clone(), 8, 5, line))
                .map_err(pe)?,
            Style::Points => chart
                .draw_series(run.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(pe)?,
        };
        if first {
            // One element type for every style: two line pieces and a dot, the unused ones
            // invisible.
            let none = ShapeStyle::from(&TRANSPARENT);
            let (left, gap, dot) = match style {
                Style::Line => (line, line, none),
                Style::Dashed => (line, none, none),
                Style::Points => (none, none, color.filled()),
                Style::LinePoints => (line, line, color.filled()),
            };
            anno.label(series.name.clone()).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (7, 0)], left)
                    + PathElement::new(vec![(7, 0), (13, 0)], gap)
                    + PathElement::new(vec![(13, 0), (20, 0)], left)
                    + Circle::new((10, 0), 4, dot)
            });
            first = false;
        }
        if style == Style::LinePoints {
            chart
                .draw_series(run.iter().map(|&p| Circle::new(p, 3, color.filled())))
                .map_err(pe)?;
        }
    }
    Ok(())
}

/// The legend corner that covers the fewest of `samples` (data coordinates) in a chart of
/// ranges `x` and `y`: each corner is judged by the samples in its outer 40 % × 40 % box;
/// ties go to upper right, upper left, lower right, lower left in that order.
pub fn legend_corner(samples: impl Iterator<Item = (f64, f64)>, x: (f64, f64), y: (f64, f64)) -> SeriesLabelPosition {
    let mut counts = [0usize; 4];
    for (px, py) in samples.filter(finite) {
        let u = (px - x.0) / (x.1 - x.0);
        let v = (py - y.0) / (y.1 - y.0);
        let right = u > 0.6;
        let left = u < 0.4;
        let upper = v > 0.6;
        let lower = v < 0.4;
        let k = match (upper, lower, right, left) {
            (true, _, true, _) => 0,
            (true, _, _, true) => 1,
            (_, true, true, _) => 2,
            (_, true, _, true) => 3,
            _ => continue,
        };
        counts[k] += 1;
    }
    let best = (0..4).min_by_key(|&k| (counts[k], k)).unwrap_or(0);
    [
        SeriesLabelPosition::UpperRight,
        SeriesLabelPosition::UpperLeft,
        SeriesLabelPosition::LowerRight,
        SeriesLabelPosition::LowerLeft,
    ][best]
        .clone()
}

/// Points along the segments of `points` (eight per segment, plus the ends), to judge where
/// a line runs.
pub fn line_samples(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for run in finite_runs(points) {
        out.push(run[0]);
        for w in run.windows(2) {
            out.extend((1..=8).map(|k| {
                let t = f64::from(k) / 8.0;
                (w[0].0 + t * (w[1].0 - w[0].0), w[0].1 + t * (w[1].1 - w[0].1))
            }));
        }
    }
    out
}

/// Draw the legend box of a chart at `position`.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    position: SeriesLabelPosition,
) -> DrawResult
where
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.4))
        .label_font(font(14))
        .draw()
        .map_err(pe)
}
