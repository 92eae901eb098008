//! Every parameter of a simulated instrument, with its unit.

/// Standard gravity (m/s^2), to turn the weights into moving masses.
pub const G: f64 = 9.806_65;

/// The rod, the sleeve and the loads.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RodParams {
    /// Sleeve inclination from the vertical (rad).
    pub alpha_rad: f64,
    /// Counterweight P1 at the start (N).
    pub p1_n: f64,
    /// Bending stiffness B at the reference temperature (N m^2).
    pub b_nm2: f64,
    /// Free length outside the sleeve (m).
    pub lbar_m: f64,
    /// Sleeve length (m).
    pub l_star_m: f64,
    /// Mass per unit length of the lamina (kg/m).
    pub mass_per_length_kg_per_m: f64,
    /// Viscous damping of the sliding motion (N s/m).
    pub damping_n_s_per_m: f64,
    /// Static (breakaway) sleeve friction force (N).
    pub friction_static_n: f64,
    /// Kinetic (sliding) sleeve friction force (N), at most the static one.
    pub friction_kinetic_n: f64,
    /// Relative change of B per kelvin (1/K); steel springs are about -2.5e-4.
    pub b_temp_coeff_per_k: f64,
    /// Temperature at which B holds (deg C).
    pub t_ref_c: f64,
    /// A centring spring on the rod, pulling it back toward `spring_rest_m`
    /// with `-k (a - a_rest)` (N/m); 0: none. Stiffer than dF/da over the
    /// range it makes the balance stable (`elastica design`).
    pub spring_n_per_m: f64,
    /// The spring's rest length (m).
    pub spring_rest_m: f64,
}

/// An absolute magnetic angle encoder at a tip hinge (reads psi directly).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleParams {
    /// Resolution (bits): 12 for an AS5600, 14 for an AS5048A.
    pub bits: u8,
    /// Gaussian noise of the angle before quantisation (rad).
    pub noise_rad: f64,
    /// Zero offset added to the true angle (rad).
    pub offset_rad: f64,
    /// Sample rate (Hz).
    pub rate_hz: f64,
}

/// The incremental (quadrature) encoder on the sliding length a.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadParams {
    /// Counts per metre of a (x4 decoding: one count per A/B edge).
    pub counts_per_m: f64,
    /// The count at a = 0 (the encoder's arbitrary zero).
    pub offset_counts: i64,
    /// The board's counter starts at 0 at power-up wherever the rod is (an
    /// incremental encoder without a stored position): the instrument must
    /// home. When false the counter reads the absolute count.
    pub incremental: bool,
    /// Where the encoder's index mark is (m of a); negative: it has none.
    /// The board's counter latches its count as the rod passes the mark.
    pub index_at_m: f64,
    /// The index pulse's width (counts): Z is high over this many count
    /// cells from the mark's (1: a gated x4 index; 4: a full A/B cycle).
    pub index_width_counts: u32,
}

/// A whole simulated instrument.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimParams {
    /// Mechanics.
    pub rod: RodParams,
    /// Encoder at the left (counterweight) tip.
    pub psi0: AngleParams,
    /// Encoder at the right (weight) tip.
    pub psie: AngleParams,
    /// Encoder on a.
    pub quad: QuadParams,
    /// Integrator time step (s).
    pub dt_s: f64,
    /// Rows of the trace per second; the quadrature lines are sampled at
    /// this rate (Hz), an integer multiple of 1/dt is not required.
    pub sample_rate_hz: f64,
    /// Weight on the pan at t = 0 (N): the empty pan, part of P2.
    pub p2_start_n: f64,
    /// Temperature at t = 0 (deg C).
    pub temp_start_c: f64,
    /// The bench's vibration: its frequency (Hz).
    pub vibration_hz: f64,
    /// The vibration's amplitude along the sleeve, as the length encoder
    /// sees it (m): the count dithers where it exceeds a count's edge.
    pub vibration_a_m: f64,
    /// The vibration's amplitude at both tips, as the angle encoders see
    /// it (rad).
    pub vibration_tip_rad: f64,
}

impl Default for SimParams {
    /// The reference instrument: alpha = 30 deg, P1 = 5 N, B = 0.1 N m^2,
    /// lbar = 0.5 m, a sticky sleeve (the frictionless equilibrium is
    /// unstable, see `elastica_core::axial_state`), 14-bit angle encoders at
    /// 100 Hz, 10,000 counts/m on a, 1 ms step, 1 kHz trace.
    fn default() -> Self {
        let angle = AngleParams {
            bits: 14,
            noise_rad: 2e-4,
            offset_rad: 0.0,
            rate_hz: 100.0,
        };
        SimParams {
            rod: RodParams {
                alpha_rad: 30f64.to_radians(),
                p1_n: 5.0,
                b_nm2: 0.1,
                lbar_m: 0.5,
                l_star_m: 0.1,
                mass_per_length_kg_per_m: 0.05,
                damping_n_s_per_m: 2.0,
                friction_static_n: 2.0,
                friction_kinetic_n: 1.5,
                b_temp_coeff_per_k: -2.5e-4,
                t_ref_c: 20.0,
                spring_n_per_m: 0.0,
                spring_rest_m: 0.25,
            },
            psi0: angle,
            psie: angle,
            quad: QuadParams {
                counts_per_m: 1e4,
                offset_counts: 1000,
                incremental: false,
                index_at_m: -1.0,
                index_width_counts: 1,
            },
            dt_s: 1e-3,
            sample_rate_hz: 1000.0,
            p2_start_n: 6.0,
            temp_start_c: 20.0,
            vibration_hz: 0.0,
            vibration_a_m: 0.0,
            vibration_tip_rad: 0.0,
        }
    }
}

/// Number of named parameters (see [`SimParams::entries`]).
pub const PARAM_COUNT: usize = 33;

impl SimParams {
    /// Every parameter as (name, value): the names of the trace header and
    /// of a parameter file, with units in the names.
    pub fn entries(&self) -> [(&'static str, f64); PARAM_COUNT] {
        let (r, a, b, q) = (&self.rod, &self.psi0, &self.psie, &self.quad);
        [
            ("alpha_rad", r.alpha_rad),
            ("p1_n", r.p1_n),
            ("b_nm2", r.b_nm2),
            ("lbar_m", r.lbar_m),
            ("l_star_m", r.l_star_m),
            ("mass_per_length_kg_per_m", r.mass_per_length_kg_per_m),
            ("damping_n_s_per_m", r.damping_n_s_per_m),
            ("friction_static_n", r.friction_static_n),
            ("friction_kinetic_n", r.friction_kinetic_n),
            ("b_temp_coeff_per_k", r.b_temp_coeff_per_k),
            ("t_ref_c", r.t_ref_c),
            ("spring_n_per_m", r.spring_n_per_m),
            ("spring_rest_m", r.spring_rest_m),
            ("psi0_bits", a.bits as f64),
            ("psi0_noise_rad", a.noise_rad),
            ("psi0_offset_rad", a.offset_rad),
            ("psi0_rate_hz", a.rate_hz),
            ("psie_bits", b.bits as f64),
            ("psie_noise_rad", b.noise_rad),
            ("psie_offset_rad", b.offset_rad),
            ("psie_rate_hz", b.rate_hz),
            ("quad_counts_per_m", q.counts_per_m),
            ("quad_offset_counts", q.offset_counts as f64),
            ("quad_incremental", q.incremental as u8 as f64),
            ("quad_index_at_m", q.index_at_m),
            ("quad_index_width_counts", q.index_width_counts as f64),
            ("dt_s", self.dt_s),
            ("sample_rate_hz", self.sample_rate_hz),
            ("p2_start_n", self.p2_start_n),
            ("temp_start_c", self.temp_start_c),
            ("vibration_hz", self.vibration_hz),
            ("vibration_a_m", self.vibration_a_m),
            ("vibration_tip_rad", self.vibration_tip_rad),
        ]
    }

    /// Sets the parameter `name` (as in [`SimParams::entries`]). Errors:
    /// an unknown name, or a value outside the parameter's [`Domain`]
    /// ([`domain`]: finite, within its range, whole where it is a count or
    /// a switch). See also [`SimParams::check`].
    pub fn set(&mut self, name: &str, v: f64) -> Result<(), ParamError> {
        let d = domain(name).ok_or(ParamError::Unknown)?;
        if !d.accepts(v) {
            return Err(ParamError::Invalid);
        }
        let r = &mut self.rod;
        let field = match name {
            "alpha_rad" => &mut r.alpha_rad,
            "p1_n" => &mut r.p1_n,
            "b_nm2" => &mut r.b_nm2,
            "lbar_m" => &mut r.lbar_m,
            "l_star_m" => &mut r.l_star_m,
            "mass_per_length_kg_per_m" => &mut r.mass_per_length_kg_per_m,
            "damping_n_s_per_m" => &mut r.damping_n_s_per_m,
            "friction_static_n" => &mut r.friction_static_n,
            "friction_kinetic_n" => &mut r.friction_kinetic_n,
            "b_temp_coeff_per_k" => &mut r.b_temp_coeff_per_k,
            "t_ref_c" => &mut r.t_ref_c,
            "spring_n_per_m" => &mut r.spring_n_per_m,
            "spring_rest_m" => &mut r.spring_rest_m,
            "psi0_noise_rad" => &mut self.psi0.noise_rad,
            "psi0_offset_rad" => &mut self.psi0.offset_rad,
            "psi0_rate_hz" => &mut self.psi0.rate_hz,
            "psie_noise_rad" => &mut self.psie.noise_rad,
            "psie_offset_rad" => &mut self.psie.offset_rad,
            "psie_rate_hz" => &mut self.psie.rate_hz,
            "quad_counts_per_m" => &mut self.quad.counts_per_m,
            "quad_index_at_m" => &mut self.quad.index_at_m,
            "dt_s" => &mut self.dt_s,
            "sample_rate_hz" => &mut self.sample_rate_hz,
            "p2_start_n" => &mut self.p2_start_n,
            "temp_start_c" => &mut self.temp_start_c,
            "vibration_hz" => &mut self.vibration_hz,
            "vibration_a_m" => &mut self.vibration_a_m,
            "vibration_tip_rad" => &mut self.vibration_tip_rad,
            // The whole-numbered ones (the domain checked they are whole).
            "psi0_bits" => {
                self.psi0.bits = v as u8;
                return Ok(());
            }
            "psie_bits" => {
                self.psie.bits = v as u8;
                return Ok(());
            }
            "quad_offset_counts" => {
                self.quad.offset_counts = v as i64;
                return Ok(());
            }
            "quad_incremental" => {
                self.quad.incremental = v == 1.0;
                return Ok(());
            }
            "quad_index_width_counts" => {
                self.quad.index_width_counts = v as u32;
                return Ok(());
            }
            _ => return Err(ParamError::Unknown),
        };
        *field = v;
        Ok(())
    }

    /// Checks the constraints between parameters (after a batch of
    /// [`SimParams::set`]): kinetic friction at most static friction, and
    /// at least one integration step per sample (`dt_s` at most
    /// `1 / sample_rate_hz`).
    pub fn check(&self) -> Result<(), ParamError> {
        if self.rod.friction_kinetic_n > self.rod.friction_static_n
            || self.dt_s * self.sample_rate_hz > 1.0 + 1e-9
        {
            return Err(ParamError::Invalid);
        }
        Ok(())
    }
}

/// Why a parameter was not set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamError {
    /// No parameter has this name.
    Unknown,
    /// The value is outside the parameter's domain.
    Invalid,
}

/// The values a parameter may take: a closed range, whole numbers only
/// where it is a count or a switch. The ranges keep every simulation
/// bounded in work (at most `1 / (DT_MIN_S)` integration steps per
/// simulated second) and in the physics' domain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Domain {
    /// The parameter's name (as in [`SimParams::entries`]).
    pub name: &'static str,
    /// The smallest value (inclusive), in the parameter's unit.
    pub min: f64,
    /// The largest value (inclusive), in the parameter's unit.
    pub max: f64,
    /// Only whole numbers.
    pub integer: bool,
}

impl Domain {
    /// Whether `v` is in the domain (finite, within the range, whole
    /// where it must be).
    pub fn accepts(&self, v: f64) -> bool {
        v.is_finite() && v >= self.min && v <= self.max && (!self.integer || libm::trunc(v) == v)
    }
}

/// The smallest integration step (s).
pub const DT_MIN_S: f64 = 1e-5;

const fn dom(name: &'static str, min: f64, max: f64, integer: bool) -> Domain {
    Domain {
        name,
        min,
        max,
        integer,
    }
}

/// Every parameter's domain, in [`SimParams::entries`]' order.
pub const DOMAINS: [Domain; PARAM_COUNT] = [
    dom("alpha_rad", 0.0, core::f64::consts::FRAC_PI_2, false),
    dom("p1_n", 1e-6, 1e6, false),
    dom("b_nm2", 1e-9, 1e6, false),
    dom("lbar_m", 1e-4, 100.0, false),
    dom("l_star_m", 1e-4, 100.0, false),
    dom("mass_per_length_kg_per_m", 0.0, 1e3, false),
    dom("damping_n_s_per_m", 0.0, 1e6, false),
    dom("friction_static_n", 0.0, 1e6, false),
    dom("friction_kinetic_n", 0.0, 1e6, false),
    dom("b_temp_coeff_per_k", -0.1, 0.1, false),
    dom("t_ref_c", -273.15, 1000.0, false),
    dom("spring_n_per_m", 0.0, 1e6, false),
    dom("spring_rest_m", 0.0, 100.0, false),
    dom("psi0_bits", 8.0, 16.0, true),
    dom("psi0_noise_rad", 0.0, 1.0, false),
    dom("psi0_offset_rad", -10.0, 10.0, false),
    dom("psi0_rate_hz", 0.1, 10_000.0, false),
    dom("psie_bits", 8.0, 16.0, true),
    dom("psie_noise_rad", 0.0, 1.0, false),
    dom("psie_offset_rad", -10.0, 10.0, false),
    dom("psie_rate_hz", 0.1, 10_000.0, false),
    dom("quad_counts_per_m", 1.0, 1e9, false),
    dom(
        "quad_offset_counts",
        -2_147_483_648.0,
        2_147_483_647.0,
        true,
    ),
    dom("quad_incremental", 0.0, 1.0, true),
    dom("quad_index_at_m", -1.0, 100.0, false),
    dom("quad_index_width_counts", 1.0, 64.0, true),
    dom("dt_s", DT_MIN_S, 1e-2, false),
    dom("sample_rate_hz", 1.0, 10_000.0, false),
    dom("p2_start_n", 1e-9, 1e6, false),
    dom("temp_start_c", -273.15, 1000.0, false),
    dom("vibration_hz", 0.0, 500.0, false),
    dom("vibration_a_m", 0.0, 1e-2, false),
    dom("vibration_tip_rad", 0.0, 0.1, false),
];

/// The domain of the parameter `name`; `None` for an unknown name.
pub fn domain(name: &str) -> Option<Domain> {
    DOMAINS.iter().find(|d| d.name == name).copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One domain per parameter, in the same order; every scenario's own
    /// parameters lie in them.
    #[test]
    fn every_parameter_has_a_domain_that_holds_the_scenarios() {
        for n in crate::NAMES {
            let p = crate::scenario(n).unwrap().params;
            for ((name, v), d) in p.entries().iter().zip(DOMAINS) {
                assert_eq!(*name, d.name);
                assert!(d.accepts(*v), "{n}: {name} = {v}");
            }
            assert_eq!(p.check(), Ok(()), "{n}");
        }
    }

    /// The values that hung or slowed the simulator are
    /// refused, and nothing is changed by a refusal.
    #[test]
    fn hostile_values_are_refused() {
        let mut p = SimParams::default();
        for (name, v) in [
            ("dt_s", 1e-12),
            ("sample_rate_hz", 1e9),
            ("dt_s", f64::NAN),
            ("psi0_bits", 12.5),
            ("quad_incremental", 0.5),
            ("b_nm2", 0.0),
            ("temp_start_c", -300.0),
        ] {
            assert_eq!(p.set(name, v), Err(ParamError::Invalid), "{name} = {v}");
        }
        assert_eq!(p, SimParams::default());
        assert_eq!(p.set("nonsense", 1.0), Err(ParamError::Unknown));
        // A step longer than the sample period.
        p.set("dt_s", 1e-2).unwrap();
        assert_eq!(p.check(), Err(ParamError::Invalid));
        p.set("sample_rate_hz", 100.0).unwrap();
        assert_eq!(p.check(), Ok(()));
        p.set("quad_incremental", 1.0).unwrap();
        assert!(p.quad.incremental);
    }
}
