//! A simulated NOR flash for the firmware tests, and (`session`) a host
//! and a sample feed for the whole application.
#![allow(dead_code)]

pub mod session;

use embedded_storage::nor_flash::{
    ErrorType, NorFlash, NorFlashError, NorFlashErrorKind, ReadNorFlash,
};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PowerLost;

impl NorFlashError for PowerLost {
    fn kind(&self) -> NorFlashErrorKind {
        NorFlashErrorKind::Other
    }
}

/// NOR semantics: erase sets 0xFF per 1 KiB sector, programming only clears
/// bits. `budget` counts byte programs and sector erases; when it runs out
/// the power is gone: a sector being erased is left half erased (garbage)
/// and nothing more is written.
#[derive(Clone)]
pub struct SimFlash {
    pub mem: Vec<u8>,
    pub budget: Option<usize>,
    /// A byte whose bits in the mask will not program (they stay 1): a
    /// worn cell that reads erased but cannot be written.
    pub stuck: Option<(usize, u8)>,
    /// Sector erases done.
    pub erases: usize,
}

pub const SECTOR: usize = 1024;

impl SimFlash {
    pub fn new() -> Self {
        SimFlash {
            mem: vec![0xFF; 8 * SECTOR],
            budget: None,
            stuck: None,
            erases: 0,
        }
    }
    fn spend(&mut self) -> bool {
        match &mut self.budget {
            Some(0) => false,
            Some(n) => {
                *n -= 1;
                true
            }
            None => true,
        }
    }
}

impl ErrorType for SimFlash {
    type Error = PowerLost;
}

impl ReadNorFlash for SimFlash {
    const READ_SIZE: usize = 1;
    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), PowerLost> {
        let o = offset as usize;
        bytes.copy_from_slice(&self.mem[o..o + bytes.len()]);
        Ok(())
    }
    fn capacity(&self) -> usize {
        self.mem.len()
    }
}

impl NorFlash for SimFlash {
    const WRITE_SIZE: usize = 4;
    const ERASE_SIZE: usize = SECTOR;
    fn erase(&mut self, from: u32, to: u32) -> Result<(), PowerLost> {
        for s in (from as usize..to as usize).step_by(SECTOR) {
            if !self.spend() {
                // Half erased: a pattern that is neither old nor new data.
                for (i, b) in self.mem[s..s + SECTOR / 2].iter_mut().enumerate() {
                    *b = (i as u8).wrapping_mul(37) | 0x11;
                }
                return Err(PowerLost);
            }
            self.mem[s..s + SECTOR].fill(0xFF);
            self.erases += 1;
        }
        Ok(())
    }
    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), PowerLost> {
        for (i, &b) in bytes.iter().enumerate() {
            if !self.spend() {
                return Err(PowerLost);
            }
            let at = offset as usize + i;
            self.mem[at] &= b;
            if let Some((s, mask)) = self.stuck
                && s == at
            {
                self.mem[at] |= mask;
            }
        }
        Ok(())
    }
}

/// Writes a record of earlier firmware (the two-slot store of firmware
/// 0.1 to 0.4, `elastica_firmware::legacy::slots`) into the slot at
/// `at`: what that firmware left in the flash.
pub fn write_legacy(flash: &mut SimFlash, at: usize, format: u16, seq: u32, payload: &[u8]) {
    let mut h = [0xFFu8; 16];
    h[..4].copy_from_slice(&elastica_firmware::legacy::slots::MAGIC.to_le_bytes());
    h[4..6].copy_from_slice(&format.to_le_bytes());
    h[6..8].copy_from_slice(&(payload.len() as u16).to_le_bytes());
    h[8..12].copy_from_slice(&seq.to_le_bytes());
    let crc = elastica_proto::Crc32::new()
        .update(&h)
        .update(payload)
        .finish();
    let p = payload.len().div_ceil(16) * 16;
    flash.mem[at..at + 16].copy_from_slice(&h);
    flash.mem[at + 16..at + 16 + payload.len()].copy_from_slice(payload);
    flash.mem[at + 16 + p..at + 20 + p].copy_from_slice(&crc.to_le_bytes());
}

/// The payload of a golden record of earlier firmware
/// (`firmware/tests/golden/NAME.hex`, slot 0).
pub fn golden_payload(name: &str) -> Vec<u8> {
    let path = format!(
        "{}/../firmware/tests/golden/{name}.hex",
        env!("CARGO_MANIFEST_DIR")
    );
    let h = std::fs::read_to_string(&path).unwrap();
    let b: Vec<u8> = (0..h.trim().len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&h[i..i + 2], 16).unwrap())
        .collect();
    let len = u16::from_le_bytes([b[6], b[7]]) as usize;
    b[16..16 + len].to_vec()
}
