//! PNG plots through `plotters`, with a bundled font (DejaVu Sans, `assets/fonts/`) so that a
//! fresh machine needs no fontconfig. Each image is drawn into a temporary file beside its
//! path and renamed over it.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

use crate::error::{Error, Result};

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bundled font is valid; a failure would show as missing text, not a crash.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

fn draw_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Format { path: path.into(), message: format!("could not draw the plot: {e}") }
}

/// Draws into a temporary PNG beside `path`, then renames it over `path`.
fn atomically(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<BitMapBackend, plotters::coord::Shift>) -> Result<()>,
) -> Result<()> {
    register_font();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let tmp = super::readable(tempfile::Builder::new().suffix(".png"))
        .tempfile_in(dir)
        .map_err(|e| Error::io(path, e))?;
    {
        let root = BitMapBackend::new(tmp.path(), size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(path, e))?;
        draw(root.clone())?;
        root.present().map_err(|e| draw_err(path, e))?;
    }
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    Ok(())
}

/// A 2-D map of `values` (`nx × ny`, x fastest) over `extent = (x0, x1, y0, y1)`, with a colour
/// bar. Cells of value `None` stay white.
pub struct Heatmap<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub colorbar_label: &'a str,
    pub extent: (f64, f64, f64, f64),
    pub nx: usize,
    pub ny: usize,
    pub values: &'a [Option<f64>],
}

pub fn heatmap(path: &Path, map: &Heatmap) -> Result<()> {
    let max = map.values.iter().flatten().copied().fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    atomically(path, (900, 760), |root| {
        let (main, bar) = root.split_horizontally(760);
        let (x0, x1, y0, y1) = map.extent;
        let mut chart = ChartBuilder::on(&main)
            .caption(map.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| draw_err(path, e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(map.x_label)
            .y_desc(map.y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| draw_err(path, e))?;
        let (dx, dy) = ((x1 - x0) / map.nx as f64, (y1 - y0) / map.ny as f64);
        chart
            .draw_series(map.values.iter().enumerate().filter_map(|(i, v)| {
                let v = (*v)?;
                let (ix, iy) = ((i % map.nx) as f64, (i / map.nx) as f64);
                let colour = ViridisRGB::get_color_normalized(v, 0.0, max);
                Some(Rectangle::new(
                    [(x0 + ix * dx, y0 + iy * dy), (x0 + (ix + 1.0) * dx, y0 + (iy + 1.0) * dy)],
                    colour.filled(),
                ))
            }))
            .map_err(|e| draw_err(path, e))?;
        let mut scale = ChartBuilder::on(&bar)
            .margin_top(50)
            .margin_bottom(57)
            .margin_right(70)
            .y_label_area_size(0)
            .right_y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, 0.0..max)
            .map_err(|e| draw_err(path, e))?;
        scale
            .configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(map.colorbar_label)
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| draw_err(path, e))?;
        let steps = 200;
        scale
            .draw_series((0..steps).map(|k| {
                let (a, b) = (max * k as f64 / steps as f64, max * (k + 1) as f64 / steps as f64);
                Rectangle::new([(0.0, a), (1.0, b)], ViridisRGB::get_color_normalized(a, 0.0, max).filled())
            }))
            .map_err(|e| draw_err(path, e))?;
        Ok(())
    })
}

/// A histogram of `counts` over `[0, max)`.
pub fn histogram(path: &Path, title: &str, x_label: &str, counts: &[u64], max: f64) -> Result<()> {
    let top = counts.iter().copied().max().unwrap_or(1).max(1) as f64;
    atomically(path, (900, 560), |root| {
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..max, 0.0..top * 1.05)
            .map_err(|e| draw_err(path, e))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc("samples")
            .y_label_formatter(&|y| format!("{y:.0}"))
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| draw_err(path, e))?;
        let w = max / counts.len() as f64;
        chart
            .draw_series(counts.iter().enumerate().map(|(i, &c)| {
                Rectangle::new([(i as f64 * w, 0.0), ((i + 1) as f64 * w, c as f64)], BLUE.mix(0.7).filled())
            }))
            .map_err(|e| draw_err(path, e))?;
        Ok(())
    })
}

/// Lines of `(x, y)` points, one per named series; log-log if asked.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
    log_log: bool,
) -> Result<()> {
    let pts = || series.iter().flat_map(|(_, s)| s.iter());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in pts() {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err(draw_err(path, "nothing to plot"));
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if y1 <= y0 {
        y1 = y0 + 1.0;
    }
    let colours = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    atomically(path, (900, 600), |root| {
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart.map_err(|e| draw_err(path, e))?;
                chart
                    .configure_mesh()
                    .x_desc(x_label)
                    .y_desc(y_label)
                    .label_style(("sans-serif", 14))
                    .draw()
                    .map_err(|e| draw_err(path, e))?;
                for (k, (name, s)) in series.iter().enumerate() {
                    let c = colours[k % colours.len()];
                    chart
                        .draw_series(LineSeries::new(s.iter().copied(), c.stroke_width(2)))
                        .map_err(|e| draw_err(path, e))?
                        .label(name.as_str())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 14))
                    .draw()
                    .map_err(|e| draw_err(path, e))?;
            }};
        }
        let mut builder = ChartBuilder::on(&root);
        builder.caption(title, ("sans-serif", 22)).margin(12).x_label_area_size(45).y_label_area_size(70);
        if log_log {
            draw!(
                builder
                    .build_cartesian_2d((x0 * 0.8..x1 * 1.25).log_scale(), (y0 * 0.8..y1 * 1.25).log_scale())
            );
        } else {
            let pad = 0.05 * (y1 - y0);
            draw!(builder.build_cartesian_2d(x0..x1, y0 - pad..y1 + pad));
        }
        Ok(())
    })
}
