//! Experiments as typed configs that every front end fills (CLI flags, scenario files, Python
//! keyword arguments): each validates with errors that name the field, and runs to a typed report.
//! The robustness studies live here; the older experiments still go through `scenario` and the
//! CLI's commands (issue 23 moves them here).

pub mod robustness;
