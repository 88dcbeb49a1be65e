//! The balloon's physics as pure functions of its state, the ambient air and its parameters.
//! Nothing here knows about time, integration or control.

pub mod dynamics;
pub mod flows;
pub mod form;
pub mod gas;
pub mod geometry;
pub mod heat;
pub mod parachute;
pub mod statics;
pub mod system;
