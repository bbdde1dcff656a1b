//! Robustness beyond counting survivors (paper 2, Remark 3, left open there): the viability
//! kernel of a return map over a state x action grid (Heim & Sproewitz 2019, vibly's
//! definitions), the basins of attraction of gaits under their fixed control, and metastability
//! on stochastic ground: the mean first-passage time to a fall from a Markov chain over the apex
//! state (Byl & Tedrake 2009).

pub mod absorption;
pub mod basins;
pub mod bounded;
pub mod census;
pub mod chain2d;
pub mod kernel;
pub mod metastability;
pub mod return_maps;
pub mod viability;
