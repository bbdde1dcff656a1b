//! What the front ends show, as data: figures (panels and heatmaps, rendered by the CLI) and
//! animation pages (self-contained HTML built here).

pub mod animation;
pub mod figure;
