//! Line charts and grids of line charts.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{self, Draw, DrawResult, check_range, finite, font, padded, pe};
use super::{Figure, LineChart};

impl LineChart {
    /// The x and y ranges drawn: explicit ranges as given, others from the finite points and
    /// markers with a 5 % margin. `None` if there is no finite point at all.
    fn ranges(&self) -> Option<((f64, f64), (f64, f64))> {
        let points = || {
            self.series
                .iter()
                .flat_map(|s| s.points.iter())
                .chain(self.markers.iter().map(|m| &m.point))
                .filter(|p| finite(p))
        };
        let x = common::finite_min_max(points().map(|p| p.0))?;
        let y = common::finite_min_max(points().map(|p| p.1))?;
        Some((
            self.x_range.unwrap_or_else(|| padded(x.0, x.1)),
            self.y_range.unwrap_or_else(|| padded(y.0, y.1)),
        ))
    }

    fn check_data(&self) -> DrawResult {
        check_range("x_range", self.x_range)?;
        check_range("y_range", self.y_range)?;
        if self.ranges().is_none() {
            return Err(format!(
                "chart `{}` has no finite data point ({} series, {} markers)",
                self.title,
                self.series.len(),
                self.markers.len()
            ));
        }
        Ok(())
    }

    fn draw_panel<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let Some((xr, yr)) = self.ranges() else {
            return Err(format!("chart `{}` has no finite data point", self.title));
        };
        let (w, _) = area.dim_in_pixel();
        let title_size = if w < 600 { 18 } else { 22 };
        let body = common::titled(area, &self.title, title_size)?;
        // The legend in a strip above the plot area, never over the data.
        let entries = common::series_entries(&self.series, &self.markers, 0, 2);
        let (legend, plot) = common::split_legend(&body, &entries, 12 + 70)?;
        let mut chart = ChartBuilder::on(&plot)
            .margin(12)
            .margin_top(if legend.is_some() { 4 } else { 12 })
            .x_label_area_size(48)
            .y_label_area_size(70)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(pe)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_label_formatter(&common::tick_formatter(xr))
            .y_label_formatter(&common::tick_formatter(yr))
            .label_style(font(13))
            .axis_desc_style(font(15))
            .light_line_style(BLACK.mix(0.05))
            .bold_line_style(BLACK.mix(0.15))
            .draw()
            .map_err(pe)?;
        // Points outside an explicit range are clipped by the plotting area.
        for (i, s) in self.series.iter().enumerate() {
            common::draw_series(&mut chart, s, common::color(i), 2)?;
        }
        common::draw_markers(&mut chart, &self.markers, &self.series, 2)?;
        if let Some((strip, layout)) = &legend {
            common::draw_legend_strip(strip, layout, &entries)?;
        }
        let (points, lines) = common::series_boxes(&self.series, &self.markers, 2);
        common::record_panel(&chart, "line", &self.title, &points, &lines, &[]);
        Ok(())
    }
}

impl Draw for LineChart {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn check(&self) -> DrawResult {
        self.check_data()
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        self.draw_panel(area)
    }
}

impl Figure {
    fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.columns.max(1))
    }

    fn title_height(&self) -> u32 {
        if self.title.is_empty() { 0 } else { 44 }
    }
}

impl Draw for Figure {
    fn size(&self) -> (u32, u32) {
        let cols = self.columns.clamp(1, self.panels.len().max(1)) as u32;
        let rows = self.rows().max(1) as u32;
        (
            self.panel_size.0.saturating_mul(cols),
            self.panel_size
                .1
                .saturating_mul(rows)
                .saturating_add(self.title_height()),
        )
    }

    fn check(&self) -> DrawResult {
        if self.columns == 0 {
            return Err("columns = 0 must be at least 1".into());
        }
        if self.panels.is_empty() {
            return Err(format!("figure `{}` has no panels", self.title));
        }
        for (i, p) in self.panels.iter().enumerate() {
            p.check_data().map_err(|m| format!("panel {i}: {m}"))?;
        }
        Ok(())
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let body = if self.title.is_empty() {
            area.clone()
        } else {
            area.titled(&self.title, font(26)).map_err(pe)?
        };
        let cols = self.columns.clamp(1, self.panels.len());
        let cells = body.split_evenly((self.rows(), cols));
        for (panel, cell) in self.panels.iter().zip(cells.iter()) {
            panel.draw_panel(cell)?;
        }
        Ok(())
    }
}
