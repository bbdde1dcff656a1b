//! Hopping controllers. Paper 1's, for the Detailed Model: each a policy that acts at the stride
//! events (liftoff, apex) and sets the flight servo's touchdown angle and the stance torque.
//! They see only what the paper's sensors give (ground forces, leg angle and length, body
//! state), never the ground parameters. Paper 2's, for the SLIP family: an [`ApexController`]
//! picks each stride's control at its apex (`deadbeat`, the inverse of the apex map).

pub mod deadbeat;
pub mod mp_simple;
pub mod noisy;
pub mod raibert;
pub mod xmp2;

/// A SLIP-family controller that acts once per stride, at the apex: the next stride's control
/// from the apex state and the previous stride's control (paper 2, Sect. 5.2).
#[allow(async_fn_in_trait)]
pub trait ApexController {
    fn control(
        &mut self,
        apex: crate::models::apex_map::Apex,
        previous: &crate::models::Control,
    ) -> crate::models::Control;
    /// [`ApexController::control`] with the strides it evaluates on `engine` (in a lane of a
    /// batch); controllers that evaluate none decide at once.
    async fn control_on(
        &mut self,
        _engine: crate::models::StanceEngine<'_>,
        apex: crate::models::apex_map::Apex,
        previous: &crate::models::Control,
    ) -> crate::models::Control {
        self.control(apex, previous)
    }
    /// Evaluations of the apex map so far (its cost).
    fn evaluations(&self) -> usize {
        0
    }
}

/// What the controller learns from one stance (the paper's sensors: ground forces, leg angle and
/// length, body state; never the ground parameters).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct StanceRecord {
    pub t_touchdown: f64,
    pub t_liftoff: f64,
    /// Body [x, y, xdot, ydot] at touchdown and liftoff.
    pub body_td: [f64; 4],
    pub body_lo: [f64; 4],
    pub gamma_td: f64,
    pub gamma_lo: f64,
    /// Foot height at liftoff [m] (minus the crater depth).
    pub y_ft_lo: f64,
    /// Lowest body height during the stance [m].
    pub y_min: f64,
    /// The touchdown angle commanded for this stance's flight, and the stance torque applied.
    pub gamma_cmd: f64,
    pub torque: f64,
    /// Time spent slipping [s], impact instances, recompressions.
    pub slip_time: f64,
    /// The slip right after touchdown [s] (until the first stick), which x-MP-II compensates.
    pub slip_start: f64,
    /// Leg length, its rate and the leg's angular rate at liftoff.
    pub l_lo: f64,
    pub ldot_lo: f64,
    pub gammadot_lo: f64,
    /// The robot's mechanical energy at liftoff (eq. 44: body and leg, kinetic, potential and
    /// spring) [J], from the measured body state, leg angle, length and their rates.
    pub energy_lo: f64,
    pub instances: u32,
    /// Stick-slip switches in the stance.
    pub friction_switches: u32,
    pub recompressions: u32,
    /// Work over the stance [J]: absorbed by the ground (normal), by friction, by the dampers;
    /// done by the actuator.
    pub ground_work: f64,
    pub friction_work: f64,
    pub damper_work: f64,
    pub actuator_work: f64,
    /// Work over the flight before this stance [J]: by the actuator (the PD servo) and the dampers.
    pub flight_actuator_work: f64,
    pub flight_damper_work: f64,
}

/// A hopping controller: sets the touchdown angle the flight servo aims for and the stance torque,
/// and updates them at the stride events. Called only at events, never in the stepping loop.
pub trait Controller {
    fn name(&self) -> &'static str;
    /// The touchdown angle the flight PD servo (eq. 5) aims for [rad].
    fn gamma_td(&self) -> f64;
    /// The constant stance torque [N m] (saturated at tau_max by the runner).
    fn stance_torque(&self) -> f64;
    /// Slip compensation: apply this torque for this long after touchdown, before the stance
    /// torque ([s], [N m]; none by default).
    fn slip_compensation(&self) -> (f64, f64) {
        (0.0, 0.0)
    }
    /// Called at every liftoff with the stance just ended, and the set point of the next stride.
    fn on_liftoff(&mut self, stance: &StanceRecord, set: SetPoint);
    /// What the controller planned for the next stride in its own terms (recorded per stride).
    fn record(&self) -> ControllerRecord {
        ControllerRecord::None
    }
    /// Called at every flight apex with the body state [x, y, xdot, ydot], the robot's energy
    /// (from the sensed body and leg state) and its ordered part, the apex motion of eq. 43
    /// (the rest is the leg ringing on its spring and swinging) [J].
    fn on_apex(&mut self, _body: [f64; 4], _energy: f64, _ordered: f64) {}
}

/// A controller's own account of the stride it planned at a liftoff, one variant per controller
/// that keeps one.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ControllerRecord {
    /// Nothing beyond the touchdown angle and the torque (Raibert's controller).
    #[default]
    None,
    /// x-MP-II and MP: the prediction behind the next stride.
    XMp2(xmp2::PlanRecord),
}

/// The commanded apex height [m] and forward speed [m/s].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SetPoint {
    pub h_des: f64,
    pub xdot_des: f64,
}
