//! Figures as data: line panels and grid heatmaps, described here and rendered by the front end
//! (the CLI draws them as PNG and SVG with an embedded font). Colours are sRGB triples.

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

// Colour-blind-safe palette (Okabe & Ito), shared by every plot and the animation pages.
pub const BLUE: Rgb = Rgb(0, 114, 178);
pub const ORANGE: Rgb = Rgb(230, 159, 0);
pub const GREEN: Rgb = Rgb(0, 158, 115);
/// Vermillion: Okabe-Ito's red.
pub const RED: Rgb = Rgb(213, 94, 0);
pub const GRAY: Rgb = Rgb(110, 110, 110);
pub const BLACK_RGB: Rgb = Rgb(0, 0, 0);

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    Line,
    Dashed,
    Points,
    /// Crosses, for a second set of points beside `Points`.
    Crosses,
}

#[derive(Debug, Clone)]
pub struct Series {
    pub label: Option<String>,
    pub points: Vec<(f64, f64)>,
    pub color: Rgb,
    pub style: Style,
    pub width: u32,
}

impl Series {
    pub fn line(label: &str, color: Rgb, points: Vec<(f64, f64)>) -> Self {
        Self { label: Some(label.to_string()), points, color, style: Style::Line, width: 2 }
    }
    pub fn unlabelled(color: Rgb, style: Style, points: Vec<(f64, f64)>) -> Self {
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

/// A colour scale for a colour bar: value range and label (colours by [`viridis`]).
#[derive(Debug, Clone)]
pub struct ColorBar {
    pub min: f64,
    pub max: f64,
    pub label: String,
}

/// Viridis-like colour map on [0, 1] (piecewise linear between its anchor colours).
pub fn viridis(t: f64) -> Rgb {
    const ANCHORS: [(f64, f64, f64); 5] =
        [(68.0, 1.0, 84.0), (59.0, 82.0, 139.0), (33.0, 145.0, 140.0), (94.0, 201.0, 98.0), (253.0, 231.0, 37.0)];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * (ANCHORS.len() - 1) as f64;
    let i = (x.floor() as usize).min(ANCHORS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (ANCHORS[i], ANCHORS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    Rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A map over a rectangular grid: one coloured rectangle per cell, with a categorical legend
/// and/or a colour bar beside it.
#[derive(Debug, Clone, Default)]
pub struct Heatmap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    /// (x0, x1, y0, y1, colour)
    pub cells: Vec<(f64, f64, f64, f64, Rgb)>,
    pub legend: Vec<(String, Rgb)>,
    pub colorbar: Option<ColorBar>,
}
