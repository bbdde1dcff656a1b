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

pub use hoplab::report::figure::{viridis, Heatmap, Panel, Rgb, Series, Style, BLUE, GRAY, ORANGE, RED};

/// A figure colour for plotters.
fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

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

/// A tick label: no trailing zeros, no "-0", exponents for tiny or huge values.
pub fn tick(v: &f64) -> String {
    let v = if v.abs() < 1e-12 { 0.0 } else { *v };
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        return format!("{v:.2e}");
    }
    let t = format!("{v:.6}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" {
        "0".into()
    } else {
        t.to_string()
    }
}

/// A caption font size that fits the title in `width` pixels (at most 18 px).
fn caption_size(title: &str, width: u32) -> u32 {
    let chars = title.chars().count().max(1) as f64;
    ((width as f64 - 20.0) / (0.56 * chars)).clamp(11.0, 18.0) as u32
}

/// Draws a legend entry's sample of the series' style at (x, y) (its left end, mid-height).
fn legend_sample<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, s: &Series, x: i32, y: i32) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("plot legend: {e}");
    let st = rgb(s.color).stroke_width(s.width.max(2));
    match s.style {
        Style::Line => area.draw(&PathElement::new(vec![(x, y), (x + 26, y)], st)).map_err(err),
        Style::Dashed => {
            for k in 0..3 {
                area.draw(&PathElement::new(vec![(x + 10 * k, y), (x + 10 * k + 6, y)], st)).map_err(err)?;
            }
            Ok(())
        }
        Style::Points => area.draw(&Circle::new((x + 13, y), 3, rgb(s.color).filled())).map_err(err),
        Style::Crosses => area.draw(&Cross::new((x + 13, y), 4, st)).map_err(err),
    }
}

/// Width of the legend column beside a panel's axes (0 without labelled series).
fn legend_width(p: &Panel) -> u32 {
    let longest = p.series.iter().filter_map(|s| s.label.as_ref()).map(|l| l.chars().count()).max();
    longest.map_or(0, |n| (44 + 7 * n as u32).clamp(90, 260))
}

fn draw_panel<DB: DrawingBackend>(whole: &DrawingArea<DB, Shift>, p: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    // The legend sits in its own column right of the axes, never over the data.
    let (w, _) = whole.dim_in_pixel();
    let lw = legend_width(p);
    let (area, side) = whole.split_horizontally(w as i32 - lw as i32);
    let area = &area;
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
    let (aw, _) = area.dim_in_pixel();
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", caption_size(&p.title, aw)))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| anyhow::anyhow!("plot axes: {e}"))?;
    // Whole-number data (strides, counts) gets whole-number ticks only.
    let whole_x =
        p.series.iter().all(|s| s.points.iter().all(|(x, _)| !x.is_finite() || x.fract() == 0.0)) && x1 - x0 >= 2.0;
    let x_ticks = if whole_x { ((x1 - x0).floor() as usize + 1).min(11) } else { 10 };
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .x_labels(x_ticks)
        .x_label_formatter(&|v| if whole_x && v.fract().abs() > 1e-9 { String::new() } else { tick(v) })
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| anyhow::anyhow!("plot mesh: {e}"))?;
    for s in &p.series {
        let style = ShapeStyle { color: rgb(s.color).to_rgba(), filled: true, stroke_width: s.width };
        let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
        match s.style {
            Style::Line => chart.draw_series(LineSeries::new(pts, style)),
            Style::Dashed => chart.draw_series(DashedLineSeries::new(pts, 6, 4, style)),
            Style::Points => chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 3, style))),
            Style::Crosses => chart.draw_series(pts.into_iter().map(|p| Cross::new(p, 4, style))),
        }
        .map_err(|e| anyhow::anyhow!("plot series: {e}"))?;
    }
    let font = ("sans-serif", 13).into_font();
    let mut y = 44;
    for s in p.series.iter().filter(|s| s.label.is_some()) {
        legend_sample(&side, s, 4, y + 7)?;
        let label = s.label.clone().unwrap_or_default();
        side.draw(&Text::new(label, (36, y), font.clone())).map_err(|e| anyhow::anyhow!("plot legend: {e}"))?;
        y += 20;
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

fn draw_heatmap<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, h: &Heatmap) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| anyhow::anyhow!("plot: {e}");
    root.fill(&WHITE).map_err(err)?;
    let (w, _) = root.dim_in_pixel();
    let (main, side) = root.split_horizontally(w as i32 - 230);
    let (mw, _) = main.dim_in_pixel();
    let mut chart = ChartBuilder::on(&main)
        .caption(&h.title, ("sans-serif", caption_size(&h.title, mw)))
        .margin(10)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(h.x_range.0..h.x_range.1, h.y_range.0..h.y_range.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(&h.x_label)
        .y_desc(&h.y_label)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(err)?;
    chart
        .draw_series(h.cells.iter().map(|&(x0, x1, y0, y1, c)| Rectangle::new([(x0, y0), (x1, y1)], rgb(c).filled())))
        .map_err(err)?;
    let font = ("sans-serif", 14).into_font();
    let mut y = 60;
    for (label, c) in &h.legend {
        side.draw(&Rectangle::new([(10, y), (28, y + 18)], rgb(*c).filled())).map_err(err)?;
        side.draw(&Rectangle::new([(10, y), (28, y + 18)], BLACK.stroke_width(1))).map_err(err)?;
        side.draw(&Text::new(label.clone(), (36, y + 2), font.clone())).map_err(err)?;
        y += 28;
    }
    if let Some(cb) = &h.colorbar {
        let (top, bottom) = (y + 30, y + 330);
        side.draw(&Text::new(cb.label.clone(), (10, y + 6), font.clone())).map_err(err)?;
        for k in top..bottom {
            let t = 1.0 - (k - top) as f64 / (bottom - top) as f64;
            side.draw(&Rectangle::new([(10, k), (34, k + 1)], rgb(viridis(t)).filled())).map_err(err)?;
        }
        // A count (whole-number ends, at most 10 apart) gets a tick per whole number; a
        // continuous scale five ticks, without trailing zeros.
        let span = cb.max - cb.min;
        let whole = span > 0.0 && span <= 10.0 && span.fract() == 0.0 && cb.min.fract() == 0.0;
        let ticks = if whole { span as usize } else { 4 };
        for i in 0..=ticks {
            let t = i as f64 / ticks as f64;
            let v = cb.min + span * t;
            let k = bottom - ((bottom - top) as f64 * t) as i32;
            side.draw(&Text::new(tick(&v), (40, k - 7), font.clone())).map_err(err)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Writes `dir/stem.png` and `dir/stem.svg` of a heat map.
pub fn save_heatmap(dir: &Path, stem: &str, h: &Heatmap, size: (u32, u32)) -> Result<Vec<PathBuf>> {
    register_font();
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    draw_heatmap(BitMapBackend::new(&png, size).into_drawing_area(), h)
        .with_context(|| format!("writing {}", png.display()))?;
    draw_heatmap(SVGBackend::new(&svg, size).into_drawing_area(), h)
        .with_context(|| format!("writing {}", svg.display()))?;
    Ok(vec![png, svg])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_have_no_trailing_zeros_and_no_negative_zero() {
        assert_eq!(tick(&10.0), "10");
        assert_eq!(tick(&-0.0), "0");
        assert_eq!(tick(&-1e-15), "0");
        assert_eq!(tick(&0.125), "0.125");
        assert_eq!(tick(&0.30000000000000004), "0.3");
        assert_eq!(tick(&2.5e-5), "2.50e-5");
        assert_eq!(tick(&-3.0), "-3");
    }

    #[test]
    fn long_titles_get_a_smaller_font_and_legends_a_column() {
        assert_eq!(caption_size("short", 900), 18);
        assert!(caption_size(&"x".repeat(150), 900) < 12);
        let p = Panel { series: vec![Series::line("stance", RED, vec![(0.0, 1.0)])], ..Panel::default() };
        assert!(legend_width(&p) >= 90);
        assert_eq!(legend_width(&Panel::default()), 0);
    }
}
