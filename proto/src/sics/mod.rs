//! MT-SICS, the Mettler-Toledo Standard Interface Command Set, as the
//! instrument speaks it beside its binary protocol: the line splitter that
//! tells a text line from a binary frame ([`mod@line`]), the command parser
//! ([`command`]), the reply formatter ([`reply`]) and the dialogue that
//! answers each line ([`dialogue`]: the stability wait, `SIR`'s repeat,
//! taring), written once for the firmware and any gateway. Sans-IO, no
//! allocation, never panics; what a weight is and when it is stable is
//! the [`dialogue::Balance`]'s. PROTOCOL.md has the
//! exchange of every command.

pub mod command;
pub mod dialogue;
pub mod line;
pub mod reply;

pub use command::{Command, ParseError, parse};
pub use line::{Line, LineSplitter, MAX_LINE};
pub use reply::{MAX_REPLY, Reply, Shown};
