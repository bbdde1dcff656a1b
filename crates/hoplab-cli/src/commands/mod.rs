pub mod apex;
pub mod basins;
pub mod bench;
pub mod bench_batch;
pub mod bench_contact;
pub mod deadbeat;
pub mod drop;
pub mod fixed_point;
pub mod mfpt;
pub mod optimize_gait;
pub mod reproduce;
pub mod rough_sweep;
pub mod run;
#[cfg(test)]
mod scenario_commands;
pub mod stability_map;
pub mod terrain;
pub mod trajectory;
pub mod viability;
