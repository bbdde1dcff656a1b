//! Paper 2's SLIP-family pictures: a run's body path over its ground (Figs. 2-3, 14) and a
//! terrain's power spectral density (Fig. 12).

use super::figure::*;
use crate::analysis::gaits::trajectory::{PhaseName, Trajectory};
use crate::ground::Terrain;

/// The body path panel: path, ground, legs at touchdown (solid) and liftoff (dashed), apexes.
pub fn path_panel(title: &str, traj: &Trajectory, color: Rgb, ground: &dyn Terrain) -> Panel {
    let mut series = Vec::new();
    let path: Vec<(f64, f64)> = traj.samples.iter().map(|s| (s.y, s.z)).collect();
    let (y_min, y_max) = path.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| (a.0.min(p.0), a.1.max(p.0)));
    series.push(Series::line("body path", color, path));
    // One polyline per stance (never bridging a flight phase), labelled once.
    let mut stances: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut previous = None;
    for s in &traj.samples {
        if s.phase == PhaseName::Stance {
            if previous != Some((s.stride, PhaseName::Stance)) {
                stances.push(Vec::new());
            }
            if let Some(seg) = stances.last_mut() {
                seg.push((s.y, s.z));
            }
        }
        previous = Some((s.stride, s.phase));
    }
    for (k, points) in stances.into_iter().enumerate() {
        let label = (k == 0).then(|| "stance".to_string());
        series.push(Series { label, points, color: RED, style: Style::Line, width: 3 });
    }
    let (g0, g1) = (y_min - 0.3, y_max + 0.3);
    let ground_line = (0..=800).map(|k| g0 + (g1 - g0) * k as f64 / 800.0).map(|y| (y, ground.height(y))).collect();
    series.push(Series::unlabelled(GRAY, Style::Line, ground_line));
    for s in &traj.strides {
        if let (Some(td), Some(toe)) = (s.touchdown, s.toe) {
            series.push(Series { width: 2, ..Series::unlabelled(GRAY, Style::Line, vec![toe, (td.y, td.z)]) });
            if let Some(lo) = s.liftoff {
                series.push(Series { width: 2, ..Series::unlabelled(GRAY, Style::Dashed, vec![toe, (lo.y, lo.z)]) });
            }
        }
        series.push(Series::unlabelled(BLACK_RGB, Style::Points, vec![(s.start.y, s.start.z)]));
    }
    Panel {
        title: title.to_string(),
        x_label: "y (horizontal) [r0]".into(),
        y_label: "z (height) [r0]".into(),
        series,
        equal_aspect: true,
    }
}

/// The PSD as plotted in Fig. 12: log10 density against frequency, up to 2.5 cycles per leg length.
pub fn psd_points(psd: &crate::ground::spectrum::Psd) -> Vec<(f64, f64)> {
    psd.frequency
        .iter()
        .zip(&psd.density)
        .filter(|(f, d)| **f > 0.0 && **f <= 2.5 && **d > 0.0)
        .map(|(f, d)| (*f, d.log10()))
        .collect()
}
