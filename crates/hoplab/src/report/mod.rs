//! What the front ends show, as data: figures (panels and heatmaps, rendered by the CLI) and
//! animation pages (self-contained HTML built here).

pub mod animation;
pub mod figure;
pub mod gait_figures;
pub mod maps;
pub mod output;
pub mod paper1;
pub mod reproduce;
pub mod robustness;
pub mod run;
pub mod slip_figures;
pub mod sweeps;
