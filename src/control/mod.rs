//! Decisions, separate from the physics: strategy types and the controller that turns a strategy into
//! valve and ballast actions during a flight.

pub mod closed_loop;
pub mod controller;
pub mod strategy;
