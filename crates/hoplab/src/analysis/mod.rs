//! Analyses built on the models. Paper 2: the apex-to-apex return map (`apex_map`), sampled
//! trajectories, fixed points and their stability (maps), gait optimisation, rough-terrain sweeps
//! and deadbeat control. Paper 1: drops on compliant ground (`drop`, `two_body_drop`), the
//! vertical hopper, the sliding block, and the monopod runs (`simple_run`, `monopod_run`), each a
//! hybrid system run by `hybrid::simulate`.

pub mod apex_map;
pub mod deadbeat;
pub mod drop;
pub mod fixed_point;
pub mod gait_optimization;
pub mod monopod_run;
pub mod rough_terrain;
pub mod simple_run;
pub mod sliding_block;
pub mod stability;
pub mod stability_map;
pub mod trajectory;
pub mod two_body_drop;
pub mod vertical_hopper;

pub use apex_map::{run_strides, stride, stride_warm, Apex, LegEvent, Stride};
