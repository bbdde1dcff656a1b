//! Typed failures of the hybrid-dynamics engine.

use thiserror::Error;

/// Why the engine could not continue a phase. Every variant names where it happened.
#[derive(Debug, Clone, PartialEq, Error, serde::Serialize)]
pub enum EngineError {
    /// The error controller asked for a step below the floor `h_min`: the problem is too stiff for the
    /// method, or the vector field is discontinuous inside the phase.
    #[error("step-size collapse at t = {t:.6e}: step {h:.3e} below the minimum {h_min:.3e} (stiff or discontinuous dynamics; use a stiff method or loosen the tolerance)")]
    StepSizeCollapse { t: f64, h: f64, h_min: f64 },
    /// The state or its derivative became NaN or infinite.
    #[error("non-finite state at t = {t:.6e} (the dynamics blew up: check the parameters)")]
    NonFinite { t: f64 },
    /// More than `Settings::chatter_events` events (inside a phase, or mode switches of the
    /// driver) within `Settings::chatter_window`: Zeno-like chattering.
    #[error("chattering: {count} events within {window:.3e} time units ending at t = {t:.6e}")]
    Chattering { t: f64, count: usize, window: f64 },
    /// The step budget of the phase ran out.
    #[error("step budget of {max_steps} steps exhausted at t = {t:.6e}")]
    TooManySteps { t: f64, max_steps: usize },
    /// A root finder was given an interval without a sign change, or did not converge.
    #[error("event location failed at t = {t:.6e}: {why}")]
    EventLocation { t: f64, why: &'static str },
}
