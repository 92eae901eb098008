//! The wire protocol between the elastica scale and its host, one crate
//! shared by firmware and host so that the format is written once.
//!
//! Contract (after smoltcp's wire module): no function here panics on any
//! input; parsing never allocates; unknown message kinds are kept as
//! [`Message::Unknown`]; only encoding into a too-small buffer fails, and
//! it fails with an error. The format is specified in `PROTOCOL.md`.
#![no_std]
// Lints: the workspace's [lints] table (Cargo.toml), and here the one
// only proto keeps, every byte coming from the wire.
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

pub mod cobs;
pub mod config_key;
mod crc;
mod decoder;
pub mod error_code;
mod frame;
mod message;
pub mod sics;
pub mod status;
pub mod unit;
pub mod usb;

pub use crc::{Crc32, crc32};
pub use decoder::{Decoder, Stats};
pub use frame::{
    BufferTooSmall, Frame, FrameError, MAX_ENCODED, MAX_FRAME, VERSION, decode, encode,
};
pub use message::{BuildInfo, Calibration, Guidance, Measurement, Message, Raw, ZeroState, kind};
