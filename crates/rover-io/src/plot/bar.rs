//! Grouped bar charts.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::BarChart;
use super::common::{self, Draw, DrawResult, font, padded, pe};

/// Fraction of a category's width taken by its bars.
const FILL: f64 = 0.8;

impl Draw for BarChart {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn check(&self) -> DrawResult {
        if self.categories.is_empty() {
            return Err(format!("bar chart `{}` has no categories", self.title));
        }
        if self.groups.is_empty() {
            return Err(format!("bar chart `{}` has no groups", self.title));
        }
        let n = self.categories.len();
        if let Some((name, v)) = self.groups.iter().find(|(_, v)| v.len() != n) {
            return Err(format!(
                "group `{name}` has {} values but there are {n} categories",
                v.len()
            ));
        }
        if !self.groups.iter().flat_map(|(_, v)| v.iter()).any(|v| v.is_finite()) {
            return Err(format!("bar chart `{}` has no finite value", self.title));
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let n = self.categories.len();
        let values = self.groups.iter().flat_map(|(_, v)| v.iter().copied());
        let (lo, hi) = common::finite_min_max(values.chain([0.0])).unwrap_or((0.0, 1.0));
        let (mut y0, mut y1) = padded(lo, hi);
        // Bars stand on zero: no margin below a non-negative chart, none above a non-positive one.
        if lo >= 0.0 {
            y0 = 0.0;
        }
        if hi <= 0.0 {
            y1 = 0.0;
        }
        let body = common::titled(area, &self.title, 22)?;
        // The legend in a strip above the plot area, never over the bars.
        let entries: Vec<common::LegendEntry> = self
            .groups
            .iter()
            .enumerate()
            .map(|(g, (name, _))| common::LegendEntry {
                name: name.clone(),
                swatch: common::Swatch::Bar(common::color(g)),
            })
            .collect();
        let (legend, plot) = common::split_legend(&body, &entries, 12 + 70)?;
        let area = &plot;
        let mut chart = ChartBuilder::on(area)
            .margin(12)
            .margin_top(4)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5..n as f64 - 0.5, y0..y1)
            .map_err(pe)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(&self.y_label)
            .label_style(font(13))
            .axis_desc_style(font(15))
            .light_line_style(BLACK.mix(0.05))
            .bold_line_style(BLACK.mix(0.15))
            .draw()
            .map_err(pe)?;
        let width = FILL / self.groups.len() as f64;
        let mut bars = Vec::new();
        for (g, (_, vals)) in self.groups.iter().enumerate() {
            let color = common::color(g);
            let left = -0.5 * FILL + g as f64 * width;
            let rects: Vec<_> = vals
                .iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .map(|(i, &v)| ((i as f64 + left, 0.0), (i as f64 + left + 0.92 * width, v)))
                .collect();
            chart
                .draw_series(rects.iter().map(|&(a, b)| Rectangle::new([a, b], color.filled())))
                .map_err(pe)?;
            bars.extend(rects);
        }
        // Category names centred under their bars (the axis itself has no tick labels).
        let base = area.get_base_pixel();
        let style = font(14).pos(Pos::new(HPos::Center, VPos::Top));
        for (i, name) in self.categories.iter().enumerate() {
            let (px, py) = chart.backend_coord(&(i as f64, y0));
            area.draw(&Text::new(name.as_str(), (px - base.0, py - base.1 + 8), style.clone()))
                .map_err(pe)?;
        }
        if let Some((strip, layout)) = &legend {
            common::draw_legend_strip(strip, layout, &entries)?;
        }
        common::record_panel(&chart, "bar", &self.title, &[], &[], &bars);
        Ok(())
    }
}
