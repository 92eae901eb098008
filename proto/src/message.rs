//! The messages: a kind byte and a fixed little-endian payload each.
//! Unknown kinds are kept as [`Message::Unknown`] rather than failing the
//! frame (a newer peer's message stays a well-formed frame).

/// Calibration and configuration of the scale, as on the wire.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Sleeve inclination (rad).
    pub alpha_rad: f64,
    /// Counterweight (N).
    pub p1_n: f64,
    /// Bending stiffness (N m^2).
    pub b_nm2: f64,
    /// Free length (m).
    pub lbar_m: f64,
    /// Zero offset of the left-tip encoder (rad).
    pub psi0_offset_rad: f32,
    /// Zero offset of the right-tip encoder (rad).
    pub psie_offset_rad: f32,
    /// Scale of the sliding-length encoder (counts/m).
    pub quad_counts_per_m: f32,
}

/// A weight reading of the measurement stream.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Device time (ms).
    pub t_ms: u32,
    /// Weight (N), net of tare.
    pub p2_n: f32,
    /// Its standard deviation (N): the combined standard uncertainty,
    /// with the calibration's.
    pub sigma_n: f32,
    /// Its repeatability (N): the type A standard uncertainty, what
    /// repeated weighings of the load scatter by (0 with no weight).
    pub repeat_sigma_n: f32,
    /// Status bits (see PROTOCOL.md).
    pub status: u16,
}

/// Raw sensor values, sent with a measurement on request.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Raw {
    /// Left-tip encoder code.
    pub psi0_code: u16,
    /// Right-tip encoder code.
    pub psie_code: u16,
    /// Quadrature count.
    pub quad_count: i32,
}

/// Every message. Requests go host -> device, the rest device -> host.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Message {
    /// Request: who are you?
    Identify,
    /// Request: one configuration value.
    GetConfig {
        /// Configuration key (see PROTOCOL.md).
        key: u8,
    },
    /// Request: set one configuration value.
    SetConfig {
        /// Configuration key.
        key: u8,
        /// New value (unit of the key).
        value: f64,
    },
    /// Request: set zero (the empty scale reads 0).
    Zero,
    /// Request: tare (the present load reads 0).
    Tare,
    /// Request: start the measurement stream.
    StreamStart {
        /// Readings per second.
        rate_hz: u16,
        /// Whether to send raw sensor values too (MeasurementRaw).
        raw: bool,
        /// Whether to send the guidance back to balance after each
        /// reading (a Guidance frame of the reading's sequence number).
        guidance: bool,
    },
    /// Request: stop the stream.
    StreamStop,
    /// Request: device status.
    Status,
    /// Request: the stored calibration.
    ReadCalibration,
    /// Request: store a calibration.
    WriteCalibration(Calibration),
    /// Request: run the self-test.
    SelfTest,
    /// Request: restart the device.
    Reset,
    /// Request: the link's counters.
    LinkStats,
    /// Which build the device runs: answered by BuildReply.
    Build,
    /// Request: home the sliding length at the configured end stop, where
    /// the rod rests now (answered Ack once referenced, else Error 4).
    Home,
    /// Request: open a configuration change of several keys, staged with
    /// [`Message::ConfigStage`] and applied whole by
    /// [`Message::ConfigCommit`] (answered Ack; a change already open is
    /// dropped).
    ConfigBegin,
    /// Request: stage one value of the open change (answered ConfigValue
    /// once it is staged; nothing is applied yet).
    ConfigStage {
        /// Configuration key.
        key: u8,
        /// New value (unit of the key).
        value: f64,
    },
    /// Request: apply the open change whole: validated as one
    /// configuration and stored as one batch, or refused with nothing
    /// applied (Error 3 out of its domain, 4 no change open or another
    /// count staged, 5 not stored).
    ConfigCommit {
        /// How many values the host staged (the device checks it).
        count: u8,
    },
    /// Request: the zero and tare in force (answered ZeroReply).
    GetZero,
    /// Request: clear the tare (answered Ack once stored; MT-SICS `TAC`).
    ClearTare,
    /// Request: zero now, stable or not (MT-SICS `ZI`; answered as Zero).
    ZeroNow,
    /// Request: tare now, stable or not (MT-SICS `TI`; answered as Tare).
    TareNow,
    /// Request: preset a known tare (MT-SICS `TA <value> <unit>`;
    /// answered Ack once stored, Error 3 for one below 0 or above Max).
    PresetTare {
        /// The tare (N).
        tare_n: f64,
    },
    /// Reply to GetZero.
    ZeroReply(ZeroState),
    /// Reply to Identify.
    IdentifyReply {
        /// Firmware version (major, minor, patch).
        firmware: [u8; 3],
        /// Protocol version the device speaks.
        protocol: u8,
        /// Device serial number.
        device_id: u64,
    },
    /// Reply to GetConfig/SetConfig.
    ConfigValue {
        /// Key.
        key: u8,
        /// Value (unit of the key).
        value: f64,
    },
    /// Positive reply to a request of this kind.
    Ack {
        /// The request's kind byte.
        of: u8,
    },
    /// Negative reply to a request of this kind.
    Error {
        /// The request's kind byte.
        of: u8,
        /// Error code (see PROTOCOL.md).
        code: u8,
    },
    /// Reply to Status.
    StatusReply {
        /// Status bits (as in measurements).
        flags: u16,
        /// Time since start (ms).
        uptime_ms: u32,
        /// Stream rate (0: stopped).
        rate_hz: u16,
    },
    /// Reply to ReadCalibration.
    CalibrationReply(Calibration),
    /// Reply to SelfTest: bit i set = check i passed / failed.
    SelfTestReply {
        /// Passed checks.
        passed: u8,
        /// Failed checks.
        failed: u8,
    },
    /// Reply to Build.
    BuildReply(BuildInfo),
    /// Reply to LinkStats: what the device's end of the link has counted
    /// since it started.
    LinkStatsReply {
        /// Requests decoded.
        frames: u32,
        /// Byte runs that were no frame (garbage, CRC errors, another
        /// version, malformed payloads).
        rejected: u32,
        /// Frames (replies or readings) the device could not send whole
        /// and dropped.
        dropped: u32,
    },
    /// A stream reading.
    Measurement(Measurement),
    /// A stream reading with raw sensor values.
    MeasurementRaw(Measurement, Raw),
    /// Guidance back to balance for the reading of the same sequence
    /// number.
    Guidance(Guidance),
    /// A kind this build does not know (its payload is skipped).
    Unknown(u8),
}

/// Guidance back to balance (kind 0x92): what holds the rod where it is
/// and where its balance is, for the reading of the same sequence number.
/// A value whose flag is clear is 0 and means nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Guidance {
    /// Time (ms), as the reading's.
    pub t_ms: u32,
    /// Axial force the sleeve holds, positive toward a longer left arm (N).
    pub held_n: f32,
    /// Its standard deviation (N).
    pub held_sigma_n: f32,
    /// The breakaway friction configured (`max_friction_n`, N).
    pub limit_n: f32,
    /// Signed distance from the rod's sliding length now to the
    /// frictionless balance of the weight read (m): positive, the balance
    /// is at a longer left arm (the rod is to slide toward the
    /// counterweight's end).
    pub to_balance_m: f32,
    /// The sliding stiffness dF/da at the balance (N/m).
    pub stiffness_n_per_m: f32,
    /// Bit 0: `held_n` holds a value; bit 1: `to_balance_m` and
    /// `stiffness_n_per_m` do (there is a balance on the travel).
    pub flags: u8,
}

impl Guidance {
    /// Bit of `flags`: the held force is known.
    pub const HELD: u8 = 1;
    /// Bit of `flags`: the balance is known.
    pub const BALANCE: u8 = 2;
}

/// The zero and tare in force (kind 0x89, the reply to GetZero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZeroState {
    /// The zero in force (N): the gross weight that reads as zero, zero
    /// tracking included.
    pub zero_n: f64,
    /// The tare (N), 0 when untared.
    pub tare_n: f64,
    /// The adjusted zero (N), the centre of the zero-setting range; NaN
    /// while none is known (before the first zero after an adjustment).
    pub adjusted_n: f64,
    /// What zero tracking has added to the stored zero since the last
    /// zero (N; never stored).
    pub tracking_n: f64,
    /// The gross weight of the latest reading (N); NaN without one.
    pub gross_n: f64,
    /// Bit 0 zeroed, bit 1 tared, bits 2-3 the initial zero at power-up
    /// (0 off, 1 waiting for a stable reading, 2 set, 3 refused), bit 4
    /// the refused initial zero was above its range (else below).
    pub flags: u8,
}

impl ZeroState {
    /// Bit of `flags`: a zero command set the zero.
    pub const ZEROED: u8 = 1;
    /// Bit of `flags`: a tare is in force.
    pub const TARED: u8 = 2;
    /// Shift of the initial zero's two bits in `flags`.
    pub const INITIAL_SHIFT: u8 = 2;
    /// Bit of `flags`: the refused initial zero was above its range.
    pub const INITIAL_ABOVE: u8 = 16;
    /// The initial zero's state: 0 off, 1 waiting, 2 set, 3 refused.
    pub fn initial(&self) -> u8 {
        (self.flags >> Self::INITIAL_SHIFT) & 3
    }
}

/// Kind bytes.
pub mod kind {
    #![allow(missing_docs)]
    pub const IDENTIFY: u8 = 0x01;
    pub const GET_CONFIG: u8 = 0x02;
    pub const SET_CONFIG: u8 = 0x03;
    pub const ZERO: u8 = 0x04;
    pub const TARE: u8 = 0x05;
    pub const STREAM_START: u8 = 0x06;
    pub const STREAM_STOP: u8 = 0x07;
    pub const STATUS: u8 = 0x08;
    pub const READ_CALIBRATION: u8 = 0x09;
    pub const WRITE_CALIBRATION: u8 = 0x0A;
    pub const SELF_TEST: u8 = 0x0B;
    pub const RESET: u8 = 0x0C;
    pub const LINK_STATS: u8 = 0x0D;
    pub const BUILD: u8 = 0x17;
    pub const BUILD_REPLY: u8 = 0x8A;
    pub const IDENTIFY_REPLY: u8 = 0x81;
    pub const CONFIG_VALUE: u8 = 0x82;
    pub const ACK: u8 = 0x83;
    pub const ERROR: u8 = 0x84;
    pub const STATUS_REPLY: u8 = 0x85;
    pub const CALIBRATION_REPLY: u8 = 0x86;
    pub const SELF_TEST_REPLY: u8 = 0x87;
    pub const LINK_STATS_REPLY: u8 = 0x88;
    pub const MEASUREMENT: u8 = 0x90;
    pub const MEASUREMENT_RAW: u8 = 0x91;
    pub const GUIDANCE: u8 = 0x92;
    pub const HOME: u8 = 0x0E;
    pub const CONFIG_BEGIN: u8 = 0x0F;
    pub const CONFIG_STAGE: u8 = 0x10;
    pub const CONFIG_COMMIT: u8 = 0x11;
    pub const GET_ZERO: u8 = 0x12;
    pub const CLEAR_TARE: u8 = 0x13;
    pub const ZERO_NOW: u8 = 0x14;
    pub const TARE_NOW: u8 = 0x15;
    pub const PRESET_TARE: u8 = 0x16;
    pub const ZERO_REPLY: u8 = 0x89;
}

/// A bounds-checked little-endian writer.
pub(crate) struct Writer<'a> {
    buf: &'a mut [u8],
    pub(crate) pos: usize,
    pub(crate) overflow: bool,
}

impl<'a> Writer<'a> {
    pub(crate) fn new(buf: &'a mut [u8]) -> Self {
        Writer {
            buf,
            pos: 0,
            overflow: false,
        }
    }
    pub(crate) fn bytes(&mut self, b: &[u8]) {
        match self.buf.get_mut(self.pos..self.pos + b.len()) {
            Some(d) => {
                d.copy_from_slice(b);
                self.pos += b.len();
            }
            None => self.overflow = true,
        }
    }
    fn u8(&mut self, v: u8) {
        self.bytes(&[v]);
    }
    fn u16(&mut self, v: u16) {
        self.bytes(&v.to_le_bytes());
    }
    fn u32(&mut self, v: u32) {
        self.bytes(&v.to_le_bytes());
    }
    fn f32(&mut self, v: f32) {
        self.bytes(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.bytes(&v.to_le_bytes());
    }
}

/// A bounds-checked little-endian reader.
pub(crate) struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    pub(crate) fn new(buf: &'a [u8]) -> Self {
        Reader { buf, pos: 0 }
    }
    fn take<const N: usize>(&mut self) -> Option<[u8; N]> {
        let s = self.buf.get(self.pos..self.pos + N)?;
        self.pos += N;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Some(a)
    }
    fn u8(&mut self) -> Option<u8> {
        self.take::<1>().map(|a| a[0])
    }
    fn u16(&mut self) -> Option<u16> {
        self.take().map(u16::from_le_bytes)
    }
    fn u32(&mut self) -> Option<u32> {
        self.take().map(u32::from_le_bytes)
    }
    fn i32(&mut self) -> Option<i32> {
        self.take().map(i32::from_le_bytes)
    }
    fn u64(&mut self) -> Option<u64> {
        self.take().map(u64::from_le_bytes)
    }
    fn f32(&mut self) -> Option<f32> {
        self.take().map(f32::from_le_bytes)
    }
    fn f64(&mut self) -> Option<f64> {
        self.take().map(f64::from_le_bytes)
    }
    fn done(&self) -> bool {
        self.pos == self.buf.len()
    }
}

/// Which build a device runs (BuildReply, 33 bytes): the source's commit,
/// how it was built, and the board it was built for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BuildInfo {
    /// The first 12 hex digits of the source's git commit, ASCII
    /// (`unknown` and spaces when built outside a git checkout).
    pub commit: [u8; 12],
    /// [`BuildInfo::DIRTY`], [`BuildInfo::RELEASE`].
    pub flags: u8,
    /// The board's name, ASCII, NUL-padded (e.g. `stm32f411-blackpill`).
    pub board: [u8; 20],
}

impl BuildInfo {
    /// Built from a tree with changes not committed.
    pub const DIRTY: u8 = 1;
    /// Built with the release profile (optimised); else a debug build.
    pub const RELEASE: u8 = 2;

    /// The commit as text (its ASCII, trailing spaces dropped; `?` for a
    /// byte that is not printable ASCII).
    pub fn commit_text(&self) -> impl Iterator<Item = char> + '_ {
        text(&self.commit, b' ')
    }

    /// The board's name as text (up to its first NUL).
    pub fn board_text(&self) -> impl Iterator<Item = char> + '_ {
        text(&self.board, 0)
    }
}

/// ASCII bytes up to the first `end` byte, each printable or `?`.
fn text(b: &[u8], end: u8) -> impl Iterator<Item = char> + '_ {
    b.iter().take_while(move |&&c| c != end).map(|&c| {
        if (0x20..0x7F).contains(&c) {
            c as char
        } else {
            '?'
        }
    })
}

fn write_cal(w: &mut Writer, c: &Calibration) {
    w.f64(c.alpha_rad);
    w.f64(c.p1_n);
    w.f64(c.b_nm2);
    w.f64(c.lbar_m);
    w.f32(c.psi0_offset_rad);
    w.f32(c.psie_offset_rad);
    w.f32(c.quad_counts_per_m);
}

fn read_cal(r: &mut Reader) -> Option<Calibration> {
    Some(Calibration {
        alpha_rad: r.f64()?,
        p1_n: r.f64()?,
        b_nm2: r.f64()?,
        lbar_m: r.f64()?,
        psi0_offset_rad: r.f32()?,
        psie_offset_rad: r.f32()?,
        quad_counts_per_m: r.f32()?,
    })
}

fn write_meas(w: &mut Writer, m: &Measurement) {
    w.u32(m.t_ms);
    w.f32(m.p2_n);
    w.f32(m.sigma_n);
    w.f32(m.repeat_sigma_n);
    w.u16(m.status);
}

fn read_meas(r: &mut Reader) -> Option<Measurement> {
    Some(Measurement {
        t_ms: r.u32()?,
        p2_n: r.f32()?,
        sigma_n: r.f32()?,
        repeat_sigma_n: r.f32()?,
        status: r.u16()?,
    })
}

impl Message {
    /// Whether `self` is the device's answer to `request`: the reply of
    /// its kind (a configuration value of the same key), its `Ack`, or an
    /// `Error` about it. A host that checks this cannot take a stale or
    /// stray reply for the one it waits for.
    pub fn answers(&self, request: &Message) -> bool {
        let of = request.kind();
        match (request, self) {
            (_, Message::Error { of: e, .. }) => *e == of,
            (Message::Identify, Message::IdentifyReply { .. }) => true,
            (Message::GetConfig { key: k }, Message::ConfigValue { key, .. })
            | (Message::SetConfig { key: k, .. }, Message::ConfigValue { key, .. })
            | (Message::ConfigStage { key: k, .. }, Message::ConfigValue { key, .. }) => k == key,
            (Message::Status, Message::StatusReply { .. }) => true,
            (Message::ReadCalibration, Message::CalibrationReply(_)) => true,
            (Message::SelfTest, Message::SelfTestReply { .. }) => true,
            (Message::LinkStats, Message::LinkStatsReply { .. }) => true,
            (Message::Build, Message::BuildReply(_)) => true,
            (Message::GetZero, Message::ZeroReply(_)) => true,
            (
                Message::Zero
                | Message::Home
                | Message::Tare
                | Message::StreamStart { .. }
                | Message::StreamStop
                | Message::WriteCalibration(_)
                | Message::ConfigBegin
                | Message::ConfigCommit { .. }
                | Message::ClearTare
                | Message::ZeroNow
                | Message::TareNow
                | Message::PresetTare { .. }
                | Message::Reset,
                Message::Ack { of: a },
            ) => *a == of,
            _ => false,
        }
    }

    /// The kind byte.
    pub fn kind(&self) -> u8 {
        use kind::*;
        match self {
            Message::Identify => IDENTIFY,
            Message::GetConfig { .. } => GET_CONFIG,
            Message::SetConfig { .. } => SET_CONFIG,
            Message::Zero => ZERO,
            Message::Tare => TARE,
            Message::StreamStart { .. } => STREAM_START,
            Message::StreamStop => STREAM_STOP,
            Message::Status => STATUS,
            Message::ReadCalibration => READ_CALIBRATION,
            Message::WriteCalibration(_) => WRITE_CALIBRATION,
            Message::SelfTest => SELF_TEST,
            Message::Reset => RESET,
            Message::LinkStats => LINK_STATS,
            Message::Build => BUILD,
            Message::Home => HOME,
            Message::ConfigBegin => CONFIG_BEGIN,
            Message::ConfigStage { .. } => CONFIG_STAGE,
            Message::ConfigCommit { .. } => CONFIG_COMMIT,
            Message::GetZero => GET_ZERO,
            Message::ClearTare => CLEAR_TARE,
            Message::ZeroNow => ZERO_NOW,
            Message::TareNow => TARE_NOW,
            Message::PresetTare { .. } => PRESET_TARE,
            Message::ZeroReply(_) => ZERO_REPLY,
            Message::IdentifyReply { .. } => IDENTIFY_REPLY,
            Message::ConfigValue { .. } => CONFIG_VALUE,
            Message::Ack { .. } => ACK,
            Message::Error { .. } => ERROR,
            Message::StatusReply { .. } => STATUS_REPLY,
            Message::CalibrationReply(_) => CALIBRATION_REPLY,
            Message::SelfTestReply { .. } => SELF_TEST_REPLY,
            Message::LinkStatsReply { .. } => LINK_STATS_REPLY,
            Message::BuildReply(_) => BUILD_REPLY,
            Message::Measurement(_) => MEASUREMENT,
            Message::MeasurementRaw(..) => MEASUREMENT_RAW,
            Message::Guidance(_) => GUIDANCE,
            Message::Unknown(k) => *k,
        }
    }

    pub(crate) fn write_payload(&self, w: &mut Writer) {
        match self {
            Message::GetConfig { key } => w.u8(*key),
            Message::SetConfig { key, value }
            | Message::ConfigStage { key, value }
            | Message::ConfigValue { key, value } => {
                w.u8(*key);
                w.f64(*value);
            }
            Message::StreamStart {
                rate_hz,
                raw,
                guidance,
            } => {
                w.u16(*rate_hz);
                w.u8(*raw as u8 | (*guidance as u8) << 1);
            }
            Message::WriteCalibration(c) | Message::CalibrationReply(c) => write_cal(w, c),
            Message::IdentifyReply {
                firmware,
                protocol,
                device_id,
            } => {
                w.bytes(firmware);
                w.u8(*protocol);
                w.bytes(&device_id.to_le_bytes());
            }
            Message::Ack { of } => w.u8(*of),
            Message::PresetTare { tare_n } => w.f64(*tare_n),
            Message::ConfigCommit { count } => w.u8(*count),
            Message::Error { of, code } => {
                w.u8(*of);
                w.u8(*code);
            }
            Message::StatusReply {
                flags,
                uptime_ms,
                rate_hz,
            } => {
                w.u16(*flags);
                w.u32(*uptime_ms);
                w.u16(*rate_hz);
            }
            Message::SelfTestReply { passed, failed } => {
                w.u8(*passed);
                w.u8(*failed);
            }
            Message::LinkStatsReply {
                frames,
                rejected,
                dropped,
            } => {
                w.u32(*frames);
                w.u32(*rejected);
                w.u32(*dropped);
            }
            Message::BuildReply(b) => {
                w.bytes(&b.commit);
                w.u8(b.flags);
                w.bytes(&b.board);
            }
            Message::ZeroReply(z) => {
                w.f64(z.zero_n);
                w.f64(z.tare_n);
                w.f64(z.adjusted_n);
                w.f64(z.tracking_n);
                w.f64(z.gross_n);
                w.u8(z.flags);
            }
            Message::Measurement(m) => write_meas(w, m),
            Message::MeasurementRaw(m, raw) => {
                write_meas(w, m);
                w.u16(raw.psi0_code);
                w.u16(raw.psie_code);
                w.bytes(&raw.quad_count.to_le_bytes());
            }
            Message::Guidance(g) => {
                w.u32(g.t_ms);
                for v in [
                    g.held_n,
                    g.held_sigma_n,
                    g.limit_n,
                    g.to_balance_m,
                    g.stiffness_n_per_m,
                ] {
                    w.bytes(&v.to_le_bytes());
                }
                w.u8(g.flags);
            }
            Message::Identify
            | Message::Zero
            | Message::Tare
            | Message::StreamStop
            | Message::Status
            | Message::ReadCalibration
            | Message::SelfTest
            | Message::Reset
            | Message::LinkStats
            | Message::Build
            | Message::Home
            | Message::ConfigBegin
            | Message::GetZero
            | Message::ClearTare
            | Message::ZeroNow
            | Message::TareNow
            | Message::Unknown(_) => {}
        }
    }

    /// Parses a payload of kind `k`; `None` when its length or content is
    /// wrong for the kind (an unknown kind parses to `Unknown` whatever its
    /// payload).
    pub(crate) fn parse(k: u8, payload: &[u8]) -> Option<Message> {
        use kind::*;
        let mut r = Reader::new(payload);
        let m = match k {
            IDENTIFY => Message::Identify,
            GET_CONFIG => Message::GetConfig { key: r.u8()? },
            SET_CONFIG => Message::SetConfig {
                key: r.u8()?,
                value: r.f64()?,
            },
            ZERO => Message::Zero,
            TARE => Message::Tare,
            STREAM_START => {
                let rate_hz = r.u16()?;
                let flags = r.u8()?;
                if flags > 3 {
                    return None;
                }
                Message::StreamStart {
                    rate_hz,
                    raw: flags & 1 != 0,
                    guidance: flags & 2 != 0,
                }
            }
            STREAM_STOP => Message::StreamStop,
            STATUS => Message::Status,
            READ_CALIBRATION => Message::ReadCalibration,
            WRITE_CALIBRATION => Message::WriteCalibration(read_cal(&mut r)?),
            SELF_TEST => Message::SelfTest,
            RESET => Message::Reset,
            LINK_STATS => Message::LinkStats,
            BUILD => Message::Build,
            HOME => Message::Home,
            CONFIG_BEGIN => Message::ConfigBegin,
            CONFIG_STAGE => Message::ConfigStage {
                key: r.u8()?,
                value: r.f64()?,
            },
            CONFIG_COMMIT => Message::ConfigCommit { count: r.u8()? },
            GET_ZERO => Message::GetZero,
            CLEAR_TARE => Message::ClearTare,
            ZERO_NOW => Message::ZeroNow,
            TARE_NOW => Message::TareNow,
            PRESET_TARE => Message::PresetTare { tare_n: r.f64()? },
            ZERO_REPLY => Message::ZeroReply(ZeroState {
                zero_n: r.f64()?,
                tare_n: r.f64()?,
                adjusted_n: r.f64()?,
                tracking_n: r.f64()?,
                gross_n: r.f64()?,
                flags: match r.u8()? {
                    f if f < 32 => f,
                    _ => return None,
                },
            }),
            IDENTIFY_REPLY => Message::IdentifyReply {
                firmware: [r.u8()?, r.u8()?, r.u8()?],
                protocol: r.u8()?,
                device_id: r.u64()?,
            },
            CONFIG_VALUE => Message::ConfigValue {
                key: r.u8()?,
                value: r.f64()?,
            },
            ACK => Message::Ack { of: r.u8()? },
            ERROR => Message::Error {
                of: r.u8()?,
                code: r.u8()?,
            },
            STATUS_REPLY => Message::StatusReply {
                flags: r.u16()?,
                uptime_ms: r.u32()?,
                rate_hz: r.u16()?,
            },
            CALIBRATION_REPLY => Message::CalibrationReply(read_cal(&mut r)?),
            SELF_TEST_REPLY => Message::SelfTestReply {
                passed: r.u8()?,
                failed: r.u8()?,
            },
            LINK_STATS_REPLY => Message::LinkStatsReply {
                frames: r.u32()?,
                rejected: r.u32()?,
                dropped: r.u32()?,
            },
            BUILD_REPLY => Message::BuildReply(BuildInfo {
                commit: r.take()?,
                flags: r.u8()?,
                board: r.take()?,
            }),
            MEASUREMENT => Message::Measurement(read_meas(&mut r)?),
            MEASUREMENT_RAW => Message::MeasurementRaw(
                read_meas(&mut r)?,
                Raw {
                    psi0_code: r.u16()?,
                    psie_code: r.u16()?,
                    quad_count: r.i32()?,
                },
            ),
            GUIDANCE => Message::Guidance(Guidance {
                t_ms: r.u32()?,
                held_n: r.f32()?,
                held_sigma_n: r.f32()?,
                limit_n: r.f32()?,
                to_balance_m: r.f32()?,
                stiffness_n_per_m: r.f32()?,
                flags: match r.u8()? {
                    f if f <= 3 => f,
                    _ => return None,
                },
            }),
            other => return Some(Message::Unknown(other)),
        };
        r.done().then_some(m)
    }
}
