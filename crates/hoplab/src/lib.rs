//! hoplab: simulation and analysis of spring-mass hopping robots.
//!
//! Layers, each depending only on the ones below it in this list:
//! - [`scenario`]: experiments as TOML files (validated, unknown fields refused);
//! - [`analysis`]: paper 2's return map and what is built on it (fixed points, stability maps,
//!   rough-terrain sweeps, deadbeat control), paper 1's drops, slides and monopod runs;
//! - [`controllers`]: paper 1's hopping controllers (Raibert, MP, x-MP-II);
//! - [`models`]: paper 2's SLIP family and paper 1's Simple and Detailed monopods;
//! - [`ground`]: terrain profiles, compliant contact with memory, friction;
//! - [`hybrid`]: the engine (phases with named guards, integrators with dense output, event
//!   location, the one hybrid driver, observers);
//! - [`units`], [`params`], [`real`]: non-dimensional scaling (paper 2, Table 1), validated
//!   parameters, dual numbers.
//!
//! Paper 1 is Vasilopoulos et al., *Monopod hopping on compliant terrains* (RAS 2018); paper 2 is
//! Hamzacebi & Morgul, *On the periodic gait stability of a multi-actuated spring-mass hopper
//! model via partial feedback linearization* (Nonlinear Dyn. 2017).

// Fixed-size state arrays are indexed by component throughout the numerics: index loops say
// what the equations say.
#![allow(clippy::needless_range_loop)]

pub mod analysis;
pub mod controllers;
pub mod experiment;
pub mod ground;
pub mod hybrid;
pub mod models;
pub mod numerics;
pub mod parallel;
pub mod params;
pub mod random;
pub mod real;
pub mod report;
pub mod scenario;
pub mod study;
pub mod units;
