//! hoplab: simulation and analysis of spring-mass hopping robots.
//!
//! Layers, each depending only on the ones above it:
//! - [`hybrid`]: the engine (phases, guards, integrators with dense output, event location);
//! - [`ground`]: terrain height profiles under the foot;
//! - [`units`]: the non-dimensional scaling of paper 2 (Table 1);
//! - [`models`]: the SLIP family of paper 2 (flight, resets, stance of each template);
//! - [`analysis`]: the apex-to-apex return map and what is built on it.
//!
//! Paper 1 is Vasilopoulos et al., *Monopod hopping on compliant terrains* (RAS 2018); paper 2 is
//! Hamzacebi & Morgul, *On the periodic gait stability of a multi-actuated spring-mass hopper
//! model via partial feedback linearization* (Nonlinear Dyn. 2017).

// Fixed-size state arrays are indexed by component throughout the numerics: index loops say
// what the equations say.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod controllers;
pub mod ground;
pub mod hybrid;
pub mod models;
pub mod params;
pub mod real;
pub mod scenario;
pub mod units;
