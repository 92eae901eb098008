//! Sensor drivers on embedded-hal 1.0 traits; nothing board-specific.

pub mod as5048a;
pub mod quadrature;
pub mod timer;
