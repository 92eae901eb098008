//! Typed errors of the scale model. No function of this crate panics or
//! returns NaN as a weight: every failure is one of these.

/// A named input quantity, used to say which input was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Sleeve inclination alpha (rad), in [0, pi/2].
    Alpha,
    /// Counterweight P1 (N), > 0.
    P1,
    /// Weight P2 (N), > 0.
    P2,
    /// Bending stiffness B (N m^2), > 0.
    B,
    /// Free length lbar (m), > 0.
    Lbar,
    /// Sleeve length l* (m), > 0.
    LStar,
    /// Left-tip angle psi0 (rad).
    Psi0,
    /// Right-tip angle psie (rad).
    Psie,
    /// Sliding length a_eq (m).
    AEq,
    /// A standard deviation (rad or m), > 0.
    Sigma,
    /// A sensitivity threshold (m/N), > 0.
    Sensitivity,
    /// An output buffer (its length).
    Buffer,
    /// The sleeve's friction (N), >= 0.
    Friction,
    /// A centring spring's stiffness (N/m), > 0.
    Spring,
}

impl Quantity {
    /// The name used in messages, with its unit.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Alpha => "alpha (rad)",
            Quantity::P1 => "P1 (N)",
            Quantity::P2 => "P2 (N)",
            Quantity::B => "B (N m^2)",
            Quantity::Lbar => "lbar (m)",
            Quantity::LStar => "l* (m)",
            Quantity::Psi0 => "psi0 (rad)",
            Quantity::Psie => "psie (rad)",
            Quantity::AEq => "a_eq (m)",
            Quantity::Sigma => "sigma",
            Quantity::Sensitivity => "sensitivity (m/N)",
            Quantity::Buffer => "output buffer length",
            Quantity::Friction => "sleeve friction (N)",
            Quantity::Spring => "centring-spring stiffness (N/m)",
        }
    }
}

/// What is wrong with a rejected input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Problem {
    /// NaN or infinite.
    NotFinite,
    /// Zero or negative where a positive value is required.
    NotPositive,
    /// Outside its physical range (see the quantity's documentation).
    OutOfRange,
}

/// Every way a computation of this crate can fail.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error {
    /// An input was rejected before any computation.
    Invalid {
        /// Which input.
        quantity: Quantity,
        /// Why.
        problem: Problem,
    },
    /// No equilibrium exists: the weight is below the minimum measurable
    /// weight of this scale (the rod slides out of the sleeve toward the
    /// right arm; the left arm would need a negative length).
    BelowRange,
    /// The readings correspond to no finite weight (the right arm has zero
    /// length, or the right tip is horizontal in the angles mode).
    OverRange,
    /// The quantity is not determined by these readings (e.g. B from a
    /// straight left arm at alpha = 0).
    Indeterminate,
    /// No reading was given to an estimator that needs at least one.
    NoReadings,
    /// An iteration failed to converge (not expected for valid input;
    /// reported rather than hidden).
    NoConvergence,
    /// The readings lie on an unstable equilibrium of a spring-held rod
    /// (dF/da above the spring's stiffness): the rod cannot rest there.
    Unstable,
}

impl Error {
    /// Shorthand for [`Error::Invalid`].
    pub const fn invalid(quantity: Quantity, problem: Problem) -> Self {
        Error::Invalid { quantity, problem }
    }

    /// A stable machine-readable name of the error kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Error::Invalid { .. } => "invalid_input",
            Error::BelowRange => "below_range",
            Error::OverRange => "over_range",
            Error::Indeterminate => "indeterminate",
            Error::NoReadings => "no_readings",
            Error::NoConvergence => "no_convergence",
            Error::Unstable => "unstable",
        }
    }
}

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Error::Invalid { quantity, problem } => {
                let why = match problem {
                    Problem::NotFinite => "is not a finite number",
                    Problem::NotPositive => "must be positive",
                    Problem::OutOfRange => "is outside its physical range",
                };
                write!(f, "{} {}", quantity.name(), why)
            }
            Error::BelowRange => f.write_str(
                "no equilibrium: the weight is below the minimum measurable weight (the rod slides out)",
            ),
            Error::OverRange => f.write_str("the readings correspond to no finite weight (over range)"),
            Error::Indeterminate => f.write_str("the quantity is not determined by these readings"),
            Error::NoReadings => f.write_str("no reading was given"),
            Error::NoConvergence => f.write_str("the iteration did not converge"),
            Error::Unstable => f.write_str(
                "the readings lie on an unstable equilibrium of the spring-held rod (dF/da above the spring's stiffness): it cannot rest there",
            ),
        }
    }
}

/// Result with this crate's [`Error`].
pub type Result<T> = core::result::Result<T, Error>;

/// Checks that `v` is finite and positive.
pub(crate) fn positive(v: f64, q: Quantity) -> Result<f64> {
    if !v.is_finite() {
        Err(Error::invalid(q, Problem::NotFinite))
    } else if v <= 0.0 {
        Err(Error::invalid(q, Problem::NotPositive))
    } else {
        Ok(v)
    }
}

/// Checks that `v` is finite and in `[lo, hi]`.
pub(crate) fn within(v: f64, lo: f64, hi: f64, q: Quantity) -> Result<f64> {
    if !v.is_finite() {
        Err(Error::invalid(q, Problem::NotFinite))
    } else if v < lo || v > hi {
        Err(Error::invalid(q, Problem::OutOfRange))
    } else {
        Ok(v)
    }
}

/// A computed weight (N) or stiffness: finite, or over range.
pub(crate) fn finite(v: f64) -> Result<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(Error::OverRange)
    }
}
