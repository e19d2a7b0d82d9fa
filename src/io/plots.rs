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

/// Draws into a temporary PNG, then puts it at `path` whole ([`super::output::Output`]).
fn atomically(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(DrawingArea<BitMapBackend, plotters::coord::Shift>) -> Result<()>,
) -> Result<()> {
    register_font();
    let mut out = super::output::Output::create(path)?;
    // plotters writes a PNG to a path of its own: a private temporary one, copied into the output.
    let (tmp, _tracked) =
        super::temporary::create(false, || tempfile::Builder::new().suffix(".png").tempfile(), |t| t.path())
            .map_err(|e| Error::io(path, e))?;
    {
        let root = BitMapBackend::new(tmp.path(), size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(path, e))?;
        draw(root.clone())?;
        root.present().map_err(|e| draw_err(path, e))?;
    }
    let mut png = std::fs::File::open(tmp.path()).map_err(|e| Error::io(path, e))?;
    std::io::copy(&mut png, out.file()).map_err(|e| Error::io(path, e))?;
    out.finish()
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

/// One line of a [`LinePlot`].
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// An index into a colour-blind-safe palette (Okabe and Ito), so related lines can share it.
    pub colour: usize,
    pub dashed: bool,
    /// A mark at every point: for few points (batch sizes), not for time series.
    pub marker: Marker,
    /// Joins the points; without it, a scatter of marks.
    pub line: bool,
}

/// The mark drawn at each point of a [`Series`].
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    None,
    /// A small dot, for scatters of many points.
    Dot,
    Circle,
    Square,
    Triangle,
    Diamond,
    Cross,
    Plus,
    /// A triangle on its point.
    TriangleDown,
    /// A circle's outline.
    Ring,
}

impl Marker {
    /// One per kernel of the bench (eight), each told apart in black and white too.
    pub const SHAPES: [Marker; 8] = [
        Marker::Circle,
        Marker::Square,
        Marker::Triangle,
        Marker::Diamond,
        Marker::Cross,
        Marker::Plus,
        Marker::TriangleDown,
        Marker::Ring,
    ];
}

impl Series {
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, colour: usize) -> Self {
        Self { name: name.into(), points, colour, dashed: false, marker: Marker::None, line: true }
    }

    /// A scatter of dots.
    pub fn scatter(name: impl Into<String>, points: Vec<(f64, f64)>, colour: usize) -> Self {
        Self { marker: Marker::Dot, line: false, ..Self::new(name, points, colour) }
    }
}

/// Draws `marker` at pixel `(x, y)`.
fn mark<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    marker: Marker,
    (x, y): (i32, i32),
    style: ShapeStyle,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let filled = style.filled();
    match marker {
        Marker::None => Ok(()),
        Marker::Dot => area.draw(&Circle::new((x, y), 2, filled)),
        Marker::Circle => area.draw(&Circle::new((x, y), 4, filled)),
        Marker::Square => area.draw(&Rectangle::new([(x - 4, y - 4), (x + 4, y + 4)], filled)),
        Marker::Triangle => {
            area.draw(&Polygon::new(vec![(x, y - 5), (x - 5, y + 4), (x + 5, y + 4)], filled))
        }
        Marker::Diamond => {
            area.draw(&Polygon::new(vec![(x, y - 5), (x + 5, y), (x, y + 5), (x - 5, y)], filled))
        }
        Marker::Cross => {
            area.draw(&PathElement::new(vec![(x - 4, y - 4), (x + 4, y + 4)], style))?;
            area.draw(&PathElement::new(vec![(x - 4, y + 4), (x + 4, y - 4)], style))
        }
        Marker::Plus => {
            area.draw(&PathElement::new(vec![(x - 5, y), (x + 5, y)], style))?;
            area.draw(&PathElement::new(vec![(x, y - 5), (x, y + 5)], style))
        }
        Marker::TriangleDown => {
            area.draw(&Polygon::new(vec![(x, y + 5), (x - 5, y - 4), (x + 5, y - 4)], filled))
        }
        Marker::Ring => area.draw(&Circle::new((x, y), 4, style.stroke_width(2))),
    }
}

/// Lines against a common x axis, each axis linear or logarithmic, with the legend beside the
/// plot so that it hides no line.
pub struct LinePlot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub log_x: bool,
    pub log_y: bool,
    pub series: &'a [Series],
}

/// Okabe and Ito's palette, less its yellow (too pale on white).
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(86, 180, 233),
    RGBColor(230, 159, 0),
    RGBColor(0, 0, 0),
];

fn tick(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-2..1e4).contains(&a) {
        format!("{v:.0e}")
    } else {
        // At most six significant digits: a tick at 0.58 + 0.01 k is 0.59, not 0.5900000000000001.
        let text = format!("{:.*}", (5 - a.log10().floor().max(-2.0) as i32).max(0) as usize, v);
        let text = if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            text
        };
        if text == "-0" { "0".into() } else { text }
    }
}

/// Draws a [`LinePlot`]. Points that a log axis cannot show (≤ 0) or that are not finite are
/// left out.
pub fn lines(path: &Path, plot: &LinePlot) -> Result<()> {
    let keep = |&(x, y): &(f64, f64)| {
        x.is_finite() && y.is_finite() && (!plot.log_x || x > 0.0) && (!plot.log_y || y > 0.0)
    };
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in plot.series.iter().flat_map(|s| s.points.iter()).filter(|p| keep(p)) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err(draw_err(path, "nothing to plot"));
    }
    let widen = |lo: f64, hi: f64, log: bool| -> (f64, f64) {
        if log {
            let (lo, hi) = if hi <= lo { (lo / 2.0, hi * 2.0) } else { (lo, hi) };
            let pad = (hi / lo).powf(0.05);
            (lo / pad, hi * pad)
        } else {
            let w = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
            (lo - 0.05 * w, hi + 0.05 * w)
        }
    };
    let (x0, x1) = widen(x0, x1, plot.log_x);
    let (y0, y1) = widen(y0, y1, plot.log_y);
    // Tall enough for the legend: one 22-pixel line per series below a 50-pixel top.
    let height = (70 + 22 * plot.series.iter().filter(|s| !s.name.is_empty()).count() as u32).max(600);
    atomically(path, (1100, height), |root| {
        let (area, legend) = root.split_horizontally(860);
        macro_rules! draw {
            ($x:expr, $y:expr) => {{
                let mut chart = ChartBuilder::on(&area)
                    .caption(plot.title, ("sans-serif", 22))
                    .margin(12)
                    .x_label_area_size(45)
                    .y_label_area_size(80)
                    .build_cartesian_2d($x, $y)
                    .map_err(|e| draw_err(path, e))?;
                chart
                    .configure_mesh()
                    .x_desc(plot.x_label)
                    .y_desc(plot.y_label)
                    .x_label_formatter(&|v| tick(*v))
                    .y_label_formatter(&|v| tick(*v))
                    .label_style(("sans-serif", 14))
                    .draw()
                    .map_err(|e| draw_err(path, e))?;
                for s in plot.series {
                    let style = PALETTE[s.colour % PALETTE.len()].stroke_width(2);
                    let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|p| keep(p)).collect();
                    if s.line {
                        if s.dashed {
                            chart.draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))
                        } else {
                            chart.draw_series(LineSeries::new(pts.clone(), style))
                        }
                        .map_err(|e| draw_err(path, e))?;
                    }
                    let plotting = chart.plotting_area();
                    for &p in &pts {
                        let at = plotting.map_coordinate(&p);
                        mark(&root, s.marker, at, style).map_err(|e| draw_err(path, e))?;
                    }
                }
            }};
        }
        match (plot.log_x, plot.log_y) {
            (true, true) => draw!((x0..x1).log_scale(), (y0..y1).log_scale()),
            (true, false) => draw!((x0..x1).log_scale(), y0..y1),
            (false, true) => draw!(x0..x1, (y0..y1).log_scale()),
            (false, false) => draw!(x0..x1, y0..y1),
        }
        // Unnamed series (a band's second edge, a path's start) have no legend entry.
        for (k, s) in plot.series.iter().filter(|s| !s.name.is_empty()).enumerate() {
            let y = 50 + 22 * k as i32;
            let style = PALETTE[s.colour % PALETTE.len()].stroke_width(2);
            let sample: Vec<(i32, i32)> = vec![(8, y), (36, y)];
            if s.dashed {
                legend
                    .draw(&PathElement::new(vec![(8, y), (18, y)], style))
                    .map_err(|e| draw_err(path, e))?;
                legend
                    .draw(&PathElement::new(vec![(24, y), (36, y)], style))
                    .map_err(|e| draw_err(path, e))?;
            } else if s.line {
                legend.draw(&PathElement::new(sample, style)).map_err(|e| draw_err(path, e))?;
            }
            let legend_mark = if s.marker == Marker::Dot { Marker::Circle } else { s.marker };
            mark(&legend, legend_mark, (22, y), style).map_err(|e| draw_err(path, e))?;
            legend
                .draw(&Text::new(s.name.clone(), (44, y - 8), ("sans-serif", 14)))
                .map_err(|e| draw_err(path, e))?;
        }
        Ok(())
    })
}

/// A window on a plane of `na × nb` voxel cells (cell `a + na b`): the cells `reached`, with one
/// cell of margin, so that a picture shows the arm's reach and not the grid around it.
pub struct Crop {
    a0: usize,
    b0: usize,
    na: usize,
    /// The window's cells along a and b.
    pub nx: usize,
    pub ny: usize,
}

impl Crop {
    pub fn around(na: usize, nb: usize, reached: &[bool]) -> Self {
        let (mut a0, mut a1, mut b0, mut b1) = (na, 0, nb, 0);
        for k in (0..na * nb).filter(|&k| reached[k]) {
            (a0, a1, b0, b1) = (a0.min(k % na), a1.max(k % na), b0.min(k / na), b1.max(k / na));
        }
        let (a0, b0) =
            (a0.saturating_sub(1).min(na.saturating_sub(1)), b0.saturating_sub(1).min(nb.saturating_sub(1)));
        let (a1, b1) = ((a1 + 2).min(na), (b1 + 2).min(nb));
        Self { a0, b0, na, nx: a1.saturating_sub(a0).max(1), ny: b1.saturating_sub(b0).max(1) }
    }

    /// The window's cells: `values` where reached, else `None` (white).
    pub fn cells(&self, reached: &[bool], values: &[f64]) -> Vec<Option<f64>> {
        (0..self.nx * self.ny)
            .map(|k| {
                let src = (self.a0 + k % self.nx) + self.na * (self.b0 + k / self.nx);
                reached[src].then_some(values[src])
            })
            .collect()
    }

    /// The window in metres, the plane's cells starting at `origin` along a and b, `voxel` wide.
    pub fn extent(&self, origin: (f64, f64), voxel: f64) -> (f64, f64, f64, f64) {
        let (a, b) = (origin.0 + self.a0 as f64 * voxel, origin.1 + self.b0 as f64 * voxel);
        (a, a + self.nx as f64 * voxel, b, b + self.ny as f64 * voxel)
    }
}
