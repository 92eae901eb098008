//! MT-SICS, the Mettler-Toledo Standard Interface Command Set, as the
//! instrument speaks it beside its binary protocol: the line splitter that
//! tells a text line from a binary frame ([`mod@line`]), the command parser
//! ([`command`]) and the reply formatter ([`reply`]). Sans-IO, no
//! allocation, never panics; the device's side of each command (what a
//! weight is, when it is stable) is the firmware's. PROTOCOL.md has the
//! exchange of every command.

pub mod command;
pub mod line;
pub mod reply;

pub use command::{Command, ParseError, parse};
pub use line::{Line, LineSplitter, MAX_LINE};
pub use reply::{MAX_REPLY, Reply, Shown};
