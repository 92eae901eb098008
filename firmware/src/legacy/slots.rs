//! The two-slot store of firmware 0.1 to 0.3, read only: two slots of one
//! sector each; a slot is `[magic u32][format u16][len u16][seq u32]
//! [0xFFFFFFFF]`, the payload padded with 0xFF to 16 bytes, then
//! `[crc32 u32]` (of header and payload) padded to 16 bytes. The slot of
//! the larger sequence number (wrapping) holds the newer record.

use embedded_storage::nor_flash::ReadNorFlash;

/// The magic word of a slot.
pub const MAGIC: u32 = 0xE1A5_71CA;
const UNIT: usize = 16;
/// Largest payload those firmwares wrote (bytes).
pub const MAX_PAYLOAD: usize = 384;

/// A valid record of a slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Record {
    /// The slot (0 or 1) it is in.
    pub slot: u32,
    /// Its sequence number.
    pub seq: u32,
    /// Its format.
    pub format: u16,
    /// Its payload length (bytes).
    pub len: usize,
}

/// Reads slot `i` (of `slot_size` bytes from `base`): its record, payload
/// in `buf`, or `None` when it holds no valid one.
pub fn read<F: ReadNorFlash>(
    flash: &mut F,
    base: u32,
    slot_size: u32,
    i: u32,
    buf: &mut [u8; MAX_PAYLOAD],
) -> Result<Option<Record>, F::Error> {
    let at = base + i * slot_size;
    let mut h = [0u8; UNIT];
    flash.read(at, &mut h)?;
    let word = |o: usize| u32::from_le_bytes([h[o], h[o + 1], h[o + 2], h[o + 3]]);
    let format = u16::from_le_bytes([h[4], h[5]]);
    let len = u16::from_le_bytes([h[6], h[7]]) as usize;
    let p = len.div_ceil(UNIT) * UNIT;
    if word(0) != MAGIC || p > MAX_PAYLOAD || (UNIT + p + UNIT) as u32 > slot_size {
        return Ok(None);
    }
    flash.read(at + UNIT as u32, &mut buf[..p])?;
    let mut c = [0u8; UNIT];
    flash.read(at + (UNIT + p) as u32, &mut c)?;
    let stored = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    let crc = elastica_proto::Crc32::new()
        .update(&h)
        .update(&buf[..len])
        .finish();
    Ok((crc == stored).then_some(Record {
        slot: i,
        seq: word(8),
        format,
        len,
    }))
}

/// Whether slot `a`'s record is newer than `b`'s (sequence numbers wrap).
pub fn newer(a: &Record, b: &Record) -> bool {
    (a.seq.wrapping_sub(b.seq) as i32) > 0
}
