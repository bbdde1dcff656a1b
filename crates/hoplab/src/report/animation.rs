//! Animation pages: one self-contained HTML file per run (`assets/animation.html` with the run's
//! data inlined as JSON; no network, opens from file://). The page draws the hopper to scale
//! (body, leg as a spring at its actual length, foot, ground with its craters, the ground force)
//! and time plots linked to a cursor; it plays on load. `animation.json` beside it holds the same
//! data, so `hoplab animate DIR` rebuilds the page.

use crate::analysis::contact::drop::ImpactSample;
use crate::analysis::contact::sliding_block::SlideSample;
use crate::analysis::contact::vertical_hopper::{HopperOutcome, VerticalHopper};
use crate::analysis::gaits::trajectory::{PhaseName, Trajectory};
use crate::analysis::monopod::monopod_run::{MonopodRun, Sample};
use crate::ground::Terrain;
use crate::study::executor::{write_atomic, StudyError};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

static TEMPLATE: &str = include_str!("../../assets/animation.html");
const PLACEHOLDER: &str = "/*HOPLAB_DATA*/";

/// Frames kept per run: about one per pixel column of the time plots, so a page stays small
/// (a few hundred kB) however long the run.
pub const MAX_FRAMES: usize = 2400;

/// The data of a page.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Page {
    pub title: String,
    pub meta: String,
    pub length_unit: String,
    pub time_unit: String,
    pub runs: Vec<RunView>,
}

/// One run as the page draws it (world coordinates: x forward, z up).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct RunView {
    pub name: String,
    pub legend: String,
    pub t: Vec<f64>,
    pub body_x: Vec<f64>,
    pub body_z: Vec<f64>,
    pub foot_x: Vec<f64>,
    pub foot_z: Vec<f64>,
    /// The phase of each frame, an index into `phase_names` (default: 0 flight, 1 stance); the
    /// time plots shade every phase but 0.
    pub stance: Vec<u8>,
    #[serde(default)]
    pub phase_names: Vec<String>,
    /// What is drawn: "" a hopper (body, spring leg, foot), "block" a block on a plane, "ball" a
    /// body resting on its contact point (the drops).
    #[serde(default)]
    pub shape: String,
    /// Stride number (from 1) of each frame.
    pub stride: Vec<u32>,
    /// Ground force on the foot, drawn as an arrow of `force_scale` length units per force unit.
    pub force_x: Option<Vec<f64>>,
    pub force_z: Option<Vec<f64>>,
    pub force_scale: f64,
    /// Apex (stride start) times, for stride stepping.
    pub stride_times: Vec<f64>,
    pub series: Vec<SeriesView>,
    pub ground_x: Vec<f64>,
    pub ground_h: Vec<f64>,
    pub craters: Vec<Crater>,
    /// Vertical exaggeration of the craters (mm-deep in a m-wide view).
    pub crater_scale: f64,
    /// Typical length (leg rest length): sizes of the body and spring.
    pub scale: f64,
    /// Width of the view, grid spacing, trail length in frames.
    pub view_width: f64,
    pub grid: f64,
    pub trail: usize,
    /// Time units played per second at speed 1.
    pub playback: f64,
    /// Width of the time plots' window around the cursor (0: the whole run).
    pub plot_window: f64,
    /// Ground regions: where each starts and its label (paper 1's courses).
    pub regions: Vec<(f64, String)>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SeriesView {
    pub name: String,
    pub unit: String,
    /// NaN where the quantity is undefined (leg length in flight); JSON null in the file.
    #[serde(deserialize_with = "nan_for_null")]
    pub values: Vec<f64>,
}

/// JSON has no NaN: serde_json writes it as null; read null back as NaN.
fn nan_for_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v: Vec<Option<f64>> = Deserialize::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// A crater of the viscoplastic ground: where, how wide, its depth over time ((t, depth) pairs).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Crater {
    pub x: f64,
    pub width: f64,
    pub depth: f64,
    /// Time of the first strike.
    pub t: f64,
    pub depth_at: Vec<(f64, f64)>,
}

/// Indices of the frames kept: at most `max`, evenly spaced in time, plus the first and last
/// sample and every phase change (so touchdown and liftoff are never skipped).
fn keep(t: &[f64], stance: &[u8], max: usize) -> Vec<usize> {
    let n = t.len();
    if n <= max {
        return (0..n).collect();
    }
    let dt = (t[n - 1] - t[0]) / max as f64;
    let mut out = vec![0];
    let mut next = t[0] + dt;
    for i in 1..n {
        let edge = stance[i] != stance[i - 1] || (i + 1 < n && stance[i + 1] != stance[i]);
        if t[i] >= next || edge || i == n - 1 {
            out.push(i);
            while next <= t[i] {
                next += dt;
            }
        }
    }
    out
}

impl RunView {
    /// The body's horizontal range over the run (infinite bounds when there are no frames).
    fn body_span(&self) -> (f64, f64) {
        self.body_x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &x| (a.0.min(x), a.1.max(x)))
    }
    /// Keeps only the frames `keep` selects in every per-frame vector.
    fn decimate(mut self) -> Self {
        let idx = keep(&self.t, &self.stance, MAX_FRAMES);
        if idx.len() == self.t.len() {
            return self;
        }
        let pick = |v: &[f64]| idx.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        self.t = pick(&self.t);
        self.body_x = pick(&self.body_x);
        self.body_z = pick(&self.body_z);
        self.foot_x = pick(&self.foot_x);
        self.foot_z = pick(&self.foot_z);
        self.force_x = self.force_x.as_deref().map(pick);
        self.force_z = self.force_z.as_deref().map(pick);
        self.stance = idx.iter().map(|&i| self.stance[i]).collect();
        self.stride = idx.iter().map(|&i| self.stride[i]).collect();
        for s in &mut self.series {
            s.values = pick(&s.values);
        }
        // A crater's depth history is sampled at frame times: keep the kept frames' entries (and
        // its last, the final depth).
        for c in &mut self.craters {
            let last = c.depth_at.last().copied();
            let mut kept = self.t.iter().peekable();
            c.depth_at.retain(|&(t, _)| {
                while kept.next_if(|&&k| k < t).is_some() {}
                kept.peek().is_some_and(|&&k| k == t)
            });
            if let Some(l) = last {
                if c.depth_at.last() != Some(&l) {
                    c.depth_at.push(l);
                }
            }
        }
        self
    }
}

/// The page of a SLIP-family trajectory (paper 2; non-dimensional: lengths in r0, time in
/// sqrt(r0/g), forces in m g). `k`, `c`: the leg; `theta_td`: the leg angle held in flight.
pub fn slip_page(title: &str, traj: &Trajectory, k: f64, c: f64, theta_td: f64, terrain: &dyn Terrain) -> Page {
    let mut v = RunView {
        name: title.into(),
        scale: 1.0,
        view_width: 6.0,
        grid: 1.0,
        trail: 100_000,
        playback: 1.0,
        crater_scale: 1.0,
        force_scale: 0.02,
        ..RunView::default()
    };
    let (mut e, mut len, mut force, mut torque) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut fx, mut fz) = (Vec::new(), Vec::new());
    for s in &traj.samples {
        let stride = traj.strides.get(s.stride);
        let stance = s.phase == PhaseName::Stance;
        let toe = stride.and_then(|st| st.toe).filter(|_| stance);
        let (foot, r) = match toe {
            Some(toe) => (toe, ((s.y - toe.0).powi(2) + (s.z - toe.1).powi(2)).sqrt()),
            None => ((s.y + theta_td.sin(), s.z - theta_td.cos()), 1.0),
        };
        // Axial leg force k (1 - r) - c rdot (massless leg; it pushes the body away from the toe).
        let (ux, uz) = ((s.y - foot.0) / r, (s.z - foot.1) / r);
        let rdot = ux * s.ydot + uz * s.zdot;
        let f = if stance { (k * (1.0 - r) - c * rdot).max(0.0) } else { 0.0 };
        v.t.push(s.t);
        v.body_x.push(s.y);
        v.body_z.push(s.z);
        v.foot_x.push(foot.0);
        v.foot_z.push(foot.1);
        v.stance.push(u8::from(stance));
        v.stride.push(s.stride as u32 + 1);
        fx.push(f * ux);
        fz.push(f * uz);
        let spring = if stance { 0.5 * k * (1.0 - r).powi(2) } else { 0.0 };
        e.push(0.5 * (s.ydot * s.ydot + s.zdot * s.zdot) + s.z + spring);
        len.push(if stance { r } else { f64::NAN });
        force.push(f);
        torque.push(if stance { s.torque } else { f64::NAN });
    }
    v.stride_times = traj.strides.iter().map(|s| s.start.t).collect();
    v.force_x = Some(fx);
    v.force_z = Some(fz);
    v.series = vec![
        SeriesView { name: "energy: kinetic + potential + spring".into(), unit: "m g r0".into(), values: e },
        SeriesView { name: "leg length r (stance)".into(), unit: "r0".into(), values: len },
        SeriesView { name: "leg force".into(), unit: "m g".into(), values: force },
        SeriesView { name: "hip torque (stance)".into(), unit: "m g r0".into(), values: torque },
    ];
    let (lo, hi) = v.body_span();
    let (lo, hi) = if lo.is_finite() { (lo - 4.0, hi + 4.0) } else { (-4.0, 4.0) };
    let n = 2000;
    v.ground_x = (0..=n).map(|i| lo + (hi - lo) * i as f64 / n as f64).collect();
    v.ground_h = v.ground_x.iter().map(|&x| terrain.height(x)).collect();
    v.plot_window = 12.0;
    v.legend = "blue: body; black spring: leg in flight (held at theta_td, rest length); orange: leg in stance, drawn at its length; green arrow: the ground's force on the foot (along the leg)".into();
    Page {
        title: title.into(),
        meta: format!("{} strides; non-dimensional units (paper 2, Table 1): lengths in leg rest lengths r0, time in sqrt(r0/g), forces in m g; k = {k}, c = {c}", traj.strides.len()),
        length_unit: "r0".into(),
        time_unit: "sqrt(r0/g)".into(),
        runs: vec![v.decimate()],
    }
}

/// One run of the Detailed Model (paper 1; SI units). `leg_length`: the rest length [m], `mass`:
/// the body mass [kg], `gravity` [m/s^2], `footprint`: crater radius [m].
pub fn monopod_view(name: &str, run: &MonopodRun, leg_length: f64, mass: f64, gravity: f64, footprint: f64) -> RunView {
    let s: &[Sample] = &run.samples;
    let mut v = RunView {
        name: name.into(),
        scale: leg_length,
        view_width: 8.0 * leg_length,
        grid: 0.5,
        trail: 100_000,
        playback: 1.0,
        crater_scale: 100.0,
        ..RunView::default()
    };
    let apex_times: Vec<f64> = run.strides.iter().map(|r| r.t_apex).collect();
    let fmax = s.iter().map(|x| x.f_normal.abs().max(x.f_tangential.abs())).fold(1e-9, f64::max);
    v.force_scale = 0.6 * leg_length / fmax;
    let (mut fx, mut fz, mut energy) = (Vec::new(), Vec::new(), Vec::new());
    for (i, x) in s.iter().enumerate() {
        let (sg, cg) = x.gamma.sin_cos();
        v.t.push(x.t);
        v.body_x.push(x.body_x);
        v.body_z.push(x.body_y);
        v.foot_x.push(x.body_x + x.l * sg);
        v.foot_z.push(x.body_y - x.l * cg);
        v.stance.push(u8::from(x.stance));
        v.stride.push(apex_times.iter().filter(|&&ta| ta <= x.t).count().max(1) as u32);
        fx.push(if x.stance { x.f_tangential } else { 0.0 });
        fz.push(if x.stance { x.f_normal } else { 0.0 });
        // Body energy m g y + m |v|^2 / 2, the velocity by central differences of the samples.
        let (a, b) = (s[i.saturating_sub(1)], s[(i + 1).min(s.len() - 1)]);
        let dt = b.t - a.t;
        let speed2 = if dt > 0.0 {
            ((b.body_x - a.body_x) / dt).powi(2) + ((b.body_y - a.body_y) / dt).powi(2)
        } else {
            f64::NAN
        };
        energy.push(mass * gravity * x.body_y + 0.5 * mass * speed2);
    }
    v.stride_times = apex_times;
    v.series = vec![
        SeriesView { name: "body energy m g y + m v^2 / 2".into(), unit: "J".into(), values: energy },
        SeriesView { name: "leg length l".into(), unit: "m".into(), values: s.iter().map(|x| x.l).collect() },
        SeriesView {
            name: "normal ground force".into(),
            unit: "N".into(),
            values: s.iter().map(|x| x.f_normal).collect(),
        },
        SeriesView {
            name: "tangential ground force".into(),
            unit: "N".into(),
            values: s.iter().map(|x| x.f_tangential).collect(),
        },
        SeriesView { name: "hip torque".into(), unit: "N m".into(), values: s.iter().map(|x| x.torque).collect() },
    ];
    v.force_x = Some(fx);
    v.force_z = Some(fz);
    // Craters: each spot of the ground memory, its depth following the foot's penetration while
    // struck and the permanent depth y_e after (the final y_e, reached over its impacts).
    for &(cx, spot) in &run.ground_memory.spots {
        let mut depth_at = Vec::new();
        let mut deepest: f64 = 0.0;
        let mut first = None;
        for (i, x) in s.iter().enumerate() {
            let (foot_x, foot_z) = (v.foot_x[i], v.foot_z[i]);
            if x.stance && (foot_x - cx).abs() <= footprint.max(1e-3) {
                first.get_or_insert(x.t);
                deepest = deepest.max(-foot_z);
                depth_at.push((x.t, (-foot_z).max(0.0)));
            } else if first.is_some() && depth_at.last().is_some_and(|d: &(f64, f64)| d.1 > spot.y_e.min(deepest)) {
                depth_at.push((x.t, spot.y_e.min(deepest)));
            }
        }
        if let Some(t) = first {
            v.craters.push(Crater { x: cx, width: 3.0 * footprint.max(0.005), depth: spot.y_e, t, depth_at });
        }
    }
    let (lo, hi) = v.body_span();
    let (lo, hi) = if lo.is_finite() { (lo - 5.0 * leg_length, hi + 5.0 * leg_length) } else { (-1.0, 1.0) };
    v.ground_x = vec![lo, hi];
    v.ground_h = vec![0.0, 0.0];
    v.plot_window = 3.0;
    v.legend = "blue: body; black spring: leg in flight, orange: in stance (drawn at its length l); green arrow: ground force on the foot; craters: permanent deformation of the viscoplastic ground".into();
    v.decimate()
}

/// One drop onto compliant ground (paper 1, Sect. 3), in mm: the body (a disc resting on the
/// contact point) pressed into the ground, the crater under it, the ground force; the impact is
/// played over about four seconds at 1x.
pub fn drop_view(label: &str, samples: &[ImpactSample], rebounds: &[[f64; 2]]) -> RunView {
    let radius = 8.0; // drawn size of the body [mm]
    let mut v = RunView {
        name: label.into(),
        scale: 20.0,
        view_width: 80.0,
        grid: 5.0,
        trail: 0,
        crater_scale: 1.0,
        phase_names: vec!["IN THE AIR".into(), "IN CONTACT".into()],
        shape: "ball".into(),
        ..RunView::default()
    };
    let fmax = samples.iter().map(|x| x.force.abs()).fold(1e-9, f64::max);
    v.force_scale = 15.0 / fmax;
    let in_air = |t: f64| rebounds.iter().any(|[a, b]| t > *a && t < *b);
    let mut depth_at = Vec::new();
    for x in samples {
        let d = 1e3 * x.depth; // mm into the ground
        let contact = x.force > 0.0 && !in_air(x.t);
        v.t.push(x.t);
        v.body_x.push(0.0);
        v.body_z.push(radius - d);
        v.foot_x.push(0.0);
        v.foot_z.push(-d);
        v.stance.push(u8::from(contact));
        v.stride.push(1);
        depth_at.push((x.t, d.max(0.0)));
    }
    let (t0, t1) = (v.t.first().copied().unwrap_or(0.0), v.t.last().copied().unwrap_or(1.0));
    v.playback = ((t1 - t0) / 4.0).max(1e-6);
    v.force_x = Some(vec![0.0; samples.len()]);
    v.force_z = Some(samples.iter().map(|x| x.force.max(0.0)).collect());
    let deepest = depth_at.iter().map(|d| d.1).fold(0.0, f64::max);
    v.craters.push(Crater { x: 0.0, width: 2.5 * radius, depth: deepest, t: t0, depth_at });
    v.series = vec![
        SeriesView {
            name: "penetration".into(),
            unit: "mm".into(),
            values: samples.iter().map(|x| 1e3 * x.depth).collect(),
        },
        SeriesView {
            name: "penetration rate dp/dt".into(),
            unit: "m/s".into(),
            values: samples.iter().map(|x| x.velocity).collect(),
        },
        SeriesView { name: "ground force".into(), unit: "N".into(), values: samples.iter().map(|x| x.force).collect() },
    ];
    v.ground_x = vec![-100.0, 100.0];
    v.ground_h = vec![0.0, 0.0];
    v.legend = "blue: the dropped body, resting on its contact point (orange dot in contact); green arrow: ground force; the surface follows the body down and keeps the permanent depth (to scale, in mm)".into();
    v.decimate()
}

/// The pushed block of paper 1, eq. 23 (SI units; x along the plane): the block, the friction
/// force on it as an arrow, stick and slip as phases.
pub fn slide_view(name: &str, samples: &[SlideSample]) -> RunView {
    let size = 0.2; // drawn width of the block [m]
    let mut v = RunView {
        name: name.into(),
        scale: size,
        grid: 0.1,
        trail: 0,
        playback: 1.0,
        crater_scale: 1.0,
        shape: "block".into(),
        phase_names: vec!["STICK".into(), "SLIP forward".into(), "SLIP backward".into()],
        ..RunView::default()
    };
    let fmax = samples.iter().map(|p| p.friction.abs()).fold(1e-9, f64::max);
    v.force_scale = 1.5 * size / fmax;
    for p in samples {
        v.t.push(p.t);
        v.body_x.push(p.x);
        v.body_z.push(0.3 * size);
        v.foot_x.push(p.x);
        v.foot_z.push(0.0);
        v.stance.push(match p.slip {
            0 => 0,
            d if d > 0 => 1,
            _ => 2,
        });
        v.stride.push(1);
    }
    v.force_x = Some(samples.iter().map(|p| p.friction).collect());
    v.force_z = Some(vec![0.0; samples.len()]);
    v.series = vec![
        SeriesView { name: "position x".into(), unit: "m".into(), values: samples.iter().map(|p| p.x).collect() },
        SeriesView { name: "velocity".into(), unit: "m/s".into(), values: samples.iter().map(|p| p.v).collect() },
        SeriesView {
            name: "push - m g sin(incline)".into(),
            unit: "N".into(),
            values: samples.iter().map(|p| p.drive).collect(),
        },
        SeriesView { name: "friction".into(), unit: "N".into(), values: samples.iter().map(|p| p.friction).collect() },
    ];
    let (lo, hi) = v.body_span();
    let (lo, hi) = if lo.is_finite() { (lo, hi) } else { (0.0, 0.0) };
    v.view_width = (hi - lo + 6.0 * size).max(1.0);
    v.ground_x = vec![lo - v.view_width, hi + v.view_width];
    v.ground_h = vec![0.0, 0.0];
    v.legend = "blue block on the plane (x along the plane); outline orange while it slides; green arrow: the friction force on the block (it balances the push while sticking, -mu_c N against the motion while sliding)".into();
    v.decimate()
}

/// The vertical hopper (two masses on one spot of viscoplastic ground; SI units): the body
/// (upper mass), the leg spring to the foot (lower mass), the crater deepening under it.
pub fn hopper_view(name: &str, hopper: &VerticalHopper, out: &HopperOutcome) -> RunView {
    let b = &hopper.body;
    let m = &out.motion;
    let mut v = RunView {
        name: name.into(),
        scale: b.length,
        view_width: 4.0 * b.length,
        grid: 0.1,
        trail: 0,
        playback: 0.25,
        crater_scale: 20.0,
        ..RunView::default()
    };
    let fmax = m.iter().map(|p| p.ground_force).fold(1e-9, f64::max);
    v.force_scale = 0.5 * b.length / fmax;
    let mut hop = 1;
    let mut depth_at = Vec::new();
    let mut deepest: f64 = 0.0;
    for (i, p) in m.iter().enumerate() {
        let contact = p.contact;
        if contact && i > 0 && !m[i - 1].contact {
            hop += 1;
            v.stride_times.push(p.t);
        }
        v.t.push(p.t);
        v.body_x.push(0.0);
        v.body_z.push(p.body);
        v.foot_x.push(0.0);
        v.foot_z.push(p.foot);
        v.stance.push(u8::from(contact));
        v.stride.push(hop);
        if contact {
            deepest = deepest.max(-p.foot);
            depth_at.push((p.t, (-p.foot).max(0.0)));
        } else if depth_at.last().is_some_and(|d| d.1 > out.crater_depth.min(deepest)) {
            depth_at.push((p.t, out.crater_depth.min(deepest)));
        }
    }
    let t0 = m.first().map_or(0.0, |p| p.t);
    v.stride_times.insert(0, t0);
    v.force_x = Some(vec![0.0; m.len()]);
    v.force_z = Some(m.iter().map(|p| p.ground_force).collect());
    v.craters.push(Crater { x: 0.0, width: 0.05, depth: out.crater_depth, t: t0, depth_at });
    // Mechanical energy, the velocities by central differences of the samples.
    let energy = (0..m.len())
        .map(|i| {
            let (a, c) = (m[i.saturating_sub(1)], m[(i + 1).min(m.len() - 1)]);
            let dt = c.t - a.t;
            if dt <= 0.0 {
                return f64::NAN;
            }
            let (vu, vl) = ((c.body - a.body) / dt, (c.foot - a.foot) / dt);
            let p = m[i];
            0.5 * b.upper * vu * vu
                + 0.5 * b.lower * vl * vl
                + b.gravity * (b.upper * p.body + b.lower * p.foot)
                + 0.5 * b.k * (p.body - p.foot - b.length).powi(2)
        })
        .collect();
    v.series = vec![
        SeriesView { name: "body height".into(), unit: "m".into(), values: m.iter().map(|p| p.body).collect() },
        SeriesView { name: "mechanical energy".into(), unit: "J".into(), values: energy },
        SeriesView { name: "leg length".into(), unit: "m".into(), values: m.iter().map(|p| p.body - p.foot).collect() },
        SeriesView {
            name: "ground force".into(),
            unit: "N".into(),
            values: m.iter().map(|p| p.ground_force).collect(),
        },
        SeriesView { name: "leg thrust".into(), unit: "N".into(), values: m.iter().map(|p| p.thrust).collect() },
    ];
    v.ground_x = vec![-1.0, 1.0];
    v.ground_h = vec![0.0, 0.0];
    v.plot_window = 1.0;
    v.legend = "blue: body (upper mass); black spring: leg in the air, orange: foot on the ground; green arrow: ground force; the crater under the foot (depth drawn x20) deepens hop by hop; played at quarter speed".into();
    v.decimate()
}

/// Writes `dir/animation.html` (and `animation.json`, its data).
pub fn write(dir: &Path, page: &Page) -> Result<PathBuf, StudyError> {
    let json = serde_json::to_string(page).map_err(|e| StudyError::Store(e.to_string()))?;
    write_atomic(&dir.join("animation.json"), json.as_bytes())?;
    render(dir, &json)
}

/// The page's HTML: the template with the data inlined.
pub fn html(json: &str) -> String {
    // Inside <script> a "</" could end the element: JSON allows the escape "<\/".
    TEMPLATE.replacen(PLACEHOLDER, &json.replace("</", "<\\/"), 1)
}

fn render(dir: &Path, json: &str) -> Result<PathBuf, StudyError> {
    let path = dir.join("animation.html");
    write_atomic(&path, html(json).as_bytes())?;
    Ok(path)
}

/// `hoplab animate DIR`: rebuilds DIR/animation.html from DIR/animation.json.
pub fn rebuild(dir: &Path) -> Result<PathBuf, StudyError> {
    let path = dir.join("animation.json");
    let json = std::fs::read_to_string(&path).map_err(|e| {
        StudyError::Store(format!(
            "reading {}: animate needs the folder of a `hoplab trajectory` or `hoplab run` (it has animation.json): {e}",
            path.display()
        ))
    })?;
    let page: Page = serde_json::from_str(&json)
        .map_err(|e| StudyError::Store(format!("{} is not an animation's data: {e}", path.display())))?;
    if page.runs.is_empty() || page.runs.iter().any(|r| r.t.is_empty()) {
        return Err(StudyError::Store(format!("{}: a run without samples has nothing to animate", path.display())));
    }
    render(dir, &json)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_phase_changes_and_bounds_the_frames() {
        let n = 50_000;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-3).collect();
        let stance: Vec<u8> = (0..n).map(|i| u8::from((i / 777) % 2 == 1)).collect();
        let k = keep(&t, &stance, 1000);
        assert!(k.len() < 1000 + 4 * (n / 777) + 2, "{}", k.len());
        assert_eq!((k[0], *k.last().unwrap()), (0, n - 1));
        for i in 1..n {
            if stance[i] != stance[i - 1] {
                assert!(k.contains(&i) && k.contains(&(i - 1)), "phase change at {i} dropped");
            }
        }
        assert!(k.windows(2).all(|w| w[0] < w[1]));
    }

    /// The hopper's page stays small however long the run: frames and the crater's depth history
    /// are bounded, every contact starts a stride, and the crater ends at the run's permanent depth.
    #[test]
    fn hopper_view_is_bounded_and_ends_at_the_crater_depth() {
        let h = VerticalHopper::benchmark(2.9);
        let out = h.run(&crate::hybrid::Settings::with_tolerance(1e-10, 1e-12), 1e-4).unwrap();
        assert!(out.motion.len() > 10 * MAX_FRAMES);
        let v = hopper_view("h", &h, &out);
        assert!(v.t.len() <= MAX_FRAMES + 4 * out.contacts as usize + 2, "{} frames", v.t.len());
        assert_eq!(v.stride_times.len(), out.contacts as usize);
        let c = &v.craters[0];
        assert!(c.depth_at.len() <= v.t.len() + 1 && c.depth_at.len() > 2 * out.contacts as usize);
        // In the air the crater is the permanent depth; in contact the foot is at or below it.
        let last = c.depth_at.last().unwrap().1;
        match v.stance.last() {
            Some(0) => assert!((last - out.crater_depth).abs() < 1e-15, "{last} vs {}", out.crater_depth),
            _ => assert!(last >= out.crater_depth - 1e-15, "{last} vs {}", out.crater_depth),
        }
        assert!(v.series.iter().all(|s| s.values.len() == v.t.len()));
    }

    /// `hoplab animate DIR` rebuilds the same page from animation.json, NaNs included.
    #[test]
    fn a_page_rebuilds_from_its_data() {
        let mut run = RunView { t: vec![0.0, 1.0], stance: vec![0, 1], ..RunView::default() };
        run.series = vec![SeriesView { name: "r".into(), unit: "r0".into(), values: vec![f64::NAN, 0.9] }];
        let page = Page {
            title: "t".into(),
            meta: String::new(),
            length_unit: "r0".into(),
            time_unit: "s".into(),
            runs: vec![run],
        };
        let dir = std::env::temp_dir().join(format!("hoplab-animate-rebuild-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let first = std::fs::read(write(&dir, &page).unwrap()).unwrap();
        std::fs::remove_file(dir.join("animation.html")).unwrap();
        assert_eq!(std::fs::read(rebuild(&dir).unwrap()).unwrap(), first);
        let back: Page = serde_json::from_str(&std::fs::read_to_string(dir.join("animation.json")).unwrap()).unwrap();
        assert!(back.runs[0].series[0].values[0].is_nan() && back.runs[0].series[0].values[1] == 0.9);
        let _ = std::fs::remove_dir_all(&dir);
        assert!(rebuild(&dir).unwrap_err().to_string().contains("animation.json"));
    }

    #[test]
    fn the_page_is_self_contained() {
        let page = Page {
            title: "</script><b>x".into(),
            meta: String::new(),
            length_unit: "m".into(),
            time_unit: "s".into(),
            runs: vec![],
        };
        let dir = std::env::temp_dir().join(format!("hoplab-animate-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let html = std::fs::read_to_string(write(&dir, &page).unwrap()).unwrap();
        assert!(!html.contains(PLACEHOLDER));
        assert_eq!(html.matches("</script>").count(), 2, "the data cannot close its script element");
        for attr in ["src=", "href="] {
            assert!(!html.contains(attr), "{attr} in a self-contained page");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
