//! Integration tests of cc-planning.

mod collision;
mod gait;
mod grow;
mod locomotion;
mod locomotion_rapier;
mod wrap;
