//! Paper 2's gaits and their stability: the apex-to-apex return map (eqs. 28-32), sampled
//! trajectories, periodic gaits (eq. 37), the eigenvalues of the map's Jacobian, stability maps
//! over an apex grid (Figs. 5-7) and gait optimisation (eq. 43, Figs. 8-10).

pub mod apex_map;
pub mod fixed_point;
pub mod gait_optimization;
pub mod sensitivity;
pub mod stability;
pub mod stability_map;
pub mod trajectory;
