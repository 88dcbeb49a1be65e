//! Real weather: radiosonde soundings (University of Wyoming CSV, IGRA2) as wind profiles and as
//! atmospheres. Environment-side only: nothing here knows about the balloon.

pub mod profile;
pub mod sounding;
