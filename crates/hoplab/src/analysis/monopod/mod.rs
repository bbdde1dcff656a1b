//! Paper 1, Sects. 2 and 4-5: the monopod hopping under its controllers: the Simple Model on
//! rigid ground (Fig. 2) and the Detailed Model over compliant ground regions (Figs. 9-13).

pub mod monopod_run;
pub mod simple_run;
