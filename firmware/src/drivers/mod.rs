//! Sensor drivers on embedded-hal 1.0 traits, and the STM32F4's flash
//! controller over its registers; nothing wired to a board.

pub mod as5048a;
pub mod index;
pub mod quadrature;
pub mod stm32f4_flash;
pub mod timer;
