//! Line plots written as PNG and SVG with an embedded font (DejaVu Sans), so that plotting works
//! on machines without system fonts. One description, two back ends.

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The font is compiled in; failure would be a build defect, reported at first draw.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    Line,
    Dashed,
    Points,
}

#[derive(Debug, Clone)]
pub struct Series {
    pub label: Option<String>,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub style: Style,
    pub width: u32,
}

impl Series {
    pub fn line(label: &str, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self { label: Some(label.to_string()), points, color, style: Style::Line, width: 2 }
    }
    pub fn unlabelled(color: RGBColor, style: Style, points: Vec<(f64, f64)>) -> Self {
        Self { label: None, points, color, style, width: 1 }
    }
}

/// One panel: axes with labels (units in brackets) and series.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Equal scale on both axes (body paths).
    pub equal_aspect: bool,
}

pub const BLUE: RGBColor = RGBColor(31, 119, 180);
pub const ORANGE: RGBColor = RGBColor(255, 127, 14);
pub const GREEN: RGBColor = RGBColor(44, 160, 44);
pub const RED: RGBColor = RGBColor(214, 39, 40);
pub const GRAY: RGBColor = RGBColor(110, 110, 110);
pub const BLACK_RGB: RGBColor = RGBColor(0, 0, 0);

fn bounds(p: &Panel) -> (f64, f64, f64, f64) {
    let mut b = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for s in &p.series {
        for &(x, y) in s.points.iter().filter(|(x, y)| x.is_finite() && y.is_finite()) {
            b = (b.0.min(x), b.1.max(x), b.2.min(y), b.3.max(y));
        }
    }
    if !b.0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = |lo: f64, hi: f64| {
        let d = (hi - lo).max(1e-9) * 0.05;
        (lo - d, hi + d)
    };
    let (x0, x1) = pad(b.0, b.1);
    let (y0, y1) = pad(b.2, b.3);
    (x0, x1, y0, y1)
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let (mut x0, mut x1, mut y0, mut y1) = bounds(p);
    if p.equal_aspect {
        let (w, h) = area.dim_in_pixel();
        let (pw, ph) = (w as f64 - 90.0, h as f64 - 90.0);
        let sx = (x1 - x0) / pw;
        let sy = (y1 - y0) / ph;
        if sx > sy {
            let mid = 0.5 * (y0 + y1);
            y0 = mid - 0.5 * sx * ph;
            y1 = mid + 0.5 * sx * ph;
        } else {
            let mid = 0.5 * (x0 + x1);
            x0 = mid - 0.5 * sy * pw;
            x1 = mid + 0.5 * sy * pw;
        }
    }
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| anyhow::anyhow!("plot axes: {e}"))?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| anyhow::anyhow!("plot mesh: {e}"))?;
    let mut labelled = false;
    for s in &p.series {
        let style = ShapeStyle { color: s.color.to_rgba(), filled: true, stroke_width: s.width };
        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
        let anno = match s.style {
            Style::Line => chart.draw_series(LineSeries::new(pts, style)),
            Style::Dashed => chart.draw_series(DashedLineSeries::new(pts, 6, 4, style)),
            Style::Points => chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, style))),
        }
        .map_err(|e| anyhow::anyhow!("plot series: {e}"))?;
        if let Some(label) = &s.label {
            labelled = true;
            let c = s.color;
            anno.label(label).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
        }
    }
    if labelled {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(|e| anyhow::anyhow!("plot legend: {e}"))?;
    }
    Ok(())
}

fn draw_all<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, panels: &[Panel], cols: usize) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    let rows = panels.len().div_ceil(cols.max(1));
    let areas = root.split_evenly((rows, cols.max(1)));
    for (a, p) in areas.iter().zip(panels) {
        draw_panel(a, p)?;
    }
    root.present().map_err(|e| anyhow::anyhow!("plot: {e}"))?;
    Ok(())
}

/// Writes `dir/stem.png` and `dir/stem.svg` with the panels on a grid of `cols` columns.
pub fn save(dir: &Path, stem: &str, panels: &[Panel], cols: usize, size: (u32, u32)) -> Result<Vec<PathBuf>> {
    register_font();
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    draw_all(BitMapBackend::new(&png, size).into_drawing_area(), panels, cols)
        .with_context(|| format!("writing {}", png.display()))?;
    draw_all(SVGBackend::new(&svg, size).into_drawing_area(), panels, cols)
        .with_context(|| format!("writing {}", svg.display()))?;
    Ok(vec![png, svg])
}
