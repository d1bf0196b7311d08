//! Charts written as SVG or PNG files, with no system library or system font.
//!
//! # API
//!
//! Plain data types (public fields, `Default`, small constructors), each with the same two
//! methods (also available through the [`Chart`] trait for generic code):
//!
//! - `save(&self, path) -> Result<()>`: the backend follows the extension, `.svg` or `.png`
//!   (case-insensitive); any other extension is an [`IoError::Plot`]. The file is rendered in
//!   memory (PNG: in a private temporary file) and then written with [`crate::write_atomic`].
//! - `to_svg(&self) -> Result<String>`: the SVG document as a string, for inline SVG in HTML.
//!
//! | type | what it draws |
//! | --- | --- |
//! | [`LineChart`] | [`Series`] (line, dashed line, points, line + points) in palette colours, a legend above the plot area, optional highlighted [`Marker`]s ("initial design", "chosen design"); Pareto fronts are a `LineChart` with [`Style::Points`] |
//! | [`Figure`] | several `LineChart`s as panels of a grid in one file (e.g. DP/W, sinkage and torque against slip) |
//! | [`Heatmap`] | `z[row][col]` on cell centres `x[col]`, `y[row]`, with a colour bar |
//! | [`BarChart`] | grouped bars (one group per legend entry, one bar per category) |
//! | [`ReliefMap`] | a height grid as shaded relief with an elevation colour bar and overlaid trajectories (polylines) and markers |
//!
//! ```no_run
//! use rover_io::plot::{LineChart, Series, Style};
//! let chart = LineChart::new("Drawbar pull", "slip (-)", "DP/W (-)")
//!     .with_series(Series::new("loose sand", vec![(0.1, 0.05), (0.2, 0.12), (0.3, 0.16)], Style::LinePoints));
//! chart.save(std::path::Path::new("dp.svg")).unwrap();
//! let inline: String = chart.to_svg().unwrap();
//! ```
//!
//! Data rules, the same for every chart: non-finite values (NaN, ±∞) are skipped (a line is
//! broken at them, a heatmap cell is drawn grey), a chart with no finite data is an error, and
//! shapes that disagree (a `z` row of the wrong length, a bar group with too few values,
//! non-increasing grid coordinates, an explicit range with `min >= max`) are errors naming the
//! field. Nothing here panics on bad data.
//!
//! Legends sit in a strip between the title and the plot area, so that no legend covers data;
//! [`layout`] gives, for tests, where each panel put its legend box and its data (points,
//! lines, bars, images) in pixels, and with the environment variable `ROVER_MDO_PLOT_LAYOUT`
//! set every saved or inlined chart appends that layout as one JSON line to the file it names.
//!
//! Text is drawn with DejaVu Sans, embedded in the binary (`assets/DejaVuSans.ttf`, Bitstream
//! Vera licence in `assets/DejaVuSans-LICENSE.txt`). SVG files carry the text as `<text>`
//! elements with `font-family="sans-serif"`, so a viewer uses its own sans-serif font.

mod bar;
mod common;

pub use common::{LAYOUT_ENV, PanelLayout, PxRect};
mod line;
mod raster;
#[cfg(test)]
mod tests;

use std::path::Path;

use crate::error::{IoError, Result};

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// A solid line through the points in their order.
    #[default]
    Line,
    /// A dashed line through the points in their order.
    Dashed,
    /// One filled circle per point, no line (scatter plot, Pareto front).
    Points,
    /// A solid line and a circle at each point.
    LinePoints,
    /// One hollow ring per point, larger than [`Style::Points`]: a background population
    /// whose points a filled series drawn over it leaves visible.
    Rings,
}

/// One named set of `(x, y)` points. Its colour is the palette colour of its position in the
/// chart (see [`PALETTE`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// The points, in drawing order for lines.
    pub points: Vec<(f64, f64)>,
    /// How the points are drawn.
    pub style: Style,
}

impl Series {
    /// A series from its name, points and style.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            name: name.into(),
            points,
            style,
        }
    }
}

/// A highlighted point ("initial design", "chosen design", "start"), drawn as a large black
/// symbol with its name beside it and in the legend. Markers take the symbols triangle,
/// square, diamond, cross in turn.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Marker {
    /// Label beside the point and in the legend.
    pub name: String,
    /// Position in data coordinates.
    pub point: (f64, f64),
}

impl Marker {
    /// A marker from its label and position.
    pub fn new(name: impl Into<String>, point: (f64, f64)) -> Self {
        Self {
            name: name.into(),
            point,
        }
    }
}

/// The series colours, used in series order (and cycled past the end): the Okabe–Ito
/// colour-blind-safe palette (Okabe & Ito 2008, "Color Universal Design"), yellow moved last
/// because it is faint on white.
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),   // blue
    (213, 94, 0),    // vermillion
    (0, 158, 115),   // bluish green
    (204, 121, 167), // reddish purple
    (230, 159, 0),   // orange
    (86, 180, 233),  // sky blue
    (0, 0, 0),       // black
    (240, 228, 66),  // yellow
];

/// Size in pixels of a single chart unless its `size` field says otherwise.
pub const DEFAULT_SIZE: (u32, u32) = (800, 560);

/// Size in pixels of one panel of a [`Figure`] unless its `panel_size` says otherwise.
pub const DEFAULT_PANEL_SIZE: (u32, u32) = (520, 400);

/// An x–y chart of one or more series with a legend.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// Caption above the chart.
    pub title: String,
    /// x-axis label, with its unit.
    pub x_label: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// The series, coloured by position.
    pub series: Vec<Series>,
    /// Highlighted points.
    pub markers: Vec<Marker>,
    /// Fixed x range; `None`: the range of the finite data with a 5 % margin.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; `None`: the range of the finite data with a 5 % margin.
    pub y_range: Option<(f64, f64)>,
    /// Image size in pixels (ignored for a panel of a [`Figure`]).
    pub size: (u32, u32),
}

impl Default for LineChart {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            series: Vec::new(),
            markers: Vec::new(),
            x_range: None,
            y_range: None,
            size: DEFAULT_SIZE,
        }
    }
}

impl LineChart {
    /// An empty chart with its title and axis labels.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    /// The chart with one more series.
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// The chart with one more highlighted point.
    pub fn with_marker(mut self, marker: Marker) -> Self {
        self.markers.push(marker);
        self
    }
}

/// Several [`LineChart`]s as panels of a grid, filled row by row, in one file.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Caption above the whole grid (empty: none).
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<LineChart>,
    /// Panels per row (at least 1); the number of rows follows.
    pub columns: usize,
    /// Size of one panel in pixels.
    pub panel_size: (u32, u32),
}

impl Default for Figure {
    fn default() -> Self {
        Self {
            title: String::new(),
            panels: Vec::new(),
            columns: 2,
            panel_size: DEFAULT_PANEL_SIZE,
        }
    }
}

impl Figure {
    /// A figure of `panels` with `columns` panels per row.
    pub fn new(title: impl Into<String>, columns: usize, panels: Vec<LineChart>) -> Self {
        Self {
            title: title.into(),
            panels,
            columns,
            ..Self::default()
        }
    }
}

/// A colour map of `z[row][col]`, row `i` at `y[i]`, column `j` at `x[j]` (cell centres;
/// the cell edges lie half-way between neighbours), with a colour bar (viridis). Non-finite
/// cells are drawn light grey.
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// Caption above the chart.
    pub title: String,
    /// x-axis label, with its unit.
    pub x_label: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// Colour-bar label, with its unit.
    pub colorbar_label: String,
    /// Column centres, strictly increasing.
    pub x: Vec<f64>,
    /// Row centres, strictly increasing.
    pub y: Vec<f64>,
    /// Values, `z[row][col]`: `y.len()` rows of `x.len()` values.
    pub z: Vec<Vec<f64>>,
    /// Fixed colour range; `None`: the range of the finite values.
    pub z_range: Option<(f64, f64)>,
    /// One label per column, written under its centre in place of numeric ticks ("Jan",
    /// "Feb", …); empty: numeric ticks.
    pub x_tick_labels: Vec<String>,
    /// Image size in pixels.
    pub size: (u32, u32),
}

impl Default for Heatmap {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            colorbar_label: String::new(),
            x: Vec::new(),
            y: Vec::new(),
            z: Vec::new(),
            z_range: None,
            x_tick_labels: Vec::new(),
            size: DEFAULT_SIZE,
        }
    }
}

/// Grouped bars: for each category one bar per group, groups coloured by position and named
/// in the legend. Non-finite values leave a gap.
#[derive(Debug, Clone, PartialEq)]
pub struct BarChart {
    /// Caption above the chart.
    pub title: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// Category names along the x axis.
    pub categories: Vec<String>,
    /// `(group name, one value per category)`.
    pub groups: Vec<(String, Vec<f64>)>,
    /// Image size in pixels.
    pub size: (u32, u32),
}

impl Default for BarChart {
    fn default() -> Self {
        Self {
            title: String::new(),
            y_label: String::new(),
            categories: Vec::new(),
            groups: Vec::new(),
            size: DEFAULT_SIZE,
        }
    }
}

/// A height grid as a shaded-relief image (elevation colours darkened by a hill shade lit
/// from the north-west, 45° above the horizon) with an elevation colour bar, overlaid
/// trajectories and markers. `x`, `y` and `z` should be in the same length unit (metres) for
/// the shading to follow the true slopes. The map is drawn to equal scale on both axes (the
/// plot area takes the map's aspect, centred in the image); its legend sits in a strip above
/// it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReliefMap {
    /// Caption above the map.
    pub title: String,
    /// x-axis label, with its unit.
    pub x_label: String,
    /// y-axis label, with its unit.
    pub y_label: String,
    /// Colour-bar label, with its unit.
    pub colorbar_label: String,
    /// Column centres, strictly increasing.
    pub x: Vec<f64>,
    /// Row centres, strictly increasing.
    pub y: Vec<f64>,
    /// Heights, `z[row][col]`: `y.len()` rows of `x.len()` values, at least 2×2.
    pub z: Vec<Vec<f64>>,
    /// Trajectories drawn over the map as lines (their `style` is honoured), coloured by
    /// position from [`PALETTE`] starting at vermillion, which stands out on the relief.
    pub paths: Vec<Series>,
    /// Highlighted points ("start", "goal").
    pub markers: Vec<Marker>,
    /// Image size in pixels.
    pub size: (u32, u32),
}

impl Default for ReliefMap {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            colorbar_label: String::new(),
            x: Vec::new(),
            y: Vec::new(),
            z: Vec::new(),
            paths: Vec::new(),
            markers: Vec::new(),
            size: DEFAULT_SIZE,
        }
    }
}

/// What every chart type can do: write itself to a file or give its SVG text.
pub trait Chart: common::Draw {
    /// Render to `path`; `.svg` or `.png` (case-insensitive) picks the backend, any other
    /// extension is an [`IoError::Plot`]. Written atomically.
    fn save(&self, path: &Path) -> Result<()> {
        common::save(self, path)
    }

    /// The chart as an SVG document.
    fn to_svg(&self) -> Result<String> {
        common::svg_string(self)
    }
}

macro_rules! chart_methods {
    ($($t:ty),*) => {$(
        impl Chart for $t {}
        impl $t {
            /// Render to `path`; `.svg` or `.png` (case-insensitive) picks the backend, any
            /// other extension is an [`IoError::Plot`]. Written atomically.
            pub fn save(&self, path: &Path) -> Result<()> {
                Chart::save(self, path)
            }

            /// The chart as an SVG document (for inline SVG in an HTML report).
            pub fn to_svg(&self) -> Result<String> {
                Chart::to_svg(self)
            }
        }
    )*};
}

chart_methods!(LineChart, Figure, Heatmap, BarChart, ReliefMap);

/// The panels of `chart` as drawn: plot areas, data ranges, legend boxes and data boxes in
/// image pixels (rendered to SVG and discarded).
pub fn layout<C: Chart>(chart: &C) -> Result<Vec<PanelLayout>> {
    common::layout(chart)
}

/// The error for a chart that cannot be drawn.
fn plot_error(path: &Path, message: impl Into<String>) -> IoError {
    IoError::Plot {
        path: path.to_path_buf(),
        message: message.into(),
    }
}
