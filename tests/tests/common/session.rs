//! A host and a sample feed for tests that drive the whole application:
//! requests in, replies and stream frames out, simulator samples in.
#![allow(dead_code)]

use super::{SECTOR, SimFlash};
use elastica_firmware::app::App;
use elastica_firmware::pipeline::{AngleSample, RawSample};
use elastica_firmware::storage::Store;
use elastica_proto::{Decoder, Frame, MAX_ENCODED, Message, encode};
use elastica_sim::{Simulator, scenario};

/// The host's end of the link.
pub struct Host {
    pub seq: u16,
    pub dec: Decoder,
}

impl Host {
    pub fn request(&mut self, app: &mut App<SimFlash>, now: u32, msg: Message) -> Vec<Frame> {
        self.seq = self.seq.wrapping_add(1);
        let mut buf = [0u8; MAX_ENCODED];
        let n = encode(&Frame { seq: self.seq, msg }, &mut buf).unwrap();
        let mut tx = [0u8; 512];
        let m = app.on_bytes(now, &buf[..n], &mut tx);
        let mut out = self.frames(&tx[..m]);
        // The ticks after: a configuration change is stored and applied
        // over two (a board's samples do this; here no time passes).
        for t in 1..=2 {
            let m = app.poll(now + t, &mut tx);
            out.extend(self.frames(&tx[..m]));
        }
        out
    }
    pub fn frames(&mut self, bytes: &[u8]) -> Vec<Frame> {
        bytes
            .iter()
            .filter_map(|&b| self.dec.push(b))
            .map(|r| r.unwrap())
            .collect()
    }
    pub fn reply(&mut self, app: &mut App<SimFlash>, now: u32, msg: Message) -> Message {
        let f = self.request(app, now, msg);
        assert_eq!(f.len(), 1, "one reply per request: {f:?}");
        assert_eq!(
            f[0].seq, self.seq,
            "the reply echoes the request's sequence number"
        );
        f[0].msg
    }
}

/// A fresh instrument (device id 1) on the step-load scenario, and a host.
pub fn step_load_session(seed: u64) -> (App<SimFlash>, Simulator, Host) {
    let sc = scenario("step-load").unwrap();
    let sim = Simulator::new(sc.params, sc.timeline, seed).unwrap();
    let app = App::new(store(SimFlash::new()), 1);
    let host = Host {
        seq: 0,
        dec: Decoder::new(),
    };
    (app, sim, host)
}

pub fn store(flash: SimFlash) -> Store<SimFlash> {
    Store::new(flash, 0, 2 * SECTOR as u32).unwrap()
}

/// Feeds the app simulator samples for `ms` milliseconds, returning the
/// stream frames it sent.
pub fn run(app: &mut App<SimFlash>, sim: &mut Simulator, host: &mut Host, ms: u32) -> Vec<Frame> {
    let mut frames = Vec::new();
    for _ in 0..ms {
        let s = sim.next_sample().unwrap();
        let angle = |r: elastica_sim::sensors::AngleReading| {
            r.fresh.then_some(AngleSample {
                code: r.code,
                valid: r.valid,
            })
        };
        let raw = RawSample {
            psi0: angle(s.psi0),
            psie: angle(s.psie),
            quad_count: s.truth.quad_count as i32,
            quad_invalid: 0,
            home_switch: false,
            quad_index: None,
        };
        // A board's idle time between samples.
        for _ in 0..elastica_firmware::app::BOARD_STEPS_PER_MS {
            app.background();
        }
        let mut tx = [0u8; 256];
        let n = app.on_sample((s.t_s * 1000.0).round() as u32, raw, &mut tx);
        frames.extend(host.frames(&tx[..n]));
    }
    frames
}
