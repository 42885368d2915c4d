//! SVG figures for the CLI: transfer functions (like the thesis's Figs. 4.1-4.3), operator-point
//! PSDs with the wheel lines as markers, metrics against speed, stacked panels sharing a time
//! axis (measured against predicted running rms, one panel per axis), and grouped bar charts of
//! the parametric study (like Figs. 5.1-5.17).
//!
//! Plots are drawn with `plotters`' SVG backend into memory and written through
//! [`crate::limits::write::replace`] (a failed write keeps the previous figure); every axis
//! carries its quantity and unit, log axes are used where the thesis uses them, and every
//! series has a legend entry.

use plotters::coord::combinators::IntoLogRange;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

#[derive(Debug, thiserror::Error)]
#[error("cannot draw {path}: {message}")]
pub struct PlotError {
    pub path: String,
    pub message: String,
}

/// One named curve.
pub struct Series<'a> {
    pub name: String,
    pub x: &'a [f64],
    pub y: &'a [f64],
}

/// Markers (e.g. wheel lines, mode crossings) drawn over the curves.
pub struct Markers {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// Axis scales and labels of a figure.
pub struct Figure<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub log_x: bool,
    pub log_y: bool,
}

fn err(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Draws with `draw` on an SVG canvas of `size` and writes the SVG to `path`.
fn render(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(path, e))?;
        draw(&root)?;
        root.present().map_err(|e| err(path, e))?;
    }
    crate::limits::write::replace(path, svg.as_bytes()).map_err(|e| err(path, e))
}

fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (1e-6, 1.0);
    }
    if log {
        (lo / 1.5, hi * 1.5)
    } else {
        let pad = 0.05 * (hi - lo).max(1e-12);
        (lo - pad, hi + pad)
    }
}

const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// A tick label short enough to read: plain between 0.01 and 10⁴, else like `1e-6`.
fn tick(v: &f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (0.01..1e4).contains(&a) {
        let text = format!("{v:.3}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{v:.0e}")
    }
}

/// Draws `series` (and `markers`) into an SVG file.
pub fn line_plot(
    path: &Path,
    figure: &Figure<'_>,
    series: &[Series<'_>],
    markers: &[Markers],
) -> Result<(), PlotError> {
    render(path, (960, 640), |root| {
        draw_scaled(root, figure, series, markers).map_err(|e| err(path, e))
    })
}

/// One panel of [`panels_plot`]: its axes and curves.
pub struct Panel<'a> {
    pub figure: Figure<'a>,
    pub series: Vec<Series<'a>>,
}

/// Draws `panels` stacked top to bottom into one SVG file.
pub fn panels_plot(path: &Path, panels: &[Panel<'_>]) -> Result<(), PlotError> {
    let rows = panels.len().max(1);
    let height = u32::try_from(360 * rows).unwrap_or(u32::MAX);
    render(path, (960, height), |root| {
        for (area, panel) in root.split_evenly((rows, 1)).iter().zip(panels) {
            draw_scaled(area, &panel.figure, &panel.series, &[]).map_err(|e| err(path, e))?;
        }
        Ok(())
    })
}

/// [`draw`] with the ranges of the data and the figure's scales.
fn draw_scaled<'b>(
    root: &Area<'b>,
    figure: &Figure<'_>,
    series: &[Series<'_>],
    markers: &[Markers],
) -> Result<(), Box<dyn std::error::Error + 'b>> {
    let xs = series.iter().flat_map(|s| s.x.iter().copied());
    let ys = series
        .iter()
        .flat_map(|s| s.y.iter().copied())
        .chain(markers.iter().flat_map(|m| m.points.iter().map(|p| p.1)));
    let x_range = range(xs, figure.log_x);
    let y_range = range(ys, figure.log_y);
    match (figure.log_x, figure.log_y) {
        (true, true) => draw(
            root,
            figure,
            (x_range.0..x_range.1).log_scale(),
            (y_range.0..y_range.1).log_scale(),
            series,
            markers,
        ),
        (true, false) => draw(
            root,
            figure,
            (x_range.0..x_range.1).log_scale(),
            y_range.0..y_range.1,
            series,
            markers,
        ),
        (false, true) => draw(
            root,
            figure,
            x_range.0..x_range.1,
            (y_range.0..y_range.1).log_scale(),
            series,
            markers,
        ),
        (false, false) => draw(
            root,
            figure,
            x_range.0..x_range.1,
            y_range.0..y_range.1,
            series,
            markers,
        ),
    }
}

type Area<'b> = DrawingArea<SVGBackend<'b>, plotters::coord::Shift>;

fn draw<'b, X, Y>(
    root: &Area<'b>,
    figure: &Figure<'_>,
    x: X,
    y: Y,
    series: &[Series<'_>],
    markers: &[Markers],
) -> Result<(), Box<dyn std::error::Error + 'b>>
where
    X: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    Y: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
    X::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
    Y::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(root)
        .caption(figure.title, ("sans-serif", 24))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .x_desc(figure.x_label)
        .y_desc(figure.y_label)
        .x_labels(12)
        .y_labels(10)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 15))
        .draw()?;
    for (i, s) in series.iter().enumerate() {
        let colour = COLOURS[i % COLOURS.len()];
        let points =
            s.x.iter()
                .zip(s.y)
                .filter(|(a, b)| a.is_finite() && b.is_finite() && (!figure.log_y || **b > 0.0))
                .map(|(a, b)| (*a, *b));
        chart
            .draw_series(LineSeries::new(points, colour.stroke_width(2)))?
            .label(s.name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    for (i, m) in markers.iter().enumerate() {
        let colour = COLOURS[(series.len() + i) % COLOURS.len()];
        let points = m
            .points
            .iter()
            .filter(|p| p.0.is_finite() && p.1.is_finite() && (!figure.log_y || p.1 > 0.0))
            .copied();
        chart
            .draw_series(points.map(move |p| TriangleMarker::new(p, 7, colour.filled())))?
            .label(m.name.clone())
            .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, colour.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .draw()?;
    Ok(())
}

/// One panel of a grouped bar chart: one bar per series in each group.
pub struct BarPanel {
    pub title: String,
    /// Quantity and unit of the y axis.
    pub y_label: String,
    /// The group labels along x (wrapped at spaces to fit).
    pub groups: Vec<String>,
    /// `values[g][s]`: series `s` in group `g`; NaN leaves a gap.
    pub values: Vec<Vec<f64>>,
}

/// A figure of bar-chart panels sharing one legend.
pub struct BarChart<'a> {
    pub title: &'a str,
    /// Legend names of the series (e.g. "80 %", "100 %", "120 %").
    pub series: &'a [String],
    pub panels: &'a [BarPanel],
    /// Panels per row.
    pub columns: usize,
    /// Write each bar's value above it.
    pub value_labels: bool,
    /// Pixel size of one panel.
    pub panel_size: (u32, u32),
}

const LEGEND_HEIGHT: i32 = 34;

/// Draws a grouped bar chart (bars from zero, so negative values go down) into an SVG file.
pub fn bar_chart(path: &Path, chart: &BarChart<'_>) -> Result<(), PlotError> {
    let columns = chart.columns.max(1);
    let rows = chart.panels.len().div_ceil(columns).max(1);
    let (pw, ph) = chart.panel_size;
    let size = (
        pw * columns as u32,
        ph * rows as u32 + 40 + LEGEND_HEIGHT as u32,
    );
    render(path, size, |root| {
        let body = root
            .titled(chart.title, ("sans-serif", 22))
            .map_err(|e| err(path, e))?;
        let (legend, body) = body.split_vertically(LEGEND_HEIGHT);
        draw_bar_legend(&legend, chart.series).map_err(|e| err(path, e))?;
        let areas = body.split_evenly((rows, columns));
        for (panel, area) in chart.panels.iter().zip(&areas) {
            draw_bar_panel(area, panel, chart.series.len(), chart.value_labels)
                .map_err(|e| err(path, e))?;
        }
        Ok(())
    })
}

fn draw_bar_legend<'b>(
    area: &Area<'b>,
    series: &[String],
) -> Result<(), Box<dyn std::error::Error + 'b>> {
    let font = ("sans-serif", 15).into_font();
    let mut x = 24;
    for (s, name) in series.iter().enumerate() {
        let colour = COLOURS[s % COLOURS.len()];
        area.draw(&Rectangle::new([(x, 10), (x + 18, 26)], colour.filled()))?;
        area.draw(&Text::new(name.clone(), (x + 24, 11), font.clone()))?;
        x += 40 + 9 * name.chars().count() as i32;
    }
    Ok(())
}

/// Splits a label at spaces into lines of at most `width` characters.
fn wrap(label: &str, width: usize) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in label.split_whitespace() {
        match lines.last_mut() {
            Some(line) if line.chars().count() + 1 + word.chars().count() <= width => {
                line.push(' ');
                line.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// Three significant digits, without exponent for everyday magnitudes.
fn short(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e4).contains(&a) {
        format!("{v:.2e}")
    } else {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    }
}

fn draw_bar_panel<'b>(
    area: &Area<'b>,
    panel: &BarPanel,
    n_series: usize,
    value_labels: bool,
) -> Result<(), Box<dyn std::error::Error + 'b>> {
    let n = panel.groups.len().max(1);
    let finite = || {
        panel
            .values
            .iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
    };
    let lo = finite().fold(0.0_f64, f64::min);
    let hi = finite().fold(0.0_f64, f64::max);
    let span = (hi - lo).max(1e-12);
    let y_range = (
        if lo < 0.0 { lo - 0.12 * span } else { 0.0 },
        if hi > 0.0 { hi + 0.12 * span } else { 0.0 },
    );
    let (pixel_w, _) = area.dim_in_pixel();
    let chars = ((pixel_w as f64 - 100.0) / n as f64 / 7.5).max(4.0) as usize;
    let wrapped: Vec<Vec<String>> = panel.groups.iter().map(|g| wrap(g, chars)).collect();
    let lines = wrapped.iter().map(Vec::len).max().unwrap_or(1) as u32;
    let mut chart = ChartBuilder::on(area)
        .caption(panel.title.as_str(), ("sans-serif", 17))
        .margin(10)
        .x_label_area_size(14 + 15 * lines)
        .y_label_area_size(72)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), y_range.0..y_range.1)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .light_line_style(WHITE.mix(0.0))
        .x_labels(0)
        .x_label_formatter(&|_| String::new())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 13))
        .draw()?;
    let width = 0.8 / n_series.max(1) as f64;
    for s in 0..n_series {
        let colour = COLOURS[s % COLOURS.len()];
        let bars = panel.values.iter().enumerate().filter_map(move |(g, row)| {
            let v = *row.get(s)?;
            v.is_finite().then(|| {
                let x0 = g as f64 - 0.4 + s as f64 * width;
                Rectangle::new([(x0, 0.0), (x0 + width * 0.92, v)], colour.filled())
            })
        });
        chart.draw_series(bars)?;
        if value_labels {
            let font = TextStyle::from(("sans-serif", 10).into_font());
            let texts = panel.values.iter().enumerate().filter_map(|(g, row)| {
                let v = *row.get(s)?;
                v.is_finite().then(|| {
                    let x = g as f64 - 0.4 + (s as f64 + 0.46) * width;
                    let pos = if v >= 0.0 {
                        Pos::new(HPos::Center, VPos::Bottom)
                    } else {
                        Pos::new(HPos::Center, VPos::Top)
                    };
                    Text::new(short(v), (x, v), font.clone().pos(pos))
                })
            });
            chart.draw_series(texts)?;
        }
    }
    if y_range.0 < 0.0 {
        chart.draw_series(LineSeries::new(
            [(-0.5, 0.0), (n as f64 - 0.5, 0.0)],
            BLACK.stroke_width(1),
        ))?;
    }
    // Group labels under the axis, in panel pixels.
    let base = area.get_base_pixel();
    let font =
        TextStyle::from(("sans-serif", 13).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
    for (g, lines) in wrapped.iter().enumerate() {
        let (px, py) = chart.backend_coord(&(g as f64, y_range.0));
        for (k, line) in lines.iter().enumerate() {
            area.draw(&Text::new(
                line.clone(),
                (px - base.0, py - base.1 + 6 + 15 * k as i32),
                font.clone(),
            ))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_and_formats() {
        assert_eq!(
            wrap("elastomeric spring stiffness", 12),
            ["elastomeric", "spring", "stiffness"]
        );
        assert_eq!(wrap("car mass", 12), ["car mass"]);
        assert_eq!(short(0.6264), "0.626");
        assert_eq!(short(-12.34), "-12.3");
        assert_eq!(short(0.0157), "0.0157");
    }

    #[test]
    fn draws_a_bar_chart() {
        let dir = std::env::temp_dir().join(format!("metro_ride_bars_{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("bars.svg");
        let series = ["80 %".to_string(), "100 %".into(), "120 %".into()];
        let panels = [BarPanel {
            title: "vertical".into(),
            y_label: "rms acceleration (m/s²)".into(),
            groups: vec!["overall".into(), "weighted".into(), "band".into()],
            values: vec![
                vec![0.5, 0.6, 0.7],
                vec![0.4, -0.2, f64::NAN],
                vec![0.1, 0.2, 0.3],
            ],
        }];
        bar_chart(
            &path,
            &BarChart {
                title: "test",
                series: &series,
                panels: &panels,
                columns: 1,
                value_labels: true,
                panel_size: (480, 360),
            },
        )
        .expect("draws");
        let svg = std::fs::read_to_string(&path).expect("written");
        assert!(svg.contains("rms acceleration (m/s²)"));
        assert!(svg.contains("weighted") && svg.contains("120 %"));
        assert!(svg.contains("0.600"));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
