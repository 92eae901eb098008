//! AS5048A 14-bit magnetic angle encoder over `SpiDevice` (16-bit frames,
//! MSB first, sent as two bytes).
//!
//! Command frame: bit 15 even parity, bit 14 read (1) / write (0), bits
//! 13-0 address. The answer to a command arrives in the next frame; this
//! driver sends the read and then a NOP, so one call costs two frames.
//! Answer frame: bit 15 even parity, bit 14 error flag, bits 13-0 data.

use embedded_hal::spi::{Operation, SpiDevice};

/// How long chip select stays low after a frame's last clock edge (ns):
/// the datasheet's tH, half a clock period (667 ns at the boards' 750 kHz),
/// with a margin. The bus's own delay between the last edge and CSn is
/// 0.3 to 0.5 us on the F411, short of it without this.
pub const CS_HOLD_NS: u32 = 700;

/// Register addresses.
pub mod reg {
    /// No operation (reads as 0).
    pub const NOP: u16 = 0x0000;
    /// Clear the error flag (reading it returns and clears the error bits).
    pub const CLEAR_ERROR: u16 = 0x0001;
    /// Diagnostics and automatic gain control.
    pub const DIAG_AGC: u16 = 0x3FFD;
    /// Magnitude of the field.
    pub const MAGNITUDE: u16 = 0x3FFE;
    /// The angle, 14 bits.
    pub const ANGLE: u16 = 0x3FFF;
}

/// Driver errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error<E> {
    /// The SPI bus failed.
    Bus(E),
    /// The answer's parity bit was wrong.
    Parity,
    /// The device raised its error flag (framing, command or parity error
    /// on its side); the flag has been cleared.
    Device,
}

/// Diagnostics of the magnet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Diagnostics {
    /// Automatic gain control value (0: strong field, 255: weak).
    pub agc: u8,
    /// Offset compensation finished.
    pub ready: bool,
    /// CORDIC overflow: the angle is invalid.
    pub cordic_overflow: bool,
    /// Magnetic field too strong.
    pub field_high: bool,
    /// Magnetic field too weak.
    pub field_low: bool,
}

impl Diagnostics {
    /// Whether the magnet is where it should be: offset compensation
    /// finished, no CORDIC overflow, the field neither too strong nor too
    /// weak. A missing, weak or misplaced magnet sets no error flag on the
    /// angle reads: only this says so.
    pub fn magnet_ok(&self) -> bool {
        self.ready && !self.cordic_overflow && !self.field_high && !self.field_low
    }
}

/// When to read one encoder's diagnostics, and what they said: read at a
/// fixed rate ([`MagnetWatch::PERIOD_MS`]), and the encoder's samples
/// taken as invalid while its magnet is reported bad (a failed read of the
/// register counts as bad: the encoder is not answering as it should).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MagnetWatch {
    next_ms: Option<u32>,
    ok: Option<bool>,
}

impl MagnetWatch {
    /// How often the diagnostics are read (ms).
    pub const PERIOD_MS: u32 = 100;

    /// Nothing read yet.
    pub const fn new() -> Self {
        MagnetWatch {
            next_ms: None,
            ok: None,
        }
    }

    /// Whether a read is due at `now_ms` (the first call, then every
    /// [`MagnetWatch::PERIOD_MS`]).
    pub fn due(&mut self, now_ms: u32) -> bool {
        match self.next_ms {
            Some(t) if (now_ms.wrapping_sub(t) as i32) < 0 => false,
            _ => {
                self.next_ms = Some(now_ms.wrapping_add(Self::PERIOD_MS));
                true
            }
        }
    }

    /// Takes the outcome of a diagnostics read.
    pub fn update<E>(&mut self, read: Result<Diagnostics, E>) {
        self.ok = Some(read.is_ok_and(|d| d.magnet_ok()));
    }

    /// The magnet's state: `None` before the first read.
    pub fn ok(&self) -> Option<bool> {
        self.ok
    }

    /// An angle sample as the pipeline is to take it: invalid while the
    /// magnet is reported bad.
    pub fn vet(&self, s: crate::pipeline::AngleSample) -> crate::pipeline::AngleSample {
        crate::pipeline::AngleSample {
            valid: s.valid && self.ok != Some(false),
            ..s
        }
    }
}

impl Default for MagnetWatch {
    fn default() -> Self {
        Self::new()
    }
}

/// Adds the even-parity bit 15 to a 15-bit word.
pub const fn with_parity(w: u16) -> u16 {
    let w = w & 0x7FFF;
    if w.count_ones() % 2 == 1 {
        w | 0x8000
    } else {
        w
    }
}

/// A read command for `addr`.
pub const fn read_command(addr: u16) -> u16 {
    with_parity(0x4000 | (addr & 0x3FFF))
}

/// The driver.
#[derive(Debug)]
pub struct As5048a<SPI> {
    spi: SPI,
}

impl<SPI: SpiDevice> As5048a<SPI> {
    /// Takes the device.
    pub fn new(spi: SPI) -> Self {
        As5048a { spi }
    }

    /// Gives the device back.
    pub fn release(self) -> SPI {
        self.spi
    }

    fn frame(&mut self, word: u16) -> Result<u16, Error<SPI::Error>> {
        let mut buf = word.to_be_bytes();
        self.spi
            .transaction(&mut [
                Operation::TransferInPlace(&mut buf),
                // CSn stays low half a clock after the last edge.
                Operation::DelayNs(CS_HOLD_NS),
            ])
            .map_err(Error::Bus)?;
        Ok(u16::from_be_bytes(buf))
    }

    /// Reads a register: the command, then a NOP that brings its answer.
    pub fn read_register(&mut self, addr: u16) -> Result<u16, Error<SPI::Error>> {
        self.frame(read_command(addr))?;
        let answer = self.frame(reg::NOP)?;
        if answer.count_ones() % 2 == 1 {
            return Err(Error::Parity);
        }
        if answer & 0x4000 != 0 {
            // Read the error register, which clears the flag, and report.
            self.frame(read_command(reg::CLEAR_ERROR))?;
            self.frame(reg::NOP)?;
            return Err(Error::Device);
        }
        Ok(answer & 0x3FFF)
    }

    /// The angle code, 0..16383 for one turn.
    pub fn angle(&mut self) -> Result<u16, Error<SPI::Error>> {
        self.read_register(reg::ANGLE)
    }

    /// Diagnostics and AGC.
    pub fn diagnostics(&mut self) -> Result<Diagnostics, Error<SPI::Error>> {
        let d = self.read_register(reg::DIAG_AGC)?;
        Ok(Diagnostics {
            agc: (d & 0xFF) as u8,
            ready: d & 0x0100 != 0,
            cordic_overflow: d & 0x0200 != 0,
            // Datasheet: "Comp Low" (bit 10) flags a strong field,
            // "Comp High" (bit 11) a weak one.
            field_high: d & 0x0400 != 0,
            field_low: d & 0x0800 != 0,
        })
    }
}
