//! The lockstep feed (`elastica_firmware::feed`) read from a host file
//! over semihosting, one tick at a time: the board asks for each sample,
//! the host hands it over, and the simulator never runs on the emulated
//! CPU.

use elastica_firmware::feed::{self, FeedError, Tick};
use elastica_firmware::pipeline::Config;

/// Why the feed stops.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stop {
    /// The file could not be opened.
    Open,
    /// The file ended (at a record's start: the run is over).
    End,
    /// The file does not read as a feed.
    Bad(FeedError),
}

/// An open feed.
pub struct Feed {
    fd: usize,
}

impl Feed {
    /// Opens `path` (NUL-terminated, relative to QEMU's working directory)
    /// and reads its header: the instrument's configuration over the
    /// defaults.
    pub fn open(path: &[u8]) -> Result<(Feed, Config), Stop> {
        let mode = cortex_m_semihosting::nr::open::R_BINARY;
        let len = path.len().saturating_sub(1);
        // SAFETY: SYS_OPEN with a NUL-terminated name and its length.
        let fd = unsafe { cortex_m_semihosting::syscall!(OPEN, path.as_ptr(), mode, len) };
        if fd as isize == -1 {
            return Err(Stop::Open);
        }
        let f = Feed { fd };
        let mut h = [0u8; feed::HEADER_LEN];
        f.read(&mut h)?;
        let n = feed::decode_header(&h).map_err(Stop::Bad)?;
        let mut cfg = Config::default();
        for _ in 0..n {
            let mut item = [0u8; feed::ITEM_LEN];
            f.read(&mut item)?;
            feed::apply_item(&mut cfg, &item).map_err(Stop::Bad)?;
        }
        Ok((f, cfg))
    }

    /// Fills `buf` from the file, whole or not at all.
    fn read(&self, buf: &mut [u8]) -> Result<(), Stop> {
        // SAFETY: SYS_READ into a buffer of its length; it returns the
        // bytes it did not read.
        let left =
            unsafe { cortex_m_semihosting::syscall!(READ, self.fd, buf.as_mut_ptr(), buf.len()) };
        if left == 0 { Ok(()) } else { Err(Stop::End) }
    }

    /// The next tick and its host bytes (in `bytes`, the first
    /// `tick.n_bytes`).
    pub fn next(&mut self, bytes: &mut [u8; feed::MAX_BYTES]) -> Result<Tick, Stop> {
        let mut r = [0u8; feed::RECORD_LEN];
        self.read(&mut r)?;
        let t = feed::decode_tick(&r).map_err(Stop::Bad)?;
        let n = t.n_bytes as usize;
        if n > 0 {
            self.read(&mut bytes[..n])?;
        }
        Ok(t)
    }
}
