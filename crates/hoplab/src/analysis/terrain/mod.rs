//! Paper 2, Sect. 5: the terrain sweeps: open-loop robustness on the seven rough terrains
//! (Tables 4-6) and deadbeat control by the inverse flat-ground apex map (Table 7).

pub mod deadbeat;
pub mod rough_terrain;
