//! NOR flash in RAM: erase sets bytes to 0xFF, a write can only clear bits.
//! For boards without a flash the application may use (the emulated one),
//! and as the memory behind the desktop's file-backed flash.

use embedded_storage::nor_flash::{
    ErrorType, NorFlash, NorFlashError, NorFlashErrorKind, ReadNorFlash,
};

/// An access outside the memory, or not aligned to a sector for erase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutOfBounds;

impl NorFlashError for OutOfBounds {
    fn kind(&self) -> NorFlashErrorKind {
        NorFlashErrorKind::OutOfBounds
    }
}

/// `SIZE` bytes of NOR flash in sectors of `SECTOR` bytes.
#[derive(Debug, Clone)]
pub struct RamFlash<const SIZE: usize, const SECTOR: usize> {
    mem: [u8; SIZE],
}

impl<const SIZE: usize, const SECTOR: usize> RamFlash<SIZE, SECTOR> {
    /// Erased memory.
    pub const fn new() -> Self {
        RamFlash { mem: [0xFF; SIZE] }
    }

    /// Memory with this content (e.g. read back from a file).
    pub const fn from_bytes(mem: [u8; SIZE]) -> Self {
        RamFlash { mem }
    }

    /// The content.
    pub fn bytes(&self) -> &[u8; SIZE] {
        &self.mem
    }
}

impl<const SIZE: usize, const SECTOR: usize> Default for RamFlash<SIZE, SECTOR> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const SIZE: usize, const SECTOR: usize> ErrorType for RamFlash<SIZE, SECTOR> {
    type Error = OutOfBounds;
}

impl<const SIZE: usize, const SECTOR: usize> ReadNorFlash for RamFlash<SIZE, SECTOR> {
    const READ_SIZE: usize = 1;
    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), OutOfBounds> {
        let o = offset as usize;
        let src = self.mem.get(o..o + bytes.len()).ok_or(OutOfBounds)?;
        bytes.copy_from_slice(src);
        Ok(())
    }
    fn capacity(&self) -> usize {
        SIZE
    }
}

impl<const SIZE: usize, const SECTOR: usize> NorFlash for RamFlash<SIZE, SECTOR> {
    const WRITE_SIZE: usize = 4;
    const ERASE_SIZE: usize = SECTOR;
    fn erase(&mut self, from: u32, to: u32) -> Result<(), OutOfBounds> {
        let (f, t) = (from as usize, to as usize);
        if f % SECTOR != 0 || t % SECTOR != 0 {
            return Err(OutOfBounds);
        }
        self.mem.get_mut(f..t).ok_or(OutOfBounds)?.fill(0xFF);
        Ok(())
    }
    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), OutOfBounds> {
        let o = offset as usize;
        let dst = self.mem.get_mut(o..o + bytes.len()).ok_or(OutOfBounds)?;
        for (d, s) in dst.iter_mut().zip(bytes) {
            *d &= s;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nor_semantics() {
        let mut f = RamFlash::<64, 16>::new();
        f.write(4, &[0x0F, 0xF0, 0xFF, 0x00]).unwrap();
        f.write(4, &[0xF3, 0xFF, 0xFF, 0xFF]).unwrap();
        let mut b = [0u8; 4];
        f.read(4, &mut b).unwrap();
        assert_eq!(b, [0x03, 0xF0, 0xFF, 0x00], "writes only clear bits");
        assert_eq!(f.erase(0, 8), Err(OutOfBounds));
        f.erase(0, 16).unwrap();
        f.read(4, &mut b).unwrap();
        assert_eq!(b, [0xFF; 4]);
        assert_eq!(f.read(62, &mut b), Err(OutOfBounds));
        assert_eq!(f.write(64, &[0; 4]), Err(OutOfBounds));
    }
}
