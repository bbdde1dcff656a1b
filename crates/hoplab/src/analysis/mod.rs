//! Analyses built on the models: the apex-to-apex return map and sampled trajectories.

pub mod apex_map;
pub mod fixed_point;
pub mod gait_optimization;
pub mod stability;
pub mod stability_map;
pub mod trajectory;

pub use apex_map::{run_strides, stride, Apex, LegEvent, Stride};
