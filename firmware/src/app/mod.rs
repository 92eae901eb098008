//! The instrument application, sans-IO: bytes from the host and sensor
//! samples in, reply and measurement frames out. A board only moves bytes
//! and calls the drivers; the same code runs on the desktop in tests.
//!
//! Promises (PROTOCOL.md): every request that arrives intact gets exactly
//! one reply, frames of another version and malformed payloads included
//! (`Error 2`); a reply is written whole or counted as dropped, never cut;
//! a configuration is applied only once it is stored, so a refused or
//! unstored one changes nothing; Reset restarts the application as at
//! power-up (a board restarts the chip besides, [`App::take_reset`]).

mod binary;
mod change;
mod held;
mod out;
mod sics;

use crate::legacy;
use crate::pipeline::{
    Config, Guidance, GuidanceSearch, Measurement, Pipeline, RawSample, Status, ZeroTare,
};
use crate::record::{self, KeySet};
use crate::storage::{MAX_ITEMS, Store};
use core::borrow::BorrowMut;
use elastica_core::Scale;
use elastica_core::invert::FrictionInverter;
use elastica_proto::error_code as code;
use elastica_proto::{Decoder, Frame, Message};
use embedded_storage::nor_flash::NorFlash;
use out::Out;

pub use sics::{REPEAT_MS, STABLE_TIMEOUT_MS};

/// The guidance back to balance is recomputed at most this often (ms).
pub const GUIDANCE_MS: u32 = 100;

/// Background steps ([`App::background`]) an F411 at 100 MHz fits between
/// two 1 kHz samples: 100,000 instructions a millisecond, a sample about
/// 15,000 and a step at most about 38,000 (BENCHMARKS.md). What the
/// desktop's virtual device and the tests give an application between
/// samples, as a board's idle loop does.
pub const BOARD_STEPS_PER_MS: usize = 2;

/// Firmware version reported by Identify and MT-SICS `I3`.
pub const FIRMWARE: [u8; 3] = [0, 6, 0];

/// This build's commit, as `firmware/build.rs` found it (12 hex digits, or
/// `unknown` built outside a git checkout).
pub const BUILD_COMMIT: &str = env!("ELASTICA_COMMIT");

/// The Build request's answer for a board named `board` (ASCII, cut to 20
/// bytes): this build's commit, whether its tree had uncommitted changes,
/// its profile.
pub fn build_info(board: &str) -> elastica_proto::BuildInfo {
    use elastica_proto::BuildInfo;
    let mut commit = [b' '; 12];
    for (c, b) in commit.iter_mut().zip(BUILD_COMMIT.bytes()) {
        *c = b;
    }
    let mut name = [0u8; 20];
    for (c, b) in name.iter_mut().zip(board.bytes()) {
        *c = b;
    }
    let flag = |on: &str, bit: u8| if on == "1" { bit } else { 0 };
    BuildInfo {
        commit,
        flags: flag(env!("ELASTICA_DIRTY"), BuildInfo::DIRTY)
            | flag(env!("ELASTICA_RELEASE"), BuildInfo::RELEASE),
        board: name,
    }
}

/// The measurement stream a host asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Stream {
    rate_hz: u16,
    /// MeasurementRaw instead of Measurement.
    raw: bool,
    /// A Guidance frame after each reading.
    guidance: bool,
}

/// What a start (power-up or Reset) read from the store.
struct Loaded {
    cfg: Config,
    scale: Scale,
    zero: Option<ZeroTare>,
    /// The calibration keys the stored record lacks.
    missing: KeySet,
    /// The flash could be read.
    storage_ok: bool,
    /// The store holds a bad unit or sector, or a record of earlier
    /// firmware that did not decode (the last good state, or the
    /// defaults, in force).
    damaged: bool,
}

/// Reads the stored state: the log's, else the newest record of earlier
/// firmware that decodes (`crate::legacy`), else `factory`.
fn load<F: NorFlash>(store: &mut Store<F>, factory: Config) -> Loaded {
    let mut storage_ok = store.reload().is_ok();
    let mut damaged = store.damaged();
    let mut found = None;
    if store.has_log() {
        found = Some(record::decode(store.items(), &factory));
    } else if storage_ok {
        found = load_legacy(store, &mut storage_ok, &mut damaged);
    }
    crate::log!("start: stored configuration {=bool}", found.is_some());
    let d = found.unwrap_or(record::Decoded {
        config: factory,
        zero: None,
        missing: KeySet::NONE,
    });
    // A configuration that does not validate (decoding validates, so only
    // a factory one) gives way to the defaults, a valid scale (tested).
    let (cfg, scale, zero) = match d.config.validate() {
        Ok(s) => (d.config, s, d.zero),
        Err(_) => match Config::default().validate() {
            Ok(s) => (Config::default(), s, None),
            Err(_) => unreachable_defaults(),
        },
    };
    // A blank store is given the state at the start: its first save
    // writes it whole (200 words, a 3.2 ms flash stall on the F411, which
    // a start can take and a 1 kHz tick cannot); later saves append.
    if found.is_none() && storage_ok && !damaged && !store.has_log() {
        format_blank(store, &cfg);
    }
    Loaded {
        cfg,
        scale,
        zero,
        missing: d.missing,
        storage_ok,
        damaged,
    }
}

/// The newest record of earlier firmware that decodes, adopted as the
/// store's state (its own function: its buffer is not on the stack of
/// the rest of a start).
#[inline(never)]
fn load_legacy<F: NorFlash>(
    store: &mut Store<F>,
    storage_ok: &mut bool,
    damaged: &mut bool,
) -> Option<record::Decoded> {
    let mut buf = [0u8; legacy::slots::MAX_PAYLOAD];
    for age in 0..2 {
        match store.legacy_record(age, &mut buf) {
            Ok(Some(r)) => match legacy::decode(r.format, &buf[..r.len]) {
                Some((config, zero)) => {
                    let z = zero.unwrap_or_default();
                    store.adopt(record::to_items(&config, &z), r.slot);
                    return Some(record::Decoded {
                        config,
                        zero,
                        missing: KeySet::NONE,
                    });
                }
                None => *damaged = true,
            },
            Ok(None) => break,
            Err(_) => {
                *storage_ok = false;
                break;
            }
        }
    }
    None
}

/// Writes the whole state of `cfg` into a blank store.
#[inline(never)]
fn format_blank<F: NorFlash>(store: &mut Store<F>, cfg: &Config) {
    let mut items = heapless::Vec::<(u8, f64), MAX_ITEMS>::new();
    let z = ZeroTare::default();
    let all = record::items(cfg, KeySet::ALL, &z).all(|i| items.push(i).is_ok());
    if all && store.commit(&items).is_err() {
        crate::log!("start: the blank store could not be written");
    }
}

/// The application.
///
/// `T` is the storage of the pipeline's per-scale tables (see
/// [`Pipeline`]): by value by default, a `&'static mut FrictionInverter`
/// on a board ([`App::with_tables`]). It clones (with its flash and
/// tables) where they do: a fuzz target builds one weighing instrument and
/// clones it for each input.
#[derive(Clone)]
pub struct App<F, T = FrictionInverter> {
    pipeline: Pipeline<T>,
    store: Store<F>,
    factory: Config,
    decoder: Decoder,
    device_id: u64,
    stream: Option<Stream>,
    stream_seq: u16,
    next_stream_ms: u32,
    last: Option<Measurement>,
    /// The latest code of each angle encoder (held between samples).
    held_codes: (u16, u16),
    storage_ok: bool,
    store_damaged: bool,
    /// The board reported the flash itself damaged
    /// ([`App::report_store_damage`]); kept until a good save.
    medium_damaged: bool,
    /// Frames written neither whole nor at all.
    dropped: u32,
    /// A Reset was answered: the application restarts once the reply is
    /// out.
    restart_pending: bool,
    /// What the tick so far holds: one of a request, a weighing or a
    /// background step fits a tick's budget, not two ([`Tick`]).
    tick: Tick,
    /// A Reset was answered and the board should restart the chip.
    reset: bool,
    /// The MT-SICS side of the line.
    sics: sics::Session,
    /// The last output was a text line (the next frame starts with a
    /// delimiter).
    after_text: bool,
    /// The latest Guidance message and the time of the weighing it was
    /// computed from (ms).
    guide: Option<(u32, Message)>,
    /// The guidance under way (its search advances in
    /// [`App::background`]) and the time of its weighing (ms).
    guiding: Option<(u32, GuidanceSearch)>,
    /// The calibration keys the stored record lacks: no weight while any
    /// is missing.
    missing: KeySet,
    /// The store holds every key of the configuration in force that the
    /// record has (a save since the start wrote them): a save then writes
    /// only the keys its request changed.
    store_in_sync: bool,
    /// The magnets of the two angle encoders as the board last read their
    /// diagnostics (`None`: not read, e.g. no such register).
    magnets: [Option<bool>; 2],
    /// A configuration being staged key by key (ConfigBegin, ConfigSet),
    /// with the keys set so far: applied whole by ConfigCommit.
    pending: Option<(Config, KeySet)>,
    /// A configuration change under way over three ticks (`change.rs`).
    change: Option<change::Change>,
    /// Bytes that arrived while it was: taken once it ends.
    held: held::Held,
    /// The board's name, as the Build request answers it
    /// ([`App::set_board`]).
    board: &'static str,
}

impl<F: NorFlash> App<F> {
    /// Starts, with the tables held by value (desktop and tests): see
    /// [`App::with_tables`].
    pub fn new(store: Store<F>, device_id: u64) -> Self {
        App::with_tables(store, device_id, FrictionInverter::EMPTY)
    }
}

impl<F: NorFlash, T: BorrowMut<FrictionInverter>> App<F, T> {
    /// Starts: the stored configuration if there is a valid one (the log
    /// of `crate::storage`, or a record of earlier firmware), else the
    /// defaults. `tables` is where the
    /// pipeline keeps its per-scale tables (what it holds does not matter:
    /// the first sample builds them there), e.g. a board's
    /// `ConstStaticCell<FrictionInverter>` of [`FrictionInverter::EMPTY`].
    pub fn with_tables(store: Store<F>, device_id: u64, tables: T) -> Self {
        App::with_factory(store, device_id, tables, Config::default())
    }

    /// As [`App::with_tables`], with `factory` in place of the defaults
    /// while the store holds no configuration (a virtual instrument comes
    /// calibrated to its simulated scale). A factory configuration that
    /// does not validate gives way to the defaults.
    pub fn with_factory(store: Store<F>, device_id: u64, tables: T, factory: Config) -> Self {
        let mut app = App::unstarted(store, device_id, tables, factory);
        app.start();
        app
    }

    /// The application before its start: the factory configuration in
    /// force, the store not read. A board places it where it keeps it (a
    /// static) and then calls [`App::start`], so that the start's reading
    /// of the store does not run beside a temporary App on its stack.
    pub fn unstarted(store: Store<F>, device_id: u64, tables: T, factory: Config) -> Self {
        let (cfg, scale) = match factory.validate() {
            Ok(s) => (factory, s),
            Err(_) => match Config::default().validate() {
                Ok(s) => (Config::default(), s),
                Err(_) => unreachable_defaults(),
            },
        };
        // The pipeline's tables (16 KiB) are built in place by the first
        // samples, once the App stands where the caller keeps it.
        App {
            pipeline: Pipeline::with_tables(cfg, scale, tables),
            store,
            factory,
            decoder: Decoder::new(),
            device_id,
            stream: None,
            stream_seq: 0,
            next_stream_ms: 0,
            last: None,
            held_codes: (0, 0),
            storage_ok: false,
            store_damaged: false,
            medium_damaged: false,
            dropped: 0,
            restart_pending: false,
            tick: Tick::default(),
            reset: false,
            sics: sics::Session::new(),
            after_text: false,
            guide: None,
            guiding: None,
            store_in_sync: false,
            missing: KeySet::NONE,
            magnets: [None, None],
            pending: None,
            change: None,
            held: held::Held::new(),
            board: "unknown",
        }
    }

    /// Starts, as at power-up: the stored configuration (or the factory
    /// one), its zero and tare.
    pub fn start(&mut self) {
        self.restart(false);
        self.pipeline.power_up();
    }

    /// As at power-up: the stored configuration read again, filters, zero
    /// and tare from the store, the MT-SICS session cleared, the stream
    /// stopped unless `keep_stream` (the link's counters and the decoders'
    /// positions in the byte stream are kept).
    fn restart(&mut self, keep_stream: bool) {
        let l = load(&mut self.store, self.factory);
        self.pipeline.reconfigure_validated(l.cfg, l.scale);
        self.missing = l.missing;
        self.pending = None;
        self.change = None;
        self.held.clear();
        self.pipeline.set_uncalibrated(!l.missing.is_empty());
        if let Some(z) = l.zero {
            self.pipeline.restore_zero_tare(z);
        }
        self.storage_ok = l.storage_ok;
        self.store_damaged = l.damaged || self.medium_damaged;
        if !keep_stream {
            self.stream = None;
            self.stream_seq = 0;
        }
        self.last = None;
        self.guide = None;
        self.guiding = None;
        self.store_in_sync = false;
        self.sics.clear();
    }

    /// Whether a Reset was answered since the last call: a board then
    /// restarts the chip (the application has already restarted itself).
    pub fn take_reset(&mut self) -> bool {
        core::mem::take(&mut self.reset)
    }

    /// The board found the flash under the store damaged (on the desktop:
    /// a flash file cut short): reported as `store_damaged` in the status
    /// and failed in SelfTest, as a damaged slot is, until a save rewrites
    /// the store.
    pub fn report_store_damage(&mut self) {
        self.medium_damaged = true;
        self.store_damaged = true;
    }

    /// What the board read of the angle encoders' magnets (psi0, psie:
    /// `None` not read): reported by SelfTest (bits 5 and 6). The board
    /// also gives the pipeline that encoder's samples as invalid while its
    /// magnet is bad (`drivers::as5048a::MagnetWatch::vet`).
    pub fn report_magnets(&mut self, psi0: Option<bool>, psie: Option<bool>) {
        self.magnets = [psi0, psie];
    }

    /// Names the board, for the Build request's answer (e.g.
    /// `stm32f411-blackpill`; `unknown` until set).
    pub fn set_board(&mut self, name: &'static str) {
        self.board = name;
    }

    /// A frame the board could not send (its transmit queue full): counted
    /// with the application's own in LinkStats.
    pub fn note_dropped(&mut self) {
        self.dropped = self.dropped.wrapping_add(1);
    }

    /// Background work while the board has nothing else to do, one step
    /// of at most about 25,000 instructions on a Cortex-M4F: of a
    /// weighing-table build under way (after start or a configuration
    /// change), else of the guidance back to balance a stream asked for.
    /// None in a tick whose sample weighed or that answered a request
    /// (its budget is spent: the next tick's idle time takes it). Whether
    /// a step was taken and more remain (`false`: nothing more until the
    /// next sample).
    #[inline(never)]
    pub fn background(&mut self) -> bool {
        if self.tick.full() {
            // This tick weighed or answered a request: the step waits for
            // the next (the weighing then waits for it, [`App::on_sample`]).
            return false;
        }
        if self.pipeline.building() {
            return self.pipeline.build_step();
        }
        let Some((t, mut g)) = self.guiding.take() else {
            return false;
        };
        match self.pipeline.step_guidance(&mut g) {
            Some(done) => {
                self.guide = Some((t, self.guidance_frame(t, Some(done))));
                false
            }
            None => {
                self.guiding = Some((t, g));
                true
            }
        }
    }

    /// The store, back (e.g. to simulate a reboot).
    pub fn into_store(self) -> Store<F> {
        self.store
    }

    /// The pipeline.
    pub fn pipeline(&self) -> &Pipeline<T> {
        &self.pipeline
    }

    /// The latest measurement.
    pub fn last(&self) -> Option<Measurement> {
        self.last
    }

    /// One sensor tick; writes a measurement frame into `tx` when the
    /// stream is due, and what MT-SICS owes (a waiting `S`, `Z` or `T`
    /// that is done, the next `SIR` reading). Returns the bytes written.
    #[inline(never)]
    pub fn on_sample(&mut self, now_ms: u32, raw: RawSample, tx: &mut [u8]) -> usize {
        let changing = self.change.is_some();
        let mut len = self.tick_start(now_ms, true, tx);
        // A tick holds one of a request, a weighing (about 40,000
        // instructions on a Cortex-M4F) or a background step: the
        // weighing waits a tick after a request, and after a weighing that
        // left background work waiting, but never two ticks in a row
        // (save for the steps of a configuration change, which restarts
        // the weighing anyway).
        let waiting = self.pipeline.building() || self.guiding.is_some();
        let defer =
            changing || !self.tick.deferred && (self.tick.request || (self.tick.worked && waiting));
        if defer {
            self.pipeline.defer_weighing();
        }
        let mut m = self.pipeline.on_sample(now_ms, raw);
        self.tick = Tick {
            request: false,
            worked: self.pipeline.worked() || self.tick.request,
            deferred: defer,
        };
        if self.pipeline.take_learned_index(now_ms).is_some() {
            self.store_learned_index();
        }
        // The initial zero at power-up is stored as a zero command's (a
        // failed save keeps it in force until the next start).
        if self.pipeline.take_zero_to_store() && !self.persist_zero_tare() {
            crate::log!("the initial zero was not stored");
        }
        m.status.set_if(Status::STORE_DAMAGED, self.store_damaged);
        self.last = Some(m);
        if let Some(s) = raw.psi0 {
            self.held_codes.0 = s.code;
        }
        if let Some(s) = raw.psie {
            self.held_codes.1 = s.code;
        }
        if let Some(stream) = self.stream {
            let due = now_ms.wrapping_sub(self.next_stream_ms) as i32 >= 0;
            // The first reading of a guidance stream (and the first after
            // a configuration change) waits for its guidance: a search of
            // a dozen steps in the board's idle time, a few milliseconds.
            let waiting = due && stream.guidance && self.guide.is_none() && {
                self.guidance_due(now_ms);
                self.guide.is_none()
            };
            if due && !waiting {
                self.next_stream_ms = now_ms.wrapping_add(1000 / stream.rate_hz.max(1) as u32);
                let meas = elastica_proto::Measurement {
                    t_ms: now_ms,
                    // No weight is sent as 0 with the status saying so
                    // (no_weight) and why.
                    p2_n: m.p2_n.unwrap_or(0.0) as f32,
                    sigma_n: m.sigma_n.unwrap_or(0.0) as f32,
                    repeat_sigma_n: m.repeat_sigma_n.unwrap_or(0.0) as f32,
                    status: m.status.0,
                };
                let msg = if stream.raw {
                    Message::MeasurementRaw(
                        meas,
                        elastica_proto::Raw {
                            psi0_code: self.held_codes.0,
                            psie_code: self.held_codes.1,
                            quad_count: raw.quad_count,
                        },
                    )
                } else {
                    Message::Measurement(meas)
                };
                let seq = self.stream_seq;
                self.stream_seq = seq.wrapping_add(1);
                len += self.send_frame(tx, len, &Frame { seq, msg });
                if stream.guidance {
                    let g = self.guidance_due(now_ms);
                    len += self.send_frame(tx, len, &Frame { seq, msg: g });
                }
            }
        }
        len + self.sics_tick(now_ms, tx, len)
    }

    /// The work that waits for the start of a tick: the next step of a
    /// configuration change under way (stored, then applied and
    /// answered), or else the bytes held while it was, taken now that it
    /// ended. [`App::on_sample`] does it first; a caller without samples
    /// (a test, a device whose clock stands still) calls it itself, once
    /// per tick. The bytes written into `tx`.
    pub fn poll(&mut self, now_ms: u32, tx: &mut [u8]) -> usize {
        self.tick_start(now_ms, false, tx)
    }

    /// [`App::poll`], or the same at the start of a sample (`sample`:
    /// then no step in the tick the change began).
    fn tick_start(&mut self, now_ms: u32, sample: bool, tx: &mut [u8]) -> usize {
        if self.change.is_some() {
            self.advance_change(sample, tx, 0)
        } else if self.held.is_empty() {
            0
        } else {
            let held = self.held.take();
            self.take_bytes(now_ms, &held, tx, 0, false)
        }
    }

    /// The Guidance message a reading goes out with: the latest finished
    /// one. Every GUIDANCE_MS a new one is started from the latest
    /// weighing, its search run by [`App::background`] a table evaluation
    /// at a time (a dozen steps); a stream's first reading waits for the
    /// first (else its message would have the held force and no balance).
    fn guidance_due(&mut self, now_ms: u32) -> Message {
        let stale = self
            .guide
            .is_none_or(|(t, _)| now_ms.wrapping_sub(t) >= GUIDANCE_MS);
        if stale && self.guiding.is_none() {
            match self.pipeline.start_guidance() {
                Some(g) => self.guiding = Some((now_ms, g)),
                None => self.guide = Some((now_ms, self.guidance_frame(now_ms, None))),
            }
        }
        match (self.guide, self.guiding) {
            (Some((_, m)), _) => m,
            (None, Some((t, g))) => self.guidance_frame(t, Some(g.held)),
            (None, None) => self.guidance_frame(now_ms, None),
        }
    }

    /// The Guidance message of a guidance (flags clear and zeros where
    /// there is none: no NaN crosses the link), of the weighing at `t_ms`.
    fn guidance_frame(&self, t_ms: u32, g: Option<Guidance>) -> Message {
        use elastica_proto::Guidance as G;
        let (held, balance) = (
            g.filter(|g| g.held_n.is_finite() && g.held_sigma_n.is_finite()),
            g.and_then(|g| Some((g.to_balance_m?, g.stiffness_n_per_m?)))
                .filter(|(d, k)| d.is_finite() && k.is_finite()),
        );
        Message::Guidance(G {
            t_ms,
            held_n: held.map_or(0.0, |g| g.held_n as f32),
            held_sigma_n: held.map_or(0.0, |g| g.held_sigma_n as f32),
            limit_n: self.pipeline.config().max_friction_n as f32,
            to_balance_m: balance.map_or(0.0, |b| b.0 as f32),
            stiffness_n_per_m: balance.map_or(0.0, |b| b.1 as f32),
            flags: if held.is_some() { G::HELD } else { 0 }
                | if balance.is_some() { G::BALANCE } else { 0 },
        })
    }

    /// A writer into `tx` from `at`.
    fn out<'a>(&'a mut self, tx: &'a mut [u8], at: usize) -> Out<'a> {
        Out {
            buf: tx,
            len: at,
            dropped: &mut self.dropped,
            after_text: &mut self.after_text,
        }
    }

    /// Writes a frame into `tx` at `at`; the bytes written.
    fn send_frame(&mut self, tx: &mut [u8], at: usize, f: &Frame) -> usize {
        let mut o = self.out(tx, at);
        o.frame(f);
        o.len - at
    }

    /// Writes a text line into `tx` at `at`; the bytes written.
    fn send_text(&mut self, tx: &mut [u8], at: usize, line: &[u8]) -> usize {
        let mut o = self.out(tx, at);
        o.text(line);
        o.len - at
    }

    /// Bytes from the host, MT-SICS lines and binary frames alike; replies
    /// go into `tx`, each whole (a reply that does not fit is dropped and
    /// counted: give `tx` room for one reply per request in `rx` (a
    /// binary reply is at most [`elastica_proto::MAX_ENCODED`] bytes,
    /// MT-SICS `I0` 16 lines of at most 16), or feed one byte at a time as
    /// the boards do). Returns the bytes written.
    #[inline(never)]
    pub fn on_bytes(&mut self, now_ms: u32, rx: &[u8], tx: &mut [u8]) -> usize {
        self.take_bytes(now_ms, rx, tx, 0, true)
    }

    /// [`App::on_bytes`] writing from `at`: each byte taken in turn until
    /// a configuration change begins, the rest held until it ends; bytes
    /// from the wire (`wire`, not a replay of held ones) of a request that
    /// did not fit among them are dropped to its end.
    fn take_bytes(
        &mut self,
        now_ms: u32,
        rx: &[u8],
        tx: &mut [u8],
        at: usize,
        wire: bool,
    ) -> usize {
        let mut len = at;
        for (i, &b) in rx.iter().enumerate() {
            if self.change.is_some() {
                if wire {
                    self.hold(&rx[i..]);
                } else {
                    self.held.restore(&rx[i..]);
                }
                break;
            }
            if wire && self.held.dropping() {
                self.hold(&rx[i..=i]);
                continue;
            }
            len += self.take_byte(now_ms, b, tx, len);
        }
        len - at
    }

    /// One byte from the host; the reply it completes written into `tx`
    /// at `len`, its length returned.
    fn take_byte(&mut self, now_ms: u32, b: u8, tx: &mut [u8], len: usize) -> usize {
        let at = len;
        let mut len = len;
        // Every byte goes to both: a text line, once closed, is taken
        // back from the frame decoder; a frame resets the splitter.
        match self.sics.take_line(b) {
            // A command line: it was no binary frame.
            Some(sics::LineEvent::Text(cmd)) => {
                self.tick.request = true;
                self.decoder.discard();
                len += self.sics_line(now_ms, Some(cmd), tx, len);
                return len - at;
            }
            // Garbled, or a CR LF inside a binary frame: answered,
            // and the frame decoder keeps the byte.
            Some(sics::LineEvent::Garbled) => len += self.sics_line(now_ms, None, tx, len),
            None => {}
        }
        let reply = match self.decoder.push(b) {
            Some(Ok(f)) => {
                self.tick.request = true;
                self.handle(now_ms, f.seq, f.msg).map(|m| (f.seq, m))
            }
            // Intact but unreadable (another version, a malformed
            // payload): answered in our version. Garbage is only
            // counted.
            Some(Err(e)) => e.answerable().map(|(of, seq)| {
                (
                    seq,
                    Message::Error {
                        of,
                        code: code::MALFORMED,
                    },
                )
            }),
            None => None,
        };
        if let Some((seq, msg)) = reply {
            self.tick.request = true;
            len += self.send_frame(tx, len, &Frame { seq, msg });
            if core::mem::take(&mut self.restart_pending) {
                // Answered first, then restarted.
                self.restart(false);
            }
        }
        len - at
    }

    /// The decoder's counters (frames, rejected runs).
    pub fn link_stats(&self) -> elastica_proto::Stats {
        self.decoder.stats()
    }

    /// Erases the store's spare sector if it needs it (a board calls it
    /// at start, before its host link is up: an erase stalls the CPU for
    /// 1 to 2 s on the F411), so that a compaction during weighing only
    /// programs. Whether it erased; a failure is the next save's to see.
    pub fn prepare_store(&mut self) -> bool {
        self.store.erase_spare().unwrap_or(false)
    }

    /// Frames dropped so far (replies and readings that did not fit).
    pub fn dropped(&self) -> u32 {
        self.dropped
    }

    /// Stores the configuration with the index mark's length the pipeline
    /// has just learned (with the rod at rest). A failed save keeps it in
    /// force until the next start, when it is learned again. Its own
    /// function so that its copies stay out of every sample's frame.
    #[inline(never)]
    fn store_learned_index(&mut self) {
        let (c, z) = (*self.pipeline.config(), self.pipeline.zero_tare());
        let keys = KeySet::of(elastica_proto::config_key::INDEX_A_M);
        if !self.persist(&c, keys, &z) {
            crate::log!("the learned index mark was not stored");
        }
    }

    /// Stores `c` and the zero and tare `z` as one batch of the log:
    /// every key whose value changed, a calibration key the record lacks
    /// only when `keys` sets it (it stays missing otherwise: no default is
    /// ever stored as a calibration). Whether it is stored; the keys of
    /// `keys` are no longer missing once it is.
    fn persist(&mut self, c: &Config, keys: KeySet, z: &ZeroTare) -> bool {
        // Every key the record has (not the missing ones) once after a
        // start, so that the log holds the whole configuration in force;
        // then only the keys a request changes.
        let write = if self.store_in_sync {
            keys
        } else {
            KeySet::ALL.without(self.missing).with(keys)
        };
        let mut changes = heapless::Vec::<(u8, f64), MAX_ITEMS>::new();
        for item in record::items(c, write, z) {
            if changes.push(item).is_err() {
                return false;
            }
        }
        let ok = self.store.commit(&changes).is_ok();
        self.store_in_sync = ok;
        if ok {
            // A good save rewrote what was damaged.
            self.medium_damaged = false;
            self.store_damaged = self.store.damaged();
            self.missing = self.missing.without(keys);
        }
        ok
    }

    /// The last measurement's status with what a command may have changed
    /// since (zero, tare and the stability they restart) as it is now: a
    /// Status right after a tare's Ack says tared, not the sample before.
    fn status_now(&self) -> Status {
        let moved = Status::STABLE | Status::ZEROED | Status::TARED | Status::STORE_DAMAGED;
        let mut s = Status(self.last.map_or(Status::NO_WEIGHT, |m| m.status.0) & !moved);
        let z = self.pipeline.zero_tare();
        s.set_if(Status::STABLE, self.pipeline.is_stable());
        s.set_if(Status::ZEROED, z.zeroed);
        s.set_if(Status::TARED, z.tared);
        s.set_if(Status::STORE_DAMAGED, self.store_damaged);
        s
    }
}

/// Unreachable in practice: `Config::default()` is a valid scale (tested
/// in `default_configuration_is_valid`); halts rather than panics.
/// What a board's tick (from one sample to the next) has done so far.
#[derive(Debug, Clone, Copy, Default)]
struct Tick {
    /// A request was answered since the last sample.
    request: bool,
    /// The last sample did table work, or answered a request before it.
    worked: bool,
    /// The last sample left its weighing to this one.
    deferred: bool,
}

impl Tick {
    /// No room left for a background step before the next sample.
    fn full(&self) -> bool {
        self.request || self.worked
    }
}

fn unreachable_defaults() -> ! {
    loop {
        core::hint::spin_loop();
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn default_configuration_is_valid() {
        assert!(crate::pipeline::Pipeline::new(crate::pipeline::Config::default()).is_ok());
    }
}
