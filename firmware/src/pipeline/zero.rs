//! Zero and tare: the part of the pipeline's state that a user sets with a
//! command and expects to find again after a restart (stored as items of
//! the record, `crate::record::zero_items`).

/// Zero and tare of the pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ZeroTare {
    /// The gross weight that reads as zero (N).
    pub zero_n: f64,
    /// The tare, on top of the zero (N); 0 when untared.
    pub tare_n: f64,
    /// Whether a Zero command has set `zero_n`.
    pub zeroed: bool,
    /// Whether a Tare command is in force (`tare_n` may then be 0).
    pub tared: bool,
}
