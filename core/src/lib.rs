//! Physics of the elastica arm scale, `no_std`, without allocation.
//!
//! See the crate README section in the repository and `../shared/PHYSICS.md`.
#![no_std]
#![deny(missing_docs)]

pub mod elliptic;
