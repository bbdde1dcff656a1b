pub mod apex;
pub mod bench;
pub mod reproduce;
pub mod trajectory;
