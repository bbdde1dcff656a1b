pub mod apex;
pub mod bench;
pub mod fixed_point;
pub mod optimize_gait;
pub mod reproduce;
pub mod stability_map;
pub mod trajectory;
