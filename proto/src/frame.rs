//! Frames: `[version][kind][seq lo][seq hi][payload...][crc32 LE]`, COBS
//! encoded and terminated by 0x00. See PROTOCOL.md.

use crate::cobs;
use crate::crc::crc32;
use crate::message::{Message, Writer};

/// Protocol version carried in every frame.
pub const VERSION: u8 = 2;

/// Largest frame before COBS encoding (bytes).
pub const MAX_FRAME: usize = 64;

/// Largest encoded frame including its delimiter (bytes).
pub const MAX_ENCODED: usize = cobs::max_encoded_len(MAX_FRAME) + 1;

/// A message with its sequence number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Sequence number: a request's own, echoed by its reply; the stream
    /// counts its readings.
    pub seq: u16,
    /// The message.
    pub msg: Message,
}

/// Why bytes did not form a frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrameError {
    /// More bytes than any frame before the delimiter.
    TooLong,
    /// Not valid COBS.
    Cobs,
    /// Shorter than header and CRC.
    TooShort,
    /// CRC mismatch.
    Crc,
    /// A protocol version this build does not speak (the frame's CRC is
    /// good, so its header can be answered).
    Version {
        /// The frame's version byte.
        version: u8,
        /// Its kind byte.
        kind: u8,
        /// Its sequence number.
        seq: u16,
    },
    /// A known kind with a malformed payload (CRC good).
    Payload {
        /// The kind byte.
        kind: u8,
        /// The sequence number.
        seq: u16,
    },
}

impl FrameError {
    /// The kind and sequence number of a frame that arrived intact but
    /// could not be read (another version, a malformed payload): a device
    /// answers it with `Error { code: 2 }`; `None` for bytes that were no
    /// frame at all.
    pub fn answerable(&self) -> Option<(u8, u16)> {
        match *self {
            FrameError::Version { kind, seq, .. } | FrameError::Payload { kind, seq } => {
                Some((kind, seq))
            }
            _ => None,
        }
    }
}

/// Why a frame could not be encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BufferTooSmall;

/// Encodes `f` into `out` (COBS plus the 0x00 delimiter); returns the
/// number of bytes written. `out` of [`MAX_ENCODED`] bytes always suffices.
pub fn encode(f: &Frame, out: &mut [u8]) -> Result<usize, BufferTooSmall> {
    let mut raw = [0u8; MAX_FRAME];
    let mut w = Writer::new(&mut raw);
    w.bytes(&[VERSION, f.msg.kind()]);
    w.bytes(&f.seq.to_le_bytes());
    f.msg.write_payload(&mut w);
    let (n, overflow) = (w.pos, w.overflow);
    if overflow {
        return Err(BufferTooSmall);
    }
    let crc = crc32(raw.get(..n).ok_or(BufferTooSmall)?);
    raw.get_mut(n..n + 4)
        .ok_or(BufferTooSmall)?
        .copy_from_slice(&crc.to_le_bytes());
    let m = cobs::encode(raw.get(..n + 4).ok_or(BufferTooSmall)?, out).ok_or(BufferTooSmall)?;
    *out.get_mut(m).ok_or(BufferTooSmall)? = 0;
    Ok(m + 1)
}

/// Parses one COBS-encoded frame (without its delimiter).
pub fn decode(encoded: &[u8]) -> Result<Frame, FrameError> {
    if encoded.len() > MAX_ENCODED {
        return Err(FrameError::TooLong);
    }
    let mut raw = [0u8; MAX_FRAME + 2];
    let n = cobs::decode(encoded, &mut raw).ok_or(FrameError::Cobs)?;
    if n > MAX_FRAME {
        return Err(FrameError::TooLong);
    }
    if n < 8 {
        return Err(FrameError::TooShort);
    }
    let (body, crc) = raw.get(..n).ok_or(FrameError::TooLong)?.split_at(n - 4);
    let crc: [u8; 4] = crc.try_into().map_err(|_| FrameError::TooShort)?;
    if crc32(body) != u32::from_le_bytes(crc) {
        return Err(FrameError::Crc);
    }
    let [version, kind, s0, s1, payload @ ..] = body else {
        return Err(FrameError::TooShort);
    };
    let (kind, seq) = (*kind, u16::from_le_bytes([*s0, *s1]));
    if *version != VERSION {
        return Err(FrameError::Version {
            version: *version,
            kind,
            seq,
        });
    }
    let msg = Message::parse(kind, payload).ok_or(FrameError::Payload { kind, seq })?;
    Ok(Frame { seq, msg })
}
