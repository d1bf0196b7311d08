use std::path::{Path, PathBuf};

use super::common::{self, Draw};
use super::*;

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rover-io-plot-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Render `chart` as SVG and PNG into a temporary directory and check both files.
fn renders_both<C: Chart>(chart: &C, name: &str, title: &str) {
    let dir = temp_dir(name);
    let svg = dir.join(format!("{name}.svg"));
    let png = dir.join(format!("{name}.PNG"));
    chart.save(&svg).unwrap();
    chart.save(&png).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"), "{name}: not an SVG document");
    assert!(text.contains(title), "{name}: SVG lacks the title `{title}`");
    let bytes = std::fs::read(&png).unwrap();
    assert!(bytes.len() > 1000, "{name}: PNG has only {} bytes", bytes.len());
    assert_eq!(bytes[..8], PNG_SIGNATURE, "{name}: no PNG signature");
    assert_eq!(
        chart.to_svg().unwrap(),
        text,
        "{name}: to_svg differs from the saved SVG"
    );
    // Nothing but the two outputs is left in the directory (no temporary files).
    let mut left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    left.sort();
    assert_eq!(left.len(), 2, "{name}: unexpected files {left:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn message(e: crate::IoError) -> String {
    match e {
        crate::IoError::Plot { message, .. } => message,
        other => panic!("expected IoError::Plot, got {other}"),
    }
}

fn slip_chart(title: &str) -> LineChart {
    let slip: Vec<f64> = (0..=20).map(|i| i as f64 * 0.04).collect();
    LineChart::new(title, "slip (-)", "DP/W (-)")
        .with_series(Series::new(
            "loose sand",
            slip.iter()
                .map(|&s| (s, 0.4 * (1.0 - (-6.0 * s).exp()) - 0.05))
                .collect(),
            Style::Line,
        ))
        .with_series(Series::new(
            "compacted sand",
            slip.iter()
                .map(|&s| (s, 0.5 * (1.0 - (-8.0 * s).exp()) - 0.03))
                .collect(),
            Style::LinePoints,
        ))
        .with_series(Series::new(
            "measured",
            vec![(0.1, 0.15), (0.2, 0.25), (f64::NAN, 0.3), (0.4, 0.33)],
            Style::Points,
        ))
        .with_series(Series::new(
            "model bound",
            vec![(0.0, 0.45), (0.8, 0.45)],
            Style::Dashed,
        ))
}

fn heatmap() -> Heatmap {
    let x: Vec<f64> = (0..30).map(|j| 0.1 + 0.01 * j as f64).collect();
    let y: Vec<f64> = (0..20).map(|i| 0.05 + 0.005 * i as f64).collect();
    let z = y
        .iter()
        .map(|&b| x.iter().map(|&r| r * r / b).collect::<Vec<_>>())
        .collect::<Vec<_>>();
    Heatmap {
        title: "Power over the design space".into(),
        x_label: "wheel radius (m)".into(),
        y_label: "wheel width (m)".into(),
        colorbar_label: "power (W)".into(),
        x,
        y,
        z,
        ..Heatmap::default()
    }
}

fn crater_dem(n: usize) -> ReliefMap {
    let h = 0.5;
    let c: Vec<f64> = (0..n).map(|k| k as f64 * h).collect();
    let mid = c[n - 1] / 2.0;
    let z = c
        .iter()
        .map(|&y| {
            c.iter()
                .map(|&x| {
                    let r = ((x - mid).powi(2) + (y - mid).powi(2)).sqrt() / (0.3 * c[n - 1]);
                    if r < 1.0 {
                        r * r - 0.8
                    } else {
                        0.2 * (-(r - 1.0) * 3.0).exp()
                    }
                })
                .collect()
        })
        .collect();
    ReliefMap {
        title: "Traverse over a crater".into(),
        x_label: "east (m)".into(),
        y_label: "north (m)".into(),
        colorbar_label: "height (m)".into(),
        x: c.clone(),
        y: c,
        z,
        paths: vec![Series::new(
            "planned path",
            (0..50).map(|k| (k as f64 * 0.4, 2.0 + 0.1 * k as f64)).collect(),
            Style::Line,
        )],
        markers: vec![Marker::new("start", (0.0, 2.0)), Marker::new("goal", (19.6, 6.9))],
        ..ReliefMap::default()
    }
}

fn bars() -> BarChart {
    BarChart {
        title: "Energy per sol".into(),
        y_label: "energy (Wh)".into(),
        categories: vec!["driving".into(), "heating".into(), "comms".into()],
        groups: vec![
            ("initial".into(), vec![120.0, 80.0, 30.0]),
            ("optimised".into(), vec![90.0, f64::NAN, 30.0]),
        ],
        ..BarChart::default()
    }
}

#[test]
fn line_chart_renders_to_svg_and_png() {
    renders_both(
        &slip_chart("Drawbar pull against slip"),
        "line",
        "Drawbar pull against slip",
    );
}

#[test]
fn pareto_scatter_with_named_markers_renders() {
    let front: Vec<(f64, f64)> = (1..40).map(|k| (k as f64, 100.0 / k as f64)).collect();
    let chart = LineChart::new("Pareto front", "mass (kg)", "energy (Wh)")
        .with_series(Series::new("front", front, Style::Points))
        .with_marker(Marker::new("initial design", (10.0, 20.0)))
        .with_marker(Marker::new("chosen design", (8.0, 12.5)))
        .with_marker(Marker::new("third", (20.0, 20.0)))
        .with_marker(Marker::new("fourth", (30.0, 20.0)));
    renders_both(&chart, "pareto", "Pareto front");
    let svg = chart.to_svg().unwrap();
    assert!(svg.contains("initial design") && svg.contains("chosen design"));
}

#[test]
fn figure_grid_renders() {
    let fig = Figure::new(
        "Wheel on loose sand",
        3,
        vec![
            slip_chart("DP/W"),
            slip_chart("Sinkage"),
            slip_chart("Torque"),
            slip_chart("Fourth"),
        ],
    );
    assert_eq!(
        Draw::size(&fig),
        (3 * DEFAULT_PANEL_SIZE.0, 2 * DEFAULT_PANEL_SIZE.1 + 44)
    );
    renders_both(&fig, "figure", "Wheel on loose sand");
    let svg = fig.to_svg().unwrap();
    for t in ["DP/W", "Sinkage", "Torque", "Fourth"] {
        assert!(svg.contains(t), "panel title {t} missing");
    }
}

#[test]
fn heatmap_renders_with_colour_bar() {
    let map = heatmap();
    renders_both(&map, "heatmap", "Power over the design space");
    assert!(map.to_svg().unwrap().contains("power (W)"));
}

#[test]
fn bar_chart_renders_with_category_names() {
    let chart = bars();
    renders_both(&chart, "bars", "Energy per sol");
    let svg = chart.to_svg().unwrap();
    for t in ["driving", "heating", "comms", "initial", "optimised"] {
        assert!(svg.contains(t), "{t} missing");
    }
}

#[test]
fn relief_map_renders_with_trajectory() {
    renders_both(&crater_dem(41), "relief", "Traverse over a crater");
}

#[test]
fn large_grid_is_block_averaged_to_a_bounded_svg() {
    // 1000×1000 cells drawn one rectangle each would give an SVG of ~100 MB.
    let svg = crater_dem(1000).to_svg().unwrap();
    let rects = svg.matches("<rect").count();
    assert!(rects <= 320 * 320 + 1000, "{rects} rectangles");
    assert!(rects >= 250 * 250, "{rects} rectangles: the map is missing");
}

#[test]
fn bad_extension_is_an_error_naming_it() {
    let dir = temp_dir("ext");
    for name in ["chart.pdf", "chart"] {
        let path = dir.join(name);
        let err = slip_chart("t").save(&path).unwrap_err();
        let text = err.to_string();
        assert!(text.contains(".svg") && text.contains(".png"), "{text}");
        assert!(text.contains(name), "{text}");
        assert!(!path.exists());
    }
}

#[test]
fn empty_data_is_an_error_not_a_panic() {
    let empty = LineChart::new("empty", "x", "y");
    assert!(message(empty.to_svg().unwrap_err()).contains("no finite data"));
    let nan = LineChart::new("nan", "x", "y").with_series(Series::new("s", vec![(f64::NAN, 1.0)], Style::Line));
    assert!(message(nan.to_svg().unwrap_err()).contains("no finite data"));
    assert!(message(Figure::new("f", 2, vec![]).to_svg().unwrap_err()).contains("no panels"));
    let fig = Figure::new("f", 2, vec![slip_chart("ok"), LineChart::new("bad", "x", "y")]);
    assert!(message(fig.to_svg().unwrap_err()).contains("panel 1"));
    assert!(message(Heatmap::default().to_svg().unwrap_err()).contains("x has 0 values"));
    assert!(message(BarChart::default().to_svg().unwrap_err()).contains("no categories"));
    assert!(message(ReliefMap::default().to_svg().unwrap_err()).contains("x has 0 values"));
    let dir = temp_dir("empty");
    let path = dir.join("empty.png");
    assert!(empty.save(&path).is_err());
    assert!(!path.exists());
}

#[test]
fn inconsistent_shapes_are_errors_naming_the_field() {
    let mut h = heatmap();
    h.z[3].pop();
    assert!(message(h.to_svg().unwrap_err()).contains("z[3] has 29 values but x has 30"));
    let mut h = heatmap();
    h.x[5] = h.x[4];
    assert!(message(h.to_svg().unwrap_err()).contains("strictly increasing"));
    let mut h = heatmap();
    h.z.pop();
    assert!(message(h.to_svg().unwrap_err()).contains("z has 19 rows but y has 20"));
    let mut h = heatmap();
    h.z = vec![vec![f64::NAN; 30]; 20];
    assert!(message(h.to_svg().unwrap_err()).contains("no finite z"));
    let mut b = bars();
    b.groups[1].1.pop();
    assert!(message(b.to_svg().unwrap_err()).contains("group `optimised` has 2 values but there are 3"));
    let mut c = slip_chart("t");
    c.x_range = Some((1.0, 1.0));
    assert!(message(c.to_svg().unwrap_err()).contains("x_range"));
    let mut c = slip_chart("t");
    c.y_range = Some((0.0, f64::INFINITY));
    assert!(message(c.to_svg().unwrap_err()).contains("y_range"));
    let mut r = crater_dem(10);
    r.y.truncate(1);
    assert!(message(r.to_svg().unwrap_err()).contains("needs at least 2"));
    let mut c = slip_chart("t");
    c.size = (10, 10);
    assert!(message(c.to_svg().unwrap_err()).contains("size 10x10"));
    assert!(message(Figure::new("f", 0, vec![slip_chart("a")]).to_svg().unwrap_err()).contains("columns"));
}

#[test]
fn single_point_and_constant_data_get_a_usable_range() {
    let one = LineChart::new("one point", "x", "y").with_series(Series::new("s", vec![(2.0, 3.0)], Style::Points));
    assert!(one.to_svg().unwrap().contains("one point"));
    let mut h = heatmap();
    h.z = vec![vec![1.5; 30]; 20];
    assert!(h.to_svg().is_ok());
    let mut h = heatmap();
    h.x = vec![1.0];
    h.y = vec![2.0];
    h.z = vec![vec![5.0]];
    assert!(h.to_svg().is_ok());
}

#[test]
fn explicit_ranges_are_used() {
    let mut c = slip_chart("ranged");
    c.x_range = Some((0.0, 2.0));
    c.y_range = Some((-1.0, 1.0));
    let svg = c.to_svg().unwrap();
    // Tick labels of the explicit x range reach 2.0 even though the data stop at 0.8.
    let labels: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .filter_map(|t| t.split('>').nth(1))
        .map(|t| t.split('<').next().unwrap_or("").trim())
        .collect();
    assert!(labels.contains(&"2.0"), "no tick label at x = 2 in {labels:?}");
    assert!(labels.contains(&"-1.0"), "no tick label at y = -1 in {labels:?}");
}

#[test]
fn finite_runs_break_lines_at_non_finite_points() {
    let runs = common::finite_runs(&[
        (0.0, 0.0),
        (1.0, 1.0),
        (f64::NAN, 2.0),
        (3.0, f64::INFINITY),
        (4.0, 4.0),
        (5.0, 5.0),
    ]);
    assert_eq!(runs, vec![vec![(0.0, 0.0), (1.0, 1.0)], vec![(4.0, 4.0), (5.0, 5.0)]]);
}

#[test]
fn cell_edges_lie_half_way_between_centres() {
    assert_eq!(common::cell_edges(&[0.0, 1.0, 3.0]), vec![-0.5, 0.5, 2.0, 4.0]);
    assert_eq!(common::cell_edges(&[2.0]), vec![1.5, 2.5]);
}

#[test]
fn hill_shade_of_a_plane_is_the_lambert_cosine() {
    // Plane z = a·x: normal (-a, 0, 1)/√(1+a²); sun from azimuth 315°, elevation 45°:
    // s = (sin315·cos45, cos315·cos45, sin45) = (-1/2, 1/2, 1/√2).
    let a: f64 = 0.5;
    let c = vec![0.0, 1.0, 2.0, 3.0];
    let map = ReliefMap {
        x: c.clone(),
        y: c.clone(),
        z: c.iter().map(|_| c.iter().map(|&x| a * x).collect()).collect(),
        ..ReliefMap::default()
    };
    let expected = (a * 0.5 + 0.5f64.sqrt()) / (1.0 + a * a).sqrt();
    for (i, j) in [(0, 0), (1, 2), (3, 3)] {
        let s = map.shade(i, j).unwrap();
        assert!((s - expected).abs() < 1e-12, "shade {s} vs {expected}");
    }
}

#[test]
fn output_directory_is_created() {
    let dir = temp_dir("nested");
    let path: &Path = &dir.join("a").join("b").join("chart.svg");
    slip_chart("nested").save(path).unwrap();
    assert!(path.exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Whether two pixel boxes share a pixel.
fn overlap(a: &PxRect, b: &PxRect) -> bool {
    a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3]
}

/// Every panel's legend box inside the image and over none of its data boxes; returns the
/// number of legends checked.
pub(crate) fn assert_legends_clear(what: &str, size: (u32, u32), panels: &[PanelLayout]) -> usize {
    let mut legends = 0;
    for p in panels {
        assert!(!p.kind.is_empty(), "{what}: a legend without its panel");
        assert!(!p.data.is_empty(), "{what}: panel `{}` recorded no data", p.title);
        if let Some(l) = &p.legend {
            legends += 1;
            assert!(
                l[0] >= 0 && l[1] >= 0 && l[2] < size.0 as i32 && l[3] < size.1 as i32,
                "{what}: legend {l:?} of `{}` leaves the {size:?} image",
                p.title
            );
            if let Some(d) = p.data.iter().find(|d| overlap(l, d)) {
                panic!("{what}: the legend {l:?} of `{}` covers data at {d:?}", p.title);
            }
        }
    }
    legends
}

/// Data everywhere: a chart whose series fill every corner of the plot (the case where no
/// corner of the plot is free for a legend) and one of every other kind.
#[test]
fn no_legend_covers_data_in_any_chart_type() {
    let everywhere: Vec<(f64, f64)> = (0..400).map(|k| ((k % 20) as f64, (k / 20) as f64)).collect();
    let crowded = LineChart::new("Points everywhere", "x", "y")
        .with_series(Series::new("grid", everywhere, Style::Points))
        .with_series(Series::new("diagonal", vec![(0.0, 0.0), (19.0, 19.0)], Style::Line))
        .with_series(Series::new(
            "anti-diagonal",
            vec![(0.0, 19.0), (19.0, 0.0)],
            Style::Dashed,
        ))
        .with_marker(Marker::new("corner", (19.0, 19.0)));
    let figure = Figure::new(
        "Panels",
        2,
        vec![slip_chart("left"), crowded.clone(), slip_chart("third")],
    );
    let tall_bars = BarChart {
        groups: vec![
            ("initial".into(), vec![120.0, 118.0, 119.0]),
            ("optimised".into(), vec![121.0, 117.0, 120.0]),
            ("a third, with a long name".into(), vec![119.0, 120.0, 118.0]),
        ],
        ..bars()
    };
    let mut checked = 0;
    let size = crowded.size;
    checked += assert_legends_clear("line", size, &layout(&crowded).unwrap());
    checked += assert_legends_clear("figure", figure.size(), &layout(&figure).unwrap());
    checked += assert_legends_clear("bars", size, &layout(&tall_bars).unwrap());
    checked += assert_legends_clear("relief", size, &layout(&crater_dem(41)).unwrap());
    assert_legends_clear("heatmap", size, &layout(&heatmap()).unwrap());
    assert_eq!(checked, 6, "every chart with names has its legend");
}

/// Many long names wrap onto several rows, all above the plot.
#[test]
fn a_long_legend_wraps_and_stays_off_the_data() {
    let mut chart = LineChart::new("Many series", "x", "y");
    for k in 0..9 {
        chart.series.push(Series::new(
            format!("series number {k} with a long name"),
            vec![(0.0, k as f64), (1.0, k as f64 + 1.0)],
            Style::Line,
        ));
    }
    let panels = layout(&chart).unwrap();
    assert_legends_clear("long legend", chart.size, &panels);
    let l = panels[0].legend.unwrap();
    assert!(l[3] - l[1] > 40, "nine long names need more than one row: {l:?}");
    assert!(l[3] < panels[0].plot_area[1], "the legend sits above the plot area");
}

/// A 30 m × 4 m map in a squarish image: a metre is as many pixels across as up.
#[test]
fn relief_maps_are_drawn_to_equal_scale() {
    for (nx, ny, dx) in [(61, 9, 0.5), (9, 61, 0.5), (41, 41, 0.5)] {
        let x: Vec<f64> = (0..nx).map(|k| k as f64 * dx).collect();
        let y: Vec<f64> = (0..ny).map(|k| k as f64 * dx).collect();
        let z = y
            .iter()
            .map(|&b| x.iter().map(|&a| 0.01 * (a + b).sin()).collect())
            .collect();
        let map = ReliefMap {
            title: "map".into(),
            x,
            y,
            z,
            ..ReliefMap::default()
        };
        let p = &layout(&map).unwrap()[0];
        let a = p.plot_area;
        let (w, h) = (f64::from(a[2] - a[0] + 1), f64::from(a[3] - a[1] + 1));
        let (sx, sy) = (w / (p.range[1] - p.range[0]), h / (p.range[3] - p.range[2]));
        assert!(
            (sx - sy).abs() <= 2.0 / (p.range[1] - p.range[0]).min(p.range[3] - p.range[2]),
            "{nx}×{ny}: {sx} px/m across, {sy} px/m up"
        );
    }
}

#[test]
fn heatmap_tick_labels_replace_the_numeric_ticks() {
    let months: Vec<f64> = (1..=12).map(f64::from).collect();
    let map = Heatmap {
        title: "map".into(),
        x: months.clone(),
        y: vec![-60.0, 60.0],
        z: vec![
            months.iter().map(|m| 100.0 * m).collect(),
            months.iter().map(|m| 50.0 * m).collect(),
        ],
        x_tick_labels: [
            "Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec",
        ]
        .map(String::from)
        .to_vec(),
        ..Heatmap::default()
    };
    let svg = map.to_svg().unwrap();
    // The text of an SVG <text> element sits on a line of its own.
    let texts: Vec<&str> = svg.lines().map(str::trim).collect();
    for m in ["Jan", "Jun", "Dec"] {
        assert!(texts.contains(&m), "no {m} label");
    }
    for n in ["2", "2.0", "4.0", "6.0", "10.0"] {
        assert!(!texts.contains(&n), "a numeric month tick {n} is left");
    }
    let bad = Heatmap {
        x_tick_labels: vec!["Jan".into()],
        ..map
    };
    assert!(message(bad.to_svg().unwrap_err()).contains("x_tick_labels has 1 labels"));
}

/// plotters 0.3.7 dropped each glyph's left side bearing in bitmaps, so a colon sat against
/// the digit before it: "20: 24". The PNG backend keeps the bearing: the gaps either side of
/// the colon in "0:0" are equal to a pixel.
#[test]
fn png_text_keeps_the_left_side_bearing_of_colons() {
    use plotters::prelude::IntoDrawingArea;
    common::ensure_font().unwrap();
    let (w, h) = (200u32, 80u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root =
            common::PngBackend(plotters::prelude::BitMapBackend::with_buffer(&mut buf, (w, h))).into_drawing_area();
        root.draw(&plotters::prelude::Text::new("0:0", (20, 20), common::font(40)))
            .unwrap();
        root.present().unwrap();
    }
    let inked: Vec<bool> = (0..w as usize)
        .map(|x| (0..h as usize).any(|y| buf[(y * w as usize + x) * 3] < 128))
        .collect();
    // Runs of inked and blank columns: digit, gap, colon, gap, digit.
    let mut runs: Vec<(bool, usize)> = Vec::new();
    for &c in &inked {
        match runs.last_mut() {
            Some((v, n)) if *v == c => *n += 1,
            _ => runs.push((c, 1)),
        }
    }
    let ink: Vec<usize> = runs.iter().enumerate().filter(|(_, r)| r.0).map(|(i, _)| i).collect();
    assert_eq!(ink.len(), 3, "three glyphs: {runs:?}");
    let (gap1, gap2) = (runs[ink[0] + 1].1, runs[ink[1] + 1].1);
    assert!(gap1.abs_diff(gap2) <= 1, "gaps beside the colon: {gap1} and {gap2} px");
}

#[test]
fn regression_a_marker_label_at_the_right_edge_stays_inside_the_plot() {
    // The seed's reported point lay at the right edge of the Pareto plot and its label was
    // cut off by the image border.
    let c = LineChart::new("front", "x", "y")
        .with_series(Series::new("front", vec![(0.0, 0.0), (1.0, 1.0)], Style::Points))
        .with_marker(Marker::new("a rather long marker label at the edge", (1.0, 1.0)))
        .with_marker(Marker::new("another long label close to it", (0.98, 0.97)));
    let (svg, panels) = common::with_recording(|| c.to_svg());
    svg.unwrap();
    let p = &panels[0];
    assert_eq!(p.labels.len(), 2);
    let a = p.plot_area;
    for l in &p.labels {
        assert!(
            l[0] >= a[0] && l[1] >= a[1] && l[2] <= a[2] && l[3] <= a[3],
            "label {l:?} outside {a:?}"
        );
    }
    let (l, m) = (p.labels[0], p.labels[1]);
    assert!(
        l[2] < m[0] || m[2] < l[0] || l[3] < m[1] || m[3] < l[1],
        "labels {l:?} and {m:?} overlap"
    );
}

#[test]
fn regression_tick_labels_of_a_tiny_span_are_not_all_zero() {
    // The trajectory panels printed "-0.0 … 0.0" along a cross-track axis of ±0.3 µm in mm.
    let f = common::tick_formatter((-3e-4, 3e-4));
    let ticks: Vec<String> = [-3e-4, -1.5e-4, 0.0, 1.5e-4, 3e-4].iter().map(&f).collect();
    let mut unique = ticks.clone();
    unique.dedup();
    assert_eq!(unique.len(), ticks.len(), "{ticks:?}");
    assert_eq!(f(&0.0), "0.00000");
    let g = common::tick_formatter((0.0, 30.0));
    assert_eq!((g(&0.0), g(&25.0)), ("0".to_string(), "25".to_string()));
    assert_eq!(common::tick_formatter((-0.5, 0.5))(&-0.0), "0.0", "no negative zero");
}
