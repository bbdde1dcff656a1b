//! Sampled trajectories over several strides: flight in closed form, stance from the model's
//! dense output or closed form. For plots and CSV output; the apex map itself samples nothing.

use crate::ground::Terrain;
use crate::hybrid::Settings;
use crate::models::apex_map::{stride, Apex, Stride};
use crate::models::flight::{to_cartesian, Cartesian};
use crate::models::{Control, Stance, StanceSamples};

/// Phase of a trajectory sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PhaseName {
    Flight,
    Stance,
}

/// One sample of the body path. Leg quantities are those of stance (NaN in flight).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PathSample {
    pub stride: usize,
    pub phase: PhaseName,
    pub t: f64,
    pub y: f64,
    pub z: f64,
    pub ydot: f64,
    pub zdot: f64,
    pub r: f64,
    pub theta: f64,
    pub torque: f64,
    pub dr_act: f64,
}

/// A sampled multi-stride run.
#[derive(Debug, Clone)]
pub struct Trajectory {
    pub strides: Vec<Stride>,
    pub samples: Vec<PathSample>,
}

fn flight_samples(out: &mut Vec<PathSample>, stride_no: usize, from: &Cartesian, t0: f64, duration: f64, dt: f64) {
    let n = (duration / dt).ceil().max(1.0) as usize;
    for i in 0..=n {
        let tau = duration * i as f64 / n as f64;
        let b = from.ballistic(tau);
        out.push(PathSample {
            stride: stride_no,
            phase: PhaseName::Flight,
            t: t0 + tau,
            y: b.y,
            z: b.z,
            ydot: b.ydot,
            zdot: b.zdot,
            r: f64::NAN,
            theta: f64::NAN,
            torque: 0.0,
            dr_act: 0.0,
        });
    }
}

/// Runs up to `n` strides from `start`, sampling every `dt`.
pub fn simulate<S: Stance, T: Terrain>(
    model: &S,
    terrain: &T,
    start: Apex,
    control: &Control,
    n: usize,
    dt: f64,
    settings: &Settings,
) -> Trajectory {
    let mut strides = Vec::new();
    let mut samples = Vec::new();
    let mut apex = start;
    for i in 0..n {
        let mut st = StanceSamples { dt, samples: Vec::new() };
        let s = stride(model, terrain, apex, control, settings, Some(&mut st));
        let a0 = Cartesian { y: apex.y, z: apex.z, ydot: apex.vy, zdot: 0.0 };
        if let (Some(td), Some(toe)) = (s.touchdown, s.toe) {
            flight_samples(&mut samples, i, &a0, apex.t, td.t - apex.t, dt);
            for ss in &st.samples {
                let b = to_cartesian(&ss.x, toe.0, toe.1);
                samples.push(PathSample {
                    stride: i,
                    phase: PhaseName::Stance,
                    t: td.t + ss.t,
                    y: b.y,
                    z: b.z,
                    ydot: b.ydot,
                    zdot: b.zdot,
                    r: ss.x[0],
                    theta: ss.x[1],
                    torque: ss.torque,
                    dr_act: ss.dr_act,
                });
            }
        }
        if let (Some(lo), Ok(next)) = (s.liftoff, &s.next) {
            let b_lo = Cartesian { y: lo.y, z: lo.z, ydot: lo.ydot, zdot: lo.zdot };
            flight_samples(&mut samples, i, &b_lo, lo.t, next.t - lo.t, dt);
        }
        let next = s.next.clone();
        strides.push(s);
        match next {
            Ok(a) => apex = a,
            Err(_) => break,
        }
    }
    Trajectory { strides, samples }
}
