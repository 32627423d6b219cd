//! Linear algebra and time integration: banded factorisation, the condensed effective
//! solve, the integration schemes and the stepper.

pub mod banded;
pub mod blocktri;
pub mod effective;
pub mod harmonic;
pub mod scheme;
pub mod stepper;
