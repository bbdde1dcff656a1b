//! Analyses built on the models. Paper 2: the apex-to-apex return map (`apex_map`), sampled
//! trajectories, fixed points and their stability (maps), gait optimisation, rough-terrain sweeps
//! and deadbeat control. Paper 1: drops on compliant ground (`drop`, `two_body_drop`), the
//! vertical hopper, the sliding block, and the monopod runs (`simple_run`, `monopod_run`), each a
//! hybrid system run by `hybrid::simulate`.

pub mod contact;
pub mod gaits;
pub mod monopod;
pub mod robustness;
pub mod terrain;

/// The work-energy balance error of a run: |energy change - net work| relative to the gross work
/// done, or to the initial energy `e0` when that is larger (a run that ends before any contact
/// does almost no work, and a ratio to ~0 would report noise as a huge error).
pub fn energy_balance_error(change: f64, net_work: f64, gross_work: f64, e0: f64) -> f64 {
    (change - net_work).abs() / gross_work.abs().max(e0.abs()).max(f64::MIN_POSITIVE)
}
