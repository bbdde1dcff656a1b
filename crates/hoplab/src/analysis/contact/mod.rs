//! Paper 1, Sect. 3: bodies on compliant ground: the ball drop (Fig. 4), the falling two-body
//! system (Figs. 5-7), the vertical hopper on one crater, and the sliding block of the friction
//! law (eq. 23).

pub mod drop;
pub mod sliding_block;
pub mod two_body_drop;
pub mod vertical_hopper;
