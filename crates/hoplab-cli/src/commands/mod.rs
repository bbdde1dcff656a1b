pub mod apex;
pub mod bench;
pub mod fixed_point;
pub mod optimize_gait;
pub mod reproduce;
pub mod rough_sweep;
pub mod stability_map;
pub mod trajectory;
