//! A NOR flash in memory, optionally kept in a file so that a virtual
//! device's configuration survives a restart.

use embedded_storage::nor_flash::{
    ErrorType, NorFlash, NorFlashError, NorFlashErrorKind, ReadNorFlash,
};
use std::path::PathBuf;

/// Size of the simulated flash (bytes): two 1 KiB slots.
pub const SIZE: usize = 2048;
/// Erase sector (bytes).
pub const SECTOR: usize = 1024;

/// Why a flash operation failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FlashError;

impl NorFlashError for FlashError {
    fn kind(&self) -> NorFlashErrorKind {
        NorFlashErrorKind::Other
    }
}

/// The flash.
pub struct FileFlash {
    mem: Vec<u8>,
    path: Option<PathBuf>,
}

impl FileFlash {
    /// Erased flash, or the contents of `path` if it exists.
    pub fn open(path: Option<PathBuf>) -> Self {
        let mut mem = vec![0xFF; SIZE];
        if let Some(p) = &path {
            if let Ok(b) = std::fs::read(p) {
                if b.len() == SIZE {
                    mem = b;
                }
            }
        }
        FileFlash { mem, path }
    }

    fn persist(&self) -> Result<(), FlashError> {
        match &self.path {
            Some(p) => std::fs::write(p, &self.mem).map_err(|_| FlashError),
            None => Ok(()),
        }
    }
}

impl ErrorType for FileFlash {
    type Error = FlashError;
}

impl ReadNorFlash for FileFlash {
    const READ_SIZE: usize = 1;
    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), FlashError> {
        let o = offset as usize;
        let src = self.mem.get(o..o + bytes.len()).ok_or(FlashError)?;
        bytes.copy_from_slice(src);
        Ok(())
    }
    fn capacity(&self) -> usize {
        SIZE
    }
}

impl NorFlash for FileFlash {
    const WRITE_SIZE: usize = 4;
    const ERASE_SIZE: usize = SECTOR;
    fn erase(&mut self, from: u32, to: u32) -> Result<(), FlashError> {
        self.mem
            .get_mut(from as usize..to as usize)
            .ok_or(FlashError)?
            .fill(0xFF);
        self.persist()
    }
    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), FlashError> {
        let o = offset as usize;
        let dst = self.mem.get_mut(o..o + bytes.len()).ok_or(FlashError)?;
        for (d, s) in dst.iter_mut().zip(bytes) {
            *d &= s;
        }
        self.persist()
    }
}
