//! The codes of `Message::Error`, with what each means for the request it
//! answers (PROTOCOL.md). The device sends them and the host explains them
//! from here.

/// The request's kind is unknown to the device.
pub const UNKNOWN_KIND: u8 = 1;
/// The request is malformed: a payload of the wrong size or value, a frame
/// of another protocol version, or a reply kind sent to the device.
pub const MALFORMED: u8 = 2;
/// A value out of its domain or an unknown configuration key: nothing was
/// applied or stored.
pub const OUT_OF_RANGE: u8 = 3;
/// The device cannot do it now: zero and tare need a stable reading, and
/// while the weighing tables are being built every request that needs
/// them waits.
pub const BUSY: u8 = 4;
/// The store failed. For Zero and Tare the new zero or tare is in force
/// but lost at the next restart; for SetConfig and WriteCalibration
/// nothing was applied.
pub const STORAGE: u8 = 5;

/// One error code.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ErrorCode {
    /// Its number.
    pub code: u8,
    /// Its name.
    pub name: &'static str,
    /// What it means.
    pub meaning: &'static str,
}

/// Home: the rod is not against the home stop (its left tip reads an arm
/// that is there), or the instrument is not configured to home.
pub const NOT_AT_STOP: u8 = 6;

/// Sent by a gateway sharing the instrument, never by the device: another
/// client of the gateway has a configuration change open (ConfigBegin
/// to ConfigCommit is one client's), so this change or setting was not
/// applied.
pub const OTHER_CLIENT: u8 = 7;

/// Every code.
pub const CODES: [ErrorCode; 7] = [
    ErrorCode {
        code: UNKNOWN_KIND,
        name: "unknown_kind",
        meaning: "the device does not know this request",
    },
    ErrorCode {
        code: MALFORMED,
        name: "malformed",
        meaning: "the request is malformed (payload, protocol version, or not a request)",
    },
    ErrorCode {
        code: OUT_OF_RANGE,
        name: "out_of_range",
        meaning: "a value out of its domain or an unknown key: nothing was applied",
    },
    ErrorCode {
        code: BUSY,
        name: "busy",
        meaning: "not now: zero and tare need a stable reading, and a commit needs the change it opened (none is open now)",
    },
    ErrorCode {
        code: STORAGE,
        name: "storage",
        meaning: "the store failed (a zero or tare is in force but not stored; a configuration was not applied)",
    },
    ErrorCode {
        code: NOT_AT_STOP,
        name: "not_at_stop",
        meaning: "home: the rod is not against the home stop, or the instrument is not configured to home (homing 0)",
    },
    ErrorCode {
        code: OTHER_CLIENT,
        name: "other_client",
        meaning: "another client of the gateway is changing the configuration: nothing was applied; try again once it is done",
    },
];

/// The code of this number.
pub fn by_code(code: u8) -> Option<ErrorCode> {
    CODES.iter().find(|c| c.code == code).copied()
}
