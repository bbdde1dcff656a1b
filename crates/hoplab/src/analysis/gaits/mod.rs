//! Paper 2's gaits and their stability: sampled trajectories, periodic gaits (eq. 37), the
//! eigenvalues of the map's Jacobian, stability maps over an apex grid (Figs. 5-7) and gait
//! optimisation (eq. 43, Figs. 8-10). The apex-to-apex return map itself (eqs. 28-32) and its
//! exact Jacobians are the models' (`models::apex_map`, `models::sensitivity`): the deadbeat
//! controller uses them too, and controllers sit below the analyses.

pub mod fixed_point;
pub mod gait_optimization;
pub mod stability;
pub mod stability_map;
pub mod trajectory;
