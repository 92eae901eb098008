//! Power-fail-safe storage of one record (configuration and calibration)
//! on any `embedded-storage` NOR flash: two slots, each written in full
//! before it counts.
//!
//! Slot layout (16-byte units, so any WRITE_SIZE up to 16 divides it):
//! `[magic u32][format u16][len u16][seq u32][0xFFFFFFFF]`, the payload
//! padded with 0xFF to 16 bytes, then `[crc32 u32]` padded with 0xFF. The
//! CRC (of header and payload) is written last, in its own unit: a write cut
//! short leaves the slot with no valid CRC. A save always goes to the slot
//! that does not hold the newest valid record, so after a restart either
//! the old or the new record is read back, never a torn one.

use embedded_storage::nor_flash::NorFlash;

const MAGIC: u32 = 0xE1A5_71CA;
const UNIT: usize = 16;
/// Largest payload (bytes).
pub const MAX_PAYLOAD: usize = 384;

/// Storage errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error<E> {
    /// The flash failed.
    Flash(E),
    /// The payload is larger than [`MAX_PAYLOAD`] or than a slot holds.
    TooLarge,
    /// The flash geometry does not fit two slots at the base.
    Geometry,
}

/// A record read back: its length and format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Record {
    /// Payload length (bytes).
    pub len: usize,
    /// The format version it was saved with.
    pub format: u16,
}

/// What a slot holds ([`Store::inspect`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SlotState {
    /// Nothing: erased.
    Erased,
    /// A valid record of this format.
    Record {
        /// Its format version.
        format: u16,
    },
    /// Something that is not a valid record.
    Damaged,
}

/// A valid slot: `(seq, len, format)`.
type Slot = (u32, usize, u16);

/// Two slots of `slot_size` bytes (a multiple of the erase size) from `base`.
#[derive(Debug)]
pub struct Store<F> {
    flash: F,
    base: u32,
    slot_size: u32,
    format: u16,
}

fn padded(n: usize) -> usize {
    n.div_ceil(UNIT) * UNIT
}

impl<F: NorFlash> Store<F> {
    /// A store; `format` is the payload's format version, the one it
    /// saves with ([`Store::load`] reads only it, [`Store::load_record`]
    /// every format).
    pub fn new(flash: F, base: u32, slot_size: u32, format: u16) -> Result<Self, Error<F::Error>> {
        let erase = F::ERASE_SIZE.max(1);
        let ok = (slot_size as usize).is_multiple_of(erase)
            && UNIT.is_multiple_of(F::WRITE_SIZE.max(1))
            && (base as usize).is_multiple_of(erase)
            && (base as usize + 2 * slot_size as usize) <= flash.capacity()
            && slot_size as usize >= 2 * UNIT + padded(MAX_PAYLOAD);
        if !ok {
            return Err(Error::Geometry);
        }
        Ok(Store {
            flash,
            base,
            slot_size,
            format,
        })
    }

    /// Gives the flash back.
    pub fn release(self) -> F {
        self.flash
    }

    fn slot(&self, i: u32) -> u32 {
        self.base + i * self.slot_size
    }

    /// Reads a slot: `(seq, len, format)` of a valid record (of any
    /// format), its payload in `buf`.
    fn read_slot(
        &mut self,
        i: u32,
        buf: &mut [u8; MAX_PAYLOAD],
    ) -> Result<Option<Slot>, Error<F::Error>> {
        let at = self.slot(i);
        let mut h = [0u8; UNIT];
        self.flash.read(at, &mut h).map_err(Error::Flash)?;
        let word = |o: usize| u32::from_le_bytes([h[o], h[o + 1], h[o + 2], h[o + 3]]);
        let format = u16::from_le_bytes([h[4], h[5]]);
        let len = u16::from_le_bytes([h[6], h[7]]) as usize;
        if word(0) != MAGIC || len > MAX_PAYLOAD {
            return Ok(None);
        }
        let p = padded(len);
        self.flash
            .read(at + UNIT as u32, &mut buf[..p.min(MAX_PAYLOAD)])
            .map_err(Error::Flash)?;
        if p > MAX_PAYLOAD {
            return Ok(None);
        }
        let mut c = [0u8; UNIT];
        self.flash
            .read(at + (UNIT + p) as u32, &mut c)
            .map_err(Error::Flash)?;
        let stored = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
        let crc = elastica_proto::Crc32::new()
            .update(&h)
            .update(&buf[..len])
            .finish();
        if crc != stored {
            return Ok(None);
        }
        Ok(Some((word(8), len, format)))
    }

    /// What each slot holds: nothing (erased), a valid record, or a
    /// damaged one (a header without a good CRC: a save cut short, or
    /// flash that does not read back as written).
    pub fn inspect(&mut self) -> Result<[SlotState; 2], Error<F::Error>> {
        let mut out = [SlotState::Erased; 2];
        let mut buf = [0u8; MAX_PAYLOAD];
        for (i, o) in out.iter_mut().enumerate() {
            *o = match self.read_slot(i as u32, &mut buf)? {
                Some((_, _, format)) => SlotState::Record { format },
                None => {
                    let mut h = [0u8; UNIT];
                    self.flash
                        .read(self.slot(i as u32), &mut h)
                        .map_err(Error::Flash)?;
                    if h.iter().all(|&b| b == 0xFF) {
                        SlotState::Erased
                    } else {
                        SlotState::Damaged
                    }
                }
            };
        }
        Ok(out)
    }

    /// The newest valid record of the store's own format: copies its
    /// payload into `out` and returns its length, or `None` when no slot
    /// holds one.
    pub fn load(&mut self, out: &mut [u8]) -> Result<Option<usize>, Error<F::Error>> {
        for age in 0..2 {
            match self.load_record(age, out)? {
                Some(r) if r.format == self.format => return Ok(Some(r.len)),
                Some(_) => continue,
                None => return Ok(None),
            }
        }
        Ok(None)
    }

    /// A valid record of any format, newest first (`age` 0) or the older
    /// one (`age` 1): its payload in `out`, its length and format. A
    /// reader tries the older record when the newer one does not decode,
    /// and reads records of older formats to migrate them.
    pub fn load_record(
        &mut self,
        age: usize,
        out: &mut [u8],
    ) -> Result<Option<Record>, Error<F::Error>> {
        let (mut a, mut b) = ([0u8; MAX_PAYLOAD], [0u8; MAX_PAYLOAD]);
        let ra = self.read_slot(0, &mut a)?;
        let rb = self.read_slot(1, &mut b)?;
        let newer_b = match (ra, rb) {
            (Some(x), Some(y)) => (y.0.wrapping_sub(x.0) as i32) > 0,
            (None, Some(_)) => true,
            _ => false,
        };
        let (first, second) = if newer_b {
            ((rb, &b), (ra, &a))
        } else {
            ((ra, &a), (rb, &b))
        };
        let pick = if age == 0 { first } else { second };
        match pick {
            (Some((_, len, format)), data) if age < 2 => {
                let dst = out.get_mut(..len).ok_or(Error::TooLarge)?;
                dst.copy_from_slice(&data[..len]);
                Ok(Some(Record { len, format }))
            }
            _ => Ok(None),
        }
    }

    /// Saves a new record into the slot not holding the newest one.
    pub fn save(&mut self, payload: &[u8]) -> Result<(), Error<F::Error>> {
        let len = payload.len();
        if len > MAX_PAYLOAD {
            return Err(Error::TooLarge);
        }
        // Only the sequence numbers matter here: one scratch buffer.
        let mut scratch = [0u8; MAX_PAYLOAD];
        let ra = self.read_slot(0, &mut scratch)?;
        let rb = self.read_slot(1, &mut scratch)?;
        // Records of any format count: a save never overwrites the newest
        // record, whatever its format.
        let (target, seq) = match (ra, rb) {
            (Some(x), Some(y)) if (y.0.wrapping_sub(x.0) as i32) > 0 => (0, y.0.wrapping_add(1)),
            (Some(x), _) => (1, x.0.wrapping_add(1)),
            (None, Some(y)) => (0, y.0.wrapping_add(1)),
            (None, None) => (0, 1),
        };
        let at = self.slot(target);
        self.flash
            .erase(at, at + self.slot_size)
            .map_err(Error::Flash)?;
        let mut body = [0xFFu8; UNIT + MAX_PAYLOAD];
        body[..4].copy_from_slice(&MAGIC.to_le_bytes());
        body[4..6].copy_from_slice(&self.format.to_le_bytes());
        body[6..8].copy_from_slice(&(len as u16).to_le_bytes());
        body[8..12].copy_from_slice(&seq.to_le_bytes());
        body[UNIT..UNIT + len].copy_from_slice(payload);
        let crc = elastica_proto::crc32(&body[..UNIT + len]);
        let p = padded(len);
        self.flash
            .write(at, &body[..UNIT + p])
            .map_err(Error::Flash)?;
        let mut c = [0xFFu8; UNIT];
        c[..4].copy_from_slice(&crc.to_le_bytes());
        self.flash
            .write(at + (UNIT + p) as u32, &c)
            .map_err(Error::Flash)
    }
}
