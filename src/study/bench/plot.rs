//! The bench plot (`vesaray bench --plot`), drawn with plotters' bitmap
//! backend: one panel per scene, median run time (log scale) against
//! error, one marker shape and colour per path in a fixed order, every
//! point labelled with its path and time, points of equal error joined by
//! a dashed line, the legend beside the panels.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{Measurement, BENCH_PATHS, PLOT_COLORS};
use crate::paths::engine::TracePath;
use crate::study::font::{self, FontError, FAMILY};

/// Width of the legend column at the right, pixels.
const LEGEND_WIDTH: u32 = 130;

/// Added to every error before its logarithm is taken: the `f64` rows,
/// identical to the reference, sit on this floor.
pub const ERROR_FLOOR: f64 = 1e-4;

/// Why the plot could not be drawn.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The compiled-in font.
    #[error(transparent)]
    Font(#[from] FontError),
    /// plotters failed to draw.
    #[error("drawing the plot: {0}")]
    Draw(String),
}

fn draw_error<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// A path's colour.
fn color(path: Option<TracePath>) -> RGBColor {
    let [r, g, b] = path
        .and_then(|p| BENCH_PATHS.iter().position(|&q| q == p))
        .map_or([0, 0, 0], |k| PLOT_COLORS[k]);
    RGBColor(r, g, b)
}

/// Draws the marker of `path` centred at pixel `at` of `area`.
fn draw_marker(
    area: &DrawingArea<BitMapBackend, Shift>,
    path: Option<TracePath>,
    at: (i32, i32),
) -> Result<(), PlotError> {
    let c = color(path);
    let fill = c.filled();
    let shape = EmptyElement::at(at);
    match path {
        Some(TracePath::Plain | TracePath::F64Plain) | None => {
            area.draw(&(shape + Circle::new((0, 0), 5, fill)))
        }
        Some(TracePath::Fast) => area.draw(&(shape + TriangleMarker::new((0, 0), 7, fill))),
        Some(TracePath::Robust) => area.draw(&(shape + Cross::new((0, 0), 5, c.stroke_width(2)))),
        Some(TracePath::F64) => area.draw(&(shape + Rectangle::new([(-4, -4), (4, 4)], fill))),
    }
    .map_err(draw_error)
}

/// The range of `v` on a log axis, padded by a fraction of a decade.
fn log_range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite() && *x > 0.0)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        });
    if !(lo.is_finite() && hi.is_finite()) {
        return (1e-3, 1.0);
    }
    (lo / 10f64.powf(0.15), hi * 10f64.powf(0.15))
}

/// A time in seconds as an axis label: `5 ms`, `0.3 s`, `20 s`.
fn time_label(s: &f64) -> String {
    if *s < 1.0 {
        format!("{} ms", round3(s * 1e3))
    } else {
        format!("{} s", round3(*s))
    }
}

/// `v` to three significant digits, without trailing zeros.
fn round3(v: f64) -> String {
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The height of a label, pixels.
const LABEL_LINE: i32 = 15;

/// Places names beside points: each `(name, point, text width)` gets the
/// top-left corner of its text, right of the point (left of it where it
/// would pass `right`), moved down a line at a time past every name
/// already placed that it would overlap; names are placed top to bottom.
pub fn place_labels(
    mut labels: Vec<(String, (i32, i32), i32)>,
    line: i32,
    right: i32,
) -> Vec<(String, (i32, i32))> {
    labels.sort_by_key(|(_, (x, y), _)| (*y, *x));
    let mut placed: Vec<(i32, i32, i32)> = Vec::new(); // x0, x1, y
    let mut out = Vec::new();
    for (name, (x, y), width) in labels {
        let mut x0 = x + 9;
        if x0 + width > right - 4 {
            x0 = x - 9 - width;
        }
        let mut ty = y - line / 2;
        while placed
            .iter()
            .any(|&(a, b, py)| x0 < b && a < x0 + width && (ty - py).abs() < line)
        {
            ty += line;
        }
        placed.push((x0, x0 + width, ty));
        out.push((name, (x0, ty)));
    }
    out
}

/// The size of one scene's panel, pixels.
pub const PANEL_SIZE: (u32, u32) = (440, 300);

/// Panels side by side, at most.
const COLUMNS: u32 = 2;

/// Panels side by side for `scenes` panels.
fn columns(scenes: usize) -> u32 {
    (scenes as u32).clamp(1, COLUMNS)
}

/// The height of the title row, pixels.
const TITLE_HEIGHT: u32 = 40;

/// The plot's size for `scenes` panels: two panels a row, the
/// title above, the legend at the right.
pub fn plot_size(scenes: usize) -> (u32, u32) {
    let rows = (scenes as u32).div_ceil(columns(scenes)).max(1);
    (
        columns(scenes) * PANEL_SIZE.0 + LEGEND_WIDTH,
        TITLE_HEIGHT + rows * PANEL_SIZE.1,
    )
}

/// The scenes of `ms`, in the order measured.
fn scenes(ms: &[Measurement]) -> Vec<&str> {
    let mut scenes: Vec<&str> = Vec::new();
    for m in ms {
        if !scenes.contains(&m.scene.as_str()) {
            scenes.push(&m.scene);
        }
    }
    scenes
}

/// Draws the plot of `ms` (R, G, B, [`plot_size`]): one panel per scene,
/// its paths' median run times (log scale, the scene's own range) against
/// their error (log scale, the same range in every panel), every point
/// labelled with its path and time, and points of equal error (plain and
/// fast give the same bytes) joined by a dashed line.
pub fn plot(ms: &[Measurement]) -> Result<image::RgbImage, PlotError> {
    font::register()?;
    let names = scenes(ms);
    let (w, h) = plot_size(names.len());
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let (charts, legend_area) = root.split_horizontally(w - LEGEND_WIDTH);
        let (title, panels) = charts.split_vertically(TITLE_HEIGHT);
        title
            .draw(&Text::new(
                "vesaray bench: median run time against error, one panel per scene",
                (12, 12),
                TextStyle::from((FAMILY, 18).into_font()).color(&BLACK),
            ))
            .map_err(draw_error)?;
        let errors = log_range(ms.iter().map(|m| ERROR_FLOOR + m.mean_abs_diff));
        let columns = columns(names.len());
        let rows = (names.len() as u32).div_ceil(columns).max(1) as usize;
        let cells = panels.split_evenly((rows, columns as usize));
        for (scene, cell) in names.iter().zip(cells.iter()) {
            let of_scene: Vec<&Measurement> = ms.iter().filter(|m| m.scene == *scene).collect();
            draw_panel(cell, scene, &of_scene, errors)?;
        }
        draw_legend(&legend_area)?;
        root.present().map_err(draw_error)?;
    }
    image::RgbImage::from_raw(w, h, buf).ok_or_else(|| PlotError::Draw("buffer size".into()))
}

/// One scene's panel: its points, labelled, on a log-log chart.
fn draw_panel(
    area: &DrawingArea<BitMapBackend, Shift>,
    scene: &str,
    ms: &[&Measurement],
    (e0, e1): (f64, f64),
) -> Result<(), PlotError> {
    let (t0, t1) = log_range(ms.iter().map(|m| m.median_s.max(1e-6)));
    // Room on the right for the labels of the slowest points.
    let t1 = t1 * 10f64.powf(0.35 * (t1 / t0).log10().max(1.0));
    let mut chart = ChartBuilder::on(area)
        .caption(scene, (FAMILY, 16).into_font())
        .margin(10)
        .x_label_area_size(34)
        .y_label_area_size(56)
        .build_cartesian_2d((t0..t1).log_scale(), (e0..e1).log_scale())
        .map_err(draw_error)?;
    chart
        .configure_mesh()
        .x_desc("median run time")
        .y_desc("mean abs. difference vs f64, + 1e-4")
        .x_labels(5)
        .y_labels(5)
        .x_label_formatter(&time_label)
        .y_label_formatter(&|e| format!("{e:.0e}"))
        .label_style((FAMILY, 12))
        .axis_desc_style((FAMILY, 13))
        .light_line_style(RGBColor(240, 240, 240))
        .bold_line_style(RGBColor(220, 220, 220))
        .draw()
        .map_err(draw_error)?;
    let point = |m: &Measurement| (m.median_s.max(1e-6), ERROR_FLOOR + m.mean_abs_diff);
    // Points of equal error, joined: the same error, seen at a glance.
    let grey = RGBColor(150, 150, 150);
    for (i, a) in ms.iter().enumerate() {
        for b in &ms[i + 1..] {
            if a.mean_abs_diff == b.mean_abs_diff {
                let line = DashedLineSeries::new([point(a), point(b)], 4, 3, grey.stroke_width(1));
                chart.draw_series(line).map_err(draw_error)?;
            }
        }
    }
    let style = TextStyle::from((FAMILY, 12).into_font()).color(&RGBColor(50, 50, 50));
    // The chart gives the backend's pixels; the panel draws in its own.
    let (bx, by) = area.get_base_pixel();
    let mut labels = Vec::new();
    for m in ms {
        let (x, y) = chart.backend_coord(&point(m));
        let at = (x - bx, y - by);
        draw_marker(area, TracePath::from_name(&m.path), at)?;
        let text = format!("{} {}", m.path, time_label(&m.median_s));
        let (tw, _) = area.estimate_text_size(&text, &style).map_err(draw_error)?;
        labels.push((text, at, tw as i32));
    }
    let right = area.dim_in_pixel().0 as i32;
    for (text, corner) in place_labels(labels, LABEL_LINE, right) {
        area.draw(&Text::new(text, corner, style.clone()))
            .map_err(draw_error)?;
    }
    Ok(())
}

fn draw_legend(area: &DrawingArea<BitMapBackend, Shift>) -> Result<(), PlotError> {
    let style = TextStyle::from((FAMILY, 14).into_font()).color(&BLACK);
    area.draw(&Text::new("path", (10, 60), style.clone()))
        .map_err(draw_error)?;
    for (k, p) in BENCH_PATHS.iter().enumerate() {
        let y = 88 + 24 * k as i32;
        draw_marker(area, Some(*p), (18, y))?;
        area.draw(&Text::new(p.name(), (34, y - 8), style.clone()))
            .map_err(draw_error)?;
    }
    let note = TextStyle::from((FAMILY, 12).into_font()).color(&RGBColor(90, 90, 90));
    for (k, text) in ["dashed: the same", "error (plain and", "fast: same bytes)"]
        .iter()
        .enumerate()
    {
        area.draw(&Text::new(*text, (10, 200 + 16 * k as i32), note.clone()))
            .map_err(draw_error)?;
    }
    Ok(())
}
