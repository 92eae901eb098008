//! The rods and sensor sets the conformance suite runs every scenario on:
//! changes to a scenario's simulated instrument, through the simulator's
//! own parameters.

use elastica_sim::SimParams;

/// One rod and sensor set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RodSet {
    /// Its name in the scoreboard.
    pub name: &'static str,
    /// One line on what differs from the reference instrument.
    pub about: &'static str,
    /// Factor on the bending stiffness B.
    pub b_factor: f64,
    /// Factor on the static and kinetic friction of the reference
    /// sleeve; a scenario with a sleeve of its own (friction, the
    /// clamped calibration rod) keeps it.
    pub friction_factor: f64,
    /// Resolution of both angle encoders (bits).
    pub angle_bits: u8,
    /// Noise of both angle encoders before quantisation (rad).
    pub angle_noise_rad: f64,
    /// Counts per metre of the sliding-length encoder.
    pub counts_per_m: f64,
    /// How the count is taken.
    pub counter: Counter,
}

pub use elastica_firmware::sim_source::Counter;

/// The sets: the reference instrument, a stiff rod read by coarse sensors,
/// a flexible rod read by fine ones, and encoders from 0.1 to 2 codes of
/// noise.
pub const RODS: [RodSet; 5] = [
    RodSet {
        name: "reference",
        about: "B 0.1 N m^2, sleeve 2 N, 14-bit encoders with 2e-4 rad noise, 10,000 counts/m polled at 1 kHz",
        b_factor: 1.0,
        friction_factor: 1.0,
        angle_bits: 14,
        angle_noise_rad: 2e-4,
        counts_per_m: 1e4,
        counter: Counter::Polled,
    },
    RodSet {
        name: "stiff-coarse",
        about: "B x2, sleeve 2.5 N, 12-bit encoders with 8e-4 rad noise, 5,000 counts/m polled at 1 kHz",
        b_factor: 2.0,
        friction_factor: 1.25,
        angle_bits: 12,
        angle_noise_rad: 8e-4,
        counts_per_m: 5e3,
        counter: Counter::Polled,
    },
    RodSet {
        name: "flexible-fine",
        about: "B x0.6, sleeve 1.5 N, 16-bit encoders with 1e-4 rad noise, 40,000 counts/m on a hardware counter",
        b_factor: 0.6,
        friction_factor: 0.75,
        angle_bits: 16,
        angle_noise_rad: 1e-4,
        counts_per_m: 4e4,
        counter: Counter::Hardware,
    },
    RodSet {
        name: "quiet-encoders",
        about: "14-bit encoders with 0.1 code of noise (3.8e-5 rad), too quiet to dither: their codes cannot tell a frozen encoder (only its flag can); 10,000 counts/m on a hardware counter",
        b_factor: 1.0,
        friction_factor: 1.0,
        angle_bits: 14,
        angle_noise_rad: 0.1 * CODE_14_BITS_RAD,
        counts_per_m: 1e4,
        counter: Counter::Hardware,
    },
    RodSet {
        name: "noisy-encoders",
        about: "B x1.3, sleeve 2.2 N, 14-bit encoders with 2 codes of noise (7.7e-4 rad), 10,000 counts/m polled at 1 kHz",
        b_factor: 1.3,
        friction_factor: 1.1,
        angle_bits: 14,
        angle_noise_rad: 2.0 * CODE_14_BITS_RAD,
        counts_per_m: 1e4,
        counter: Counter::Polled,
    },
];

/// One code of a 14-bit encoder (rad).
const CODE_14_BITS_RAD: f64 = core::f64::consts::TAU / 16384.0;

/// The scenarios a sensor set cannot pass by design, and why: they run
/// and are shown, not judged.
pub const UNDETECTABLE: [(&str, &str, &str); 1] = [(
    "stuck-sensor",
    "quiet-encoders",
    "a right-tip encoder with 0.1 code of noise freezes and nothing says so: a healthy one repeats its code for millions of readings, so the codes cannot tell (its flagged twin, stuck-flagged, is judged)",
)];

/// Why `scenario` on `rod` is not judged, if it is not.
pub fn undetectable(scenario: &str, rod: &str) -> Option<&'static str> {
    UNDETECTABLE
        .iter()
        .find(|u| u.0 == scenario && u.1 == rod)
        .map(|u| u.2)
}

impl RodSet {
    /// The scenario's instrument with this set's rod and sensors.
    pub fn apply(&self, p: &SimParams) -> SimParams {
        let mut q = *p;
        q.rod.b_nm2 *= self.b_factor;
        let reference = SimParams::default().rod;
        if p.rod.friction_static_n == reference.friction_static_n
            && p.rod.friction_kinetic_n == reference.friction_kinetic_n
        {
            q.rod.friction_static_n *= self.friction_factor;
            q.rod.friction_kinetic_n *= self.friction_factor;
        }
        for a in [&mut q.psi0, &mut q.psie] {
            a.bits = self.angle_bits;
            a.noise_rad = self.angle_noise_rad;
        }
        // A scenario's vibration along the sleeve stays the same in counts
        // (a dither of under a count on every set's encoder).
        q.vibration_a_m = p.vibration_a_m * p.quad.counts_per_m / self.counts_per_m;
        q.quad.counts_per_m = self.counts_per_m;
        q
    }
}

/// The set of this name.
pub fn rod(name: &str) -> Option<RodSet> {
    RODS.iter().find(|r| r.name == name).copied()
}
