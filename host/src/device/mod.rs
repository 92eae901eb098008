//! The virtual instrument: the unchanged firmware application, fed by the
//! simulator, behind a pseudo-terminal.

pub mod flash;
pub mod line_noise;
pub mod registry;
pub mod virtual_device;
