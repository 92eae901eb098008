//! How the instrument names itself on USB (the Black Pill's CDC-ACM
//! port), written once for the board that announces it and the host that
//! looks for it (`elastica ports`).
//!
//! The VID/PID is a placeholder: pid.codes' test pair 1209:0001, which its
//! owners keep for private testing and which no product may ship with. A
//! pair of our own is to be allocated (pid.codes gives them to open
//! hardware); until then the host knows the scale by its product string
//! and by its answer to an identify request.

/// The USB vendor id (pid.codes, a placeholder: see the module).
pub const VID: u16 = 0x1209;
/// The USB product id (pid.codes' test PID, a placeholder).
pub const PID: u16 = 0x0001;
/// The manufacturer string descriptor.
pub const MANUFACTURER: &str = "elastica-scale project";
/// The product string descriptor, by which the host recognises the scale.
pub const PRODUCT: &str = "elastica arm scale";
