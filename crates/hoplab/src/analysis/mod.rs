//! Analyses built on the models: the apex-to-apex return map and sampled trajectories.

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
