//! A controller that senses through noise: every quantity it is given at the stride events (leg
//! length and angle and their rates, the body's velocities at touchdown, liftoff and apex, the
//! foot height) gets Gaussian noise, drawn from a seeded stream. The paper expects x-MP-II to be
//! robust to measurement noise (Sect. 4, Discussion); this is how hoplab tests it.

use super::{Controller, ControllerRecord, SetPoint, StanceRecord};
use crate::random::SplitMix64;

/// Standard deviations of the sensed quantities (a Monte Carlo level's fields; the level refuses
/// unknown ones).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Deserialize, serde::Serialize)]
pub struct SensorNoise {
    /// Leg length, lowest body height and foot height [m].
    #[serde(default)]
    pub length_sd: f64,
    /// Leg angle at touchdown and liftoff [rad].
    #[serde(default)]
    pub angle_sd: f64,
    /// Body velocity components and the leg's length rate [m/s]; the leg's angular rate gets
    /// speed_sd / L [rad/s].
    #[serde(default)]
    pub speed_sd: f64,
}

/// `inner` fed through `noise`. `mass` and `length` are the body mass and leg length as the
/// controller knows them; the runner's energies come from the simulated robot, whose body mass is
/// `true_mass`: they are restated with `mass` (the controller computes energies from its sensed
/// state and its own model), and kept consistent with the sensed velocities.
pub struct Noisy {
    pub inner: Box<dyn Controller>,
    pub noise: SensorNoise,
    pub draw: SplitMix64,
    pub mass: f64,
    pub true_mass: f64,
    pub gravity: f64,
    pub length: f64,
}

impl Noisy {
    fn n(&mut self, sd: f64) -> f64 {
        if sd > 0.0 {
            sd * self.draw.gaussian()
        } else {
            0.0
        }
    }
    /// Noise on a body state's velocities, and the change of the body's energy from the
    /// simulated one (true mass, true velocities) to the sensed one (known mass, noisy velocities).
    fn body(&mut self, b: &mut [f64; 4]) -> f64 {
        let (dx, dy) = (self.n(self.noise.speed_sd), self.n(self.noise.speed_sd));
        let before = 0.5 * self.true_mass * (b[2] * b[2] + b[3] * b[3]) + self.true_mass * self.gravity * b[1];
        (b[2], b[3]) = (b[2] + dx, b[3] + dy);
        0.5 * self.mass * (b[2] * b[2] + b[3] * b[3]) + self.mass * self.gravity * b[1] - before
    }
}

impl Controller for Noisy {
    fn name(&self) -> &'static str {
        self.inner.name()
    }
    fn gamma_td(&self) -> f64 {
        self.inner.gamma_td()
    }
    fn stance_torque(&self) -> f64 {
        self.inner.stance_torque()
    }
    fn slip_compensation(&self) -> (f64, f64) {
        self.inner.slip_compensation()
    }
    fn record(&self) -> ControllerRecord {
        self.inner.record()
    }
    fn on_liftoff(&mut self, stance: &StanceRecord, set: SetPoint) {
        let mut s = *stance;
        let (l, a, v) = (self.noise.length_sd, self.noise.angle_sd, self.noise.speed_sd);
        s.l_lo += self.n(l);
        s.y_min += self.n(l);
        s.y_ft_lo += self.n(l);
        s.gamma_td += self.n(a);
        s.gamma_lo += self.n(a);
        s.ldot_lo += self.n(v);
        s.gammadot_lo += self.n(v / self.length);
        self.body(&mut s.body_td);
        let de = self.body(&mut s.body_lo);
        s.energy_lo += de;
        self.inner.on_liftoff(&s, set);
    }
    fn on_apex(&mut self, body: [f64; 4], energy: f64, ordered: f64) {
        let mut b = body;
        let de = self.body(&mut b);
        self.inner.on_apex(b, energy + de, ordered + de);
    }
}
