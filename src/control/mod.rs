//! Decisions, separate from the physics: strategy types, and the controller that turns a strategy
//! into valve and ballast actions during a flight. A closed-loop controller is a flight computer: it
//! is given measurements only (`measurement`), estimates the state (`estimation`) and predicts with
//! the model it is given (`predictor`); nothing here can name the simulator's state.

pub mod closed_loop;
pub mod controller;
pub mod estimation;
pub mod measurement;
pub mod predictor;
pub mod strategy;
