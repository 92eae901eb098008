//! The pipeline's commands on the weight: zero and tare, each taken on
//! the latest gross weight by the rules of [`ZeroTare`].

use super::{CommandError, Pipeline};
use crate::pipeline::zero::{BadTare, OutOfZeroRange, ZeroTare};
use core::borrow::BorrowMut;
use elastica_core::invert::FrictionInverter;

impl From<BadTare> for CommandError {
    fn from(_: BadTare) -> Self {
        CommandError::BadTare
    }
}

impl From<OutOfZeroRange> for CommandError {
    fn from(e: OutOfZeroRange) -> Self {
        CommandError::OutOfZeroRange { above: e.above }
    }
}

impl<T: BorrowMut<FrictionInverter>> Pipeline<T> {
    /// Sets zero at the present gross weight (needs a stable reading),
    /// within the zero-setting range of the adjusted zero
    /// ([`CommandError::OutOfZeroRange`] beyond it).
    pub fn zero(&mut self) -> Result<(), CommandError> {
        let g = self.stable_gross()?;
        let max = self.st.cfg.capacity_n;
        self.with_zero(|z| Ok(z.zero_at(g, max)?))
    }

    /// Tares the present load (needs a stable reading); a negative net
    /// weight (below half an interval under zero) is refused
    /// ([`CommandError::BadTare`]: zero instead), as a preset tare is.
    pub fn tare(&mut self) -> Result<(), CommandError> {
        let g = self.stable_gross()?;
        self.take_tare(g)
    }

    /// Sets zero at the present gross weight, stable or not (MT-SICS
    /// `ZI`); whether the weight was stable.
    pub fn zero_now(&mut self) -> Result<bool, CommandError> {
        let stable = self.is_stable();
        let g = self.st.last_gross.ok_or(CommandError::NoWeight)?;
        let max = self.st.cfg.capacity_n;
        self.with_zero(|z| Ok(z.zero_at(g, max)?))?;
        Ok(stable)
    }

    /// Tares the present load, stable or not (MT-SICS `TI`); whether the
    /// weight was stable. A negative net weight is refused as by
    /// [`Pipeline::tare`].
    pub fn tare_now(&mut self) -> Result<bool, CommandError> {
        let stable = self.is_stable();
        let g = self.st.last_gross.ok_or(CommandError::NoWeight)?;
        self.take_tare(g)?;
        Ok(stable)
    }

    /// Presets a known tare (N), from 0 to the capacity (MT-SICS `TA`).
    pub fn preset_tare(&mut self, tare_n: f64) -> Result<(), CommandError> {
        let max = self.st.cfg.capacity_n;
        self.with_zero(|z| Ok(z.preset(tare_n, max)?))
    }

    /// The net weight of the latest sample with the zero and tare in force
    /// now (N): a reading right after a tare is net of it. `None` when the
    /// latest sample gave no weight.
    pub fn net_now(&self) -> Option<f64> {
        self.st.last_gross.map(|g| self.st.zt.net(g))
    }

    /// What became of the initial zero at power-up.
    pub fn initial_zero(&self) -> super::InitialZero {
        self.initial
    }

    /// Whether the pipeline set a zero by itself (the initial zero) that
    /// the application is to store; once per zero.
    pub fn take_zero_to_store(&mut self) -> bool {
        core::mem::take(&mut self.zero_to_store)
    }

    /// The gross weight of the latest sample (N); `None` when it gave none.
    pub fn gross_now(&self) -> Option<f64> {
        self.st.last_gross
    }

    /// The zero and tare in force (zero tracking included).
    pub fn zero_tare(&self) -> ZeroTare {
        self.st.zt
    }

    /// Puts back a zero and tare saved earlier (a non-finite value is
    /// ignored, leaving the scale unzeroed).
    pub fn restore_zero_tare(&mut self, z: ZeroTare) {
        if z.is_finite() {
            self.st.zt = z;
            self.st.restart_stability();
        }
    }

    /// Removes the tare.
    pub fn clear_tare(&mut self) {
        let _ = self.with_zero(|z| {
            z.clear_tare();
            Ok(())
        });
    }

    /// Whether the weight is stable now (a zero or tare restarts the
    /// window, so this can differ from the last measurement's status).
    pub fn is_stable(&self) -> bool {
        self.stable_gross().is_ok()
    }

    fn stable_gross(&self) -> Result<f64, CommandError> {
        match self.st.last_gross {
            Some(g) if self.st.last_stable => Ok(g),
            _ => Err(CommandError::NotStable),
        }
    }

    /// Tares the gross weight `g` (N) by [`ZeroTare::tare_at`].
    fn take_tare(&mut self, g: f64) -> Result<(), CommandError> {
        let (e, max) = (self.st.cfg.scale_interval_n, self.st.cfg.capacity_n);
        self.with_zero(|z| Ok(z.tare_at(g, e, max)?))
    }

    /// Changes the zero and tare; a change that took restarts stability.
    fn with_zero(
        &mut self,
        f: impl FnOnce(&mut ZeroTare) -> Result<(), CommandError>,
    ) -> Result<(), CommandError> {
        f(&mut self.st.zt)?;
        self.st.restart_stability();
        Ok(())
    }
}
