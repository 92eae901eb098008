//! Power-fail-safe storage of the configuration, calibration, zero and
//! tare on any `embedded-storage` NOR flash: an append-only log of
//! (key, value) items in two sectors, as sequential-storage keeps one.
//!
//! * A change appends its items and then a commit unit ([`mod@unit`]): the
//!   batch counts only once its commit is written, so a cut leaves the
//!   state before it or after it, never a mix (a `config push` of several
//!   keys is one batch).
//! * The erase comes only when the sector fills (or holds a bad unit):
//!   the whole state is written as the first batch of the other sector,
//!   under a larger sequence number, and only that sector is erased. Until
//!   that first batch is committed the old sector is the one read.
//! * A start reads the newer sector whose first batch is committed and
//!   replays its batches; the latest value of every item, known to this
//!   firmware or not, is kept ([`Items`]).
//! * A start also reads the active sector's tail, which must be erased: a
//!   unit there that is not (a flipped bit, a write of another program)
//!   would spoil the next save written over it, so the next save writes a
//!   whole state into the other sector instead. Every unit written is read
//!   back before the save counts; one that does not read back as written
//!   sends the save to the other sector too.
//! * A flash with no log holds, perhaps, a record of earlier firmware
//!   (`crate::legacy`, [`Store::legacy_record`]): it is read and adopted,
//!   and the first save writes the log into the slot that did not hold it.

mod items;
pub mod unit;

pub use items::{Full, Items, MAX_ITEMS};
pub use unit::UNIT;

use crate::legacy::slots;
use embedded_storage::nor_flash::NorFlash;
use unit::Unit;

/// Storage errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error<E> {
    /// The flash failed.
    Flash(E),
    /// More distinct items than the store keeps ([`MAX_ITEMS`]).
    Full,
    /// The flash geometry does not fit two sectors at the base.
    Geometry,
    /// A unit did not read back as it was written, in either sector: the
    /// flash is failing.
    Verify,
}

/// What a sector holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Scan {
    /// Its sequence number, when its header is valid.
    seq: Option<u32>,
    /// Its first batch is committed (it holds a whole state).
    whole: bool,
    /// The first unit never written (units from the sector's start).
    end: u32,
    /// A bad unit, or a commit that does not close a batch of good values.
    bad: bool,
    /// Nothing in it was ever written.
    erased: bool,
}

/// The log: two sectors of `sector_size` bytes (a multiple of the erase
/// size) from `base`.
#[derive(Debug, Clone)]
pub struct Store<F> {
    flash: F,
    base: u32,
    sector_size: u32,
    items: Items,
    /// The sector the state was read from and changes append to, with its
    /// sequence number and first free unit; `None` when there is no log.
    active: Option<(u32, u32, u32)>,
    /// The sector a compaction writes (the one not read from).
    spare: u32,
    /// The spare sector reads erased throughout: a compaction writes it
    /// without erasing it first (on an STM32F411 a 128 KiB erase stalls
    /// the CPU for 1 to 2 s, so that a fresh store's first save does not).
    spare_erased: bool,
    /// Without a log: the sector beside the spare read erased at the load
    /// (a fresh store's first save then reads it no more: reading a blank
    /// 128 KiB sector through is 1.8 M instructions on the F411).
    beside_erased: bool,
    /// The next save writes a whole state into the spare sector (a bad
    /// unit, or a state adopted from elsewhere).
    compact: bool,
    damaged: bool,
    /// The log has been read ([`Store::reload`]): a commit reads it first
    /// otherwise, so that it never erases a sector it has not seen.
    loaded: bool,
}

impl<F: NorFlash> Store<F> {
    /// A store over the flash, not read yet ([`Store::reload`] reads the
    /// log's state; without a log [`Store::legacy_record`] may find a
    /// record of earlier firmware).
    pub fn new(flash: F, base: u32, sector_size: u32) -> Result<Self, Error<F::Error>> {
        let erase = F::ERASE_SIZE.max(1);
        let ok = (sector_size as usize).is_multiple_of(erase)
            && UNIT.is_multiple_of(F::WRITE_SIZE.max(1))
            && (base as usize).is_multiple_of(erase)
            && (base as usize + 2 * sector_size as usize) <= flash.capacity()
            && sector_size as usize >= (MAX_ITEMS + 2) * UNIT;
        if !ok {
            return Err(Error::Geometry);
        }
        Ok(Store {
            flash,
            base,
            sector_size,
            items: Items::new(),
            active: None,
            spare: 0,
            spare_erased: false,
            beside_erased: false,
            compact: true,
            damaged: false,
            loaded: false,
        })
    }

    /// Reads the log again (as at a start).
    pub fn reload(&mut self) -> Result<(), Error<F::Error>> {
        let a = self.scan(0, None)?;
        let b = self.scan(1, None)?;
        let newer_b = match (a.whole, b.whole, a.seq, b.seq) {
            (true, true, Some(x), Some(y)) => (y.wrapping_sub(x) as i32) > 0,
            (false, true, ..) => true,
            _ => false,
        };
        let (i, s, other) = if newer_b { (1, b, a) } else { (0, a, b) };
        self.items = Items::new();
        self.damaged = false;
        self.loaded = true;
        self.beside_erased = false;
        if s.whole {
            let mut items = Items::new();
            let s = self.scan(i, Some(&mut items))?;
            self.items = items;
            self.active = s.seq.map(|q| (i, q, s.end));
            self.spare = 1 - i;
            self.spare_erased = other.erased;
            // A bad unit here, a tail that is not erased where the next
            // save would write, or a sector beside it that is neither
            // erased nor an older whole state (a compaction cut short, or
            // garbage): damaged until the next save rewrites it.
            let other_ok = other.erased || other.whole || self.legacy_at(1 - i)?;
            let tail_ok = self.erased_from(i, s.end)?;
            self.damaged = s.bad || !other_ok || !tail_ok;
            self.compact = self.damaged;
        } else {
            self.active = None;
            self.spare = 0;
            self.spare_erased = a.erased;
            self.beside_erased = b.erased;
            self.compact = true;
            self.damaged = !(a.erased || self.legacy_at(0)?) || !(b.erased || self.legacy_at(1)?);
        }
        Ok(())
    }

    /// The state: the latest committed value of every item.
    pub fn items(&self) -> &Items {
        &self.items
    }

    /// Whether the flash holds a bad unit or sector (a save cut short, or
    /// flash that does not read back as written): the state read is the
    /// last whole one. Cleared by the next save, which rewrites it.
    pub fn damaged(&self) -> bool {
        self.damaged
    }

    /// Whether a log was found (else the state is empty, or adopted).
    pub fn has_log(&self) -> bool {
        self.active.is_some()
    }

    /// A record of earlier firmware (`crate::legacy::slots`) when there is
    /// no log: newest first (`age` 0) or the older one (`age` 1), its
    /// payload in `buf`.
    pub fn legacy_record(
        &mut self,
        age: usize,
        buf: &mut [u8; slots::MAX_PAYLOAD],
    ) -> Result<Option<slots::Record>, Error<F::Error>> {
        if self.active.is_some() {
            return Ok(None);
        }
        let mut scratch = [0u8; slots::MAX_PAYLOAD];
        let (base, size) = (self.base, self.sector_size);
        let a = slots::read(&mut self.flash, base, size, 0, &mut scratch).map_err(Error::Flash)?;
        let b = slots::read(&mut self.flash, base, size, 1, &mut scratch).map_err(Error::Flash)?;
        let (first, second) = match (a, b) {
            (Some(x), Some(y)) if slots::newer(&y, &x) => (Some(y), Some(x)),
            (Some(x), y) => (Some(x), y),
            (None, y) => (y, None),
        };
        let pick = if age == 0 { first } else { second };
        match pick {
            Some(r) if age < 2 => {
                slots::read(&mut self.flash, base, size, r.slot, buf).map_err(Error::Flash)
            }
            _ => Ok(None),
        }
    }

    /// Takes `items` as the state (a record of earlier firmware read from
    /// slot `slot`), without writing: the first save writes the whole
    /// state into the other slot, leaving this one as it is until then.
    pub fn adopt(&mut self, items: Items, slot: u32) {
        self.items = items;
        self.spare = 1 - slot.min(1);
        self.spare_erased = false;
        self.beside_erased = false;
        self.compact = true;
    }

    /// Commits `changes` (item, value) as one batch: after a cut at any
    /// point the state read back is the one before or the one after. An
    /// item already holding its value is not written again; nothing to
    /// write writes nothing (unless the store must be rewritten).
    pub fn commit(&mut self, changes: &[(u8, f64)]) -> Result<(), Error<F::Error>> {
        if !self.loaded {
            self.reload()?;
        }
        let mut next = self.items.clone();
        for &(id, v) in changes {
            next.set(id, v).map_err(|_| Error::Full)?;
        }
        // Each changed item once, at its final value, in id order.
        let n = next.changed_from(&self.items).count();
        let units = self.sector_size / UNIT as u32;
        match self.active {
            Some((i, seq, end)) if !self.compact && end as usize + n < units as usize => {
                if n == 0 {
                    return Ok(());
                }
                match self.append(i, end, &next, n) {
                    Ok(at) => self.active = Some((i, seq, at)),
                    // A unit that did not read back: the whole state to
                    // the other sector (the batch left open here is not
                    // read, and the newer sector wins).
                    Err(Error::Verify) => self.compact_into(&next)?,
                    Err(e) => return Err(e),
                }
            }
            _ => self.compact_into(&next)?,
        }
        self.items = next;
        Ok(())
    }

    /// Appends the items of `next` that differ from the state (`n` of
    /// them) and their commit to sector `i` from unit `end`; the first
    /// unit after it.
    fn append(&mut self, i: u32, end: u32, next: &Items, n: usize) -> Result<u32, Error<F::Error>> {
        let (mut at, mut cursor) = (end, 0);
        for (id, v) in (0..next.len()).filter_map(|j| next.entry(j)) {
            if !self.items.holds_from(&mut cursor, id, v) {
                self.write_unit(i, at, Unit::Value(id, v))?;
                at += 1;
            }
        }
        self.write_unit(i, at, Unit::Commit(n as u16))?;
        Ok(at + 1)
    }

    /// Whether sector `i` reads erased from unit `from` to its end.
    fn erased_from(&mut self, i: u32, from: u32) -> Result<bool, Error<F::Error>> {
        for u in from..self.sector_size / UNIT as u32 {
            if self.read_unit(i, u)? != Unit::Erased {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// Erases the spare sector now if it is not erased and the log's
    /// state stands whole in the other one (nothing is lost), so that the
    /// next compaction only programs: what a board does at start, where a
    /// 1 to 2 s erase stall harms nothing. Whether it erased.
    pub fn erase_spare(&mut self) -> Result<bool, Error<F::Error>> {
        if !self.loaded || self.active.is_none() || self.spare_erased || self.compact {
            return Ok(false);
        }
        let at = self.base + self.spare * self.sector_size;
        self.flash
            .erase(at, at + self.sector_size)
            .map_err(Error::Flash)?;
        self.spare_erased = true;
        Ok(true)
    }

    /// Gives the flash back.
    pub fn release(self) -> F {
        self.flash
    }

    /// Writes `state` whole as the first batch of the spare sector, which
    /// becomes the active one.
    fn compact_into(&mut self, state: &Items) -> Result<(), Error<F::Error>> {
        let i = self.spare;
        let seq = self.active.map_or(1, |(_, s, _)| s.wrapping_add(1));
        // Without a log, the sector beside may be known blank already.
        let beside_erased =
            self.active.is_none() && core::mem::take(&mut self.beside_erased) && i == 0;
        let at = self.base + i * self.sector_size;
        let erased = core::mem::take(&mut self.spare_erased);
        if !erased {
            self.flash
                .erase(at, at + self.sector_size)
                .map_err(Error::Flash)?;
        }
        let end = match self.write_state(i, seq, state) {
            // A sector read erased at the start that no longer is: erased
            // now, and written again.
            Err(Error::Verify) if erased => {
                self.flash
                    .erase(at, at + self.sector_size)
                    .map_err(Error::Flash)?;
                self.write_state(i, seq, state)?
            }
            r => r?,
        };
        self.active = Some((i, seq, end));
        self.spare = 1 - i;
        self.compact = false;
        // The state stands whole here: a sector beside it that is garbage
        // (neither erased, nor a log, nor a record of earlier firmware) is
        // erased, so that the damage it was ends with this save.
        let other = 1 - i;
        let o = if beside_erased {
            Scan {
                seq: None,
                whole: false,
                end: 0,
                bad: false,
                erased: true,
            }
        } else {
            self.scan(other, None)?
        };
        self.spare_erased = o.erased;
        if !(o.erased || o.whole || self.legacy_at(other)?) {
            let at = self.base + other * self.sector_size;
            self.flash
                .erase(at, at + self.sector_size)
                .map_err(Error::Flash)?;
            self.spare_erased = true;
        }
        self.damaged = false;
        Ok(())
    }

    /// Writes the header `seq` and `state` as one batch into erased
    /// sector `i`; the first unit after it.
    fn write_state(&mut self, i: u32, seq: u32, state: &Items) -> Result<u32, Error<F::Error>> {
        self.write_unit(i, 0, Unit::Header(seq))?;
        let mut u = 1;
        for (id, v) in state.iter() {
            self.write_unit(i, u, Unit::Value(id, v))?;
            u += 1;
        }
        self.write_unit(i, u, Unit::Commit(state.len() as u16))?;
        Ok(u + 1)
    }

    fn unit_at(&self, sector: u32, u: u32) -> u32 {
        self.base + sector * self.sector_size + u * UNIT as u32
    }

    fn read_unit(&mut self, sector: u32, u: u32) -> Result<Unit, Error<F::Error>> {
        let mut b = [0u8; UNIT];
        self.flash
            .read(self.unit_at(sector, u), &mut b)
            .map_err(Error::Flash)?;
        Ok(Unit::decode(&b))
    }

    /// Writes `unit` and reads it back: [`Error::Verify`] when it does
    /// not read as written.
    fn write_unit(&mut self, sector: u32, u: u32, unit: Unit) -> Result<(), Error<F::Error>> {
        let at = self.unit_at(sector, u);
        let bytes = unit.encode();
        self.flash.write(at, &bytes).map_err(Error::Flash)?;
        let mut back = [0u8; UNIT];
        self.flash.read(at, &mut back).map_err(Error::Flash)?;
        if back == bytes {
            Ok(())
        } else {
            Err(Error::Verify)
        }
    }

    /// Reads sector `i`; with `apply`, replays its committed batches into
    /// it.
    fn scan(&mut self, i: u32, mut apply: Option<&mut Items>) -> Result<Scan, Error<F::Error>> {
        let units = self.sector_size / UNIT as u32;
        let mut s = Scan {
            seq: None,
            whole: false,
            end: units,
            bad: false,
            erased: false,
        };
        match self.read_unit(i, 0)? {
            Unit::Header(q) => s.seq = Some(q),
            Unit::Erased => {
                s.end = 0;
                s.erased = true;
                for u in 1..units {
                    if self.read_unit(i, u)? != Unit::Erased {
                        s.erased = false;
                        break;
                    }
                }
                return Ok(s);
            }
            _ => return Ok(s),
        }
        let mut start = 1;
        for u in 1..units {
            match self.read_unit(i, u)? {
                Unit::Erased => {
                    s.end = u;
                    break;
                }
                Unit::Value(..) => {}
                Unit::Commit(n) => {
                    let ok = u - start == n as u32 && self.batch_ok(i, start, u)?;
                    if ok {
                        if let Some(items) = apply.as_deref_mut() {
                            for b in start..u {
                                if let Unit::Value(id, v) = self.read_unit(i, b)? {
                                    items.set(id, v).map_err(|_| Error::Full)?;
                                }
                            }
                        }
                        s.whole |= start == 1;
                    } else {
                        s.bad = true;
                    }
                    start = u + 1;
                }
                Unit::Header(_) | Unit::Bad => {
                    s.bad = true;
                    start = u + 1;
                }
            }
        }
        // A batch left open at the end (a save cut short): not applied,
        // and a sign that the sector is to be rewritten.
        s.bad |= start < s.end;
        // The first batch must be the sector's whole state.
        if !s.whole {
            s.bad = true;
        }
        Ok(s)
    }

    /// Whether sector `i` holds a valid record of earlier firmware (not
    /// damage: the state adopted from it, or one left beside the log).
    fn legacy_at(&mut self, i: u32) -> Result<bool, Error<F::Error>> {
        let mut scratch = [0u8; slots::MAX_PAYLOAD];
        let (base, size) = (self.base, self.sector_size);
        slots::read(&mut self.flash, base, size, i, &mut scratch)
            .map(|r| r.is_some())
            .map_err(Error::Flash)
    }

    fn batch_ok(&mut self, i: u32, from: u32, to: u32) -> Result<bool, Error<F::Error>> {
        for u in from..to {
            if !matches!(self.read_unit(i, u)?, Unit::Value(..)) {
                return Ok(false);
            }
        }
        Ok(true)
    }
}
