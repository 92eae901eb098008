//! The firmware's RAM flash, optionally kept in a file so that a virtual
//! device's configuration survives a restart.
//!
//! The file is written as real flash is: in place, only the bytes an erase
//! or a program touches, never truncated or rewritten whole. A device
//! killed during a save therefore tears at most the write in progress, and
//! the store's own torn-write handling (a slot counts only once its CRC is
//! written, the other slot keeps the older record) is what saves the
//! record, as it must on the chip. A new file is made whole (erased) under
//! another name and renamed into place, so that it never exists half made.

use elastica_firmware::ram_flash::{OutOfBounds, RamFlash};
use embedded_storage::nor_flash::{
    ErrorType, NorFlash, NorFlashError, NorFlashErrorKind, ReadNorFlash,
};
use std::fs::{File, OpenOptions};
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};

/// Size of the simulated flash (bytes): two 1 KiB slots.
pub const SIZE: usize = 2048;
/// Erase sector (bytes).
pub const SECTOR: usize = 1024;

/// Out of bounds, or the file could not be written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FlashError(NorFlashErrorKind);

impl NorFlashError for FlashError {
    fn kind(&self) -> NorFlashErrorKind {
        self.0
    }
}

impl From<OutOfBounds> for FlashError {
    fn from(e: OutOfBounds) -> Self {
        FlashError(e.kind())
    }
}

/// Flash memory, written through to a file in place.
pub struct FileFlash {
    mem: RamFlash<SIZE, SECTOR>,
    file: Option<File>,
    /// Why the file was not a whole flash when it was opened.
    damage: Option<String>,
    /// Test aid: bytes the file may still take before the process is
    /// "killed" (the write in progress is cut there, and nothing more is
    /// written).
    #[cfg(test)]
    budget: Option<usize>,
}

impl FileFlash {
    /// Flash in memory only (lost when the device stops).
    pub fn in_memory() -> Self {
        FileFlash {
            mem: RamFlash::new(),
            file: None,
            damage: None,
            #[cfg(test)]
            budget: None,
        }
    }

    /// The flash kept in `path`: erased flash in a new file if there is
    /// none; the file's content otherwise. A file of another size (cut
    /// short by a crash, or not a flash file) is read as far as it goes,
    /// the rest erased (a long one cut to the flash's size), and reported
    /// as damage ([`FileFlash::damage`]): the
    /// records it held may be lost. Errors: a path that cannot be a flash
    /// file (a directory, no permission), with the reason.
    pub fn open(path: &Path) -> Result<Self, String> {
        let shown = path.display();
        if !path.exists() {
            create_erased(path).map_err(|e| format!("cannot make the flash file {shown}: {e}"))?;
        }
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(|e| format!("cannot use {shown} as the flash file: {e}"))?;
        let meta = file
            .metadata()
            .map_err(|e| format!("cannot use {shown} as the flash file: {e}"))?;
        if !meta.is_file() {
            return Err(format!("cannot use {shown} as the flash file: not a file"));
        }
        let len = meta.len() as usize;
        let mut m = [0xFFu8; SIZE];
        let n = len.min(SIZE);
        file.read_exact_at(&mut m[..n], 0)
            .map_err(|e| format!("cannot read the flash file {shown}: {e}"))?;
        let damage = (len != SIZE).then(|| {
            format!(
                "flash file {shown} has {len} bytes, not {SIZE} (cut short, or not a flash file): read as far as it goes, the rest erased; its records may be lost"
            )
        });
        let mut f = FileFlash {
            mem: RamFlash::from_bytes(m),
            file: Some(file),
            damage,
            #[cfg(test)]
            budget: None,
        };
        if len < SIZE {
            // The missing end as erased flash, so that every later write
            // lands at its offset.
            f.put(n, &[0xFF; SIZE][n..])
                .map_err(|_| format!("cannot write the flash file {shown}"))?;
        } else if len > SIZE {
            // Bytes beyond the flash hold nothing of it.
            if let Some(file) = &f.file {
                file.set_len(SIZE as u64)
                    .map_err(|e| format!("cannot write the flash file {shown}: {e}"))?;
            }
        }
        Ok(f)
    }

    /// Why the file was not a whole flash when it was opened (the device
    /// reports it as store damage), if it was not.
    pub fn damage(&self) -> Option<&str> {
        self.damage.as_deref()
    }

    /// Writes `bytes` of the memory at `offset` into the file, in place.
    fn put(&mut self, offset: usize, bytes: &[u8]) -> Result<(), FlashError> {
        let Some(file) = &self.file else {
            return Ok(());
        };
        #[cfg(test)]
        if let Some(left) = self.budget.as_mut() {
            let n = bytes.len().min(*left);
            *left -= n;
            file.write_all_at(&bytes[..n], offset as u64)
                .map_err(|_| FlashError(NorFlashErrorKind::Other))?;
            if n < bytes.len() {
                return Err(FlashError(NorFlashErrorKind::Other));
            }
            return Ok(());
        }
        file.write_all_at(bytes, offset as u64)
            .map_err(|_| FlashError(NorFlashErrorKind::Other))
    }
}

/// A file of `SIZE` erased bytes at `path`, made under another name and
/// renamed into place (it never exists half made).
fn create_erased(path: &Path) -> std::io::Result<()> {
    let mut tmp = PathBuf::from(path);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    tmp.set_file_name(format!(".{name}.new-{}", std::process::id()));
    let f = File::create(&tmp)?;
    f.write_all_at(&[0xFF; SIZE], 0)?;
    f.sync_all()?;
    std::fs::rename(&tmp, path)
}

impl ErrorType for FileFlash {
    type Error = FlashError;
}

impl ReadNorFlash for FileFlash {
    const READ_SIZE: usize = 1;
    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), FlashError> {
        Ok(self.mem.read(offset, bytes)?)
    }
    fn capacity(&self) -> usize {
        SIZE
    }
}

impl NorFlash for FileFlash {
    const WRITE_SIZE: usize = 4;
    const ERASE_SIZE: usize = SECTOR;
    fn erase(&mut self, from: u32, to: u32) -> Result<(), FlashError> {
        self.mem.erase(from, to)?;
        let (f, t) = (from as usize, to as usize);
        let erased = self.mem.bytes()[f..t].to_vec();
        self.put(f, &erased)
    }
    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), FlashError> {
        self.mem.write(offset, bytes)?;
        let (o, n) = (offset as usize, bytes.len());
        // What the cells hold now (a program only clears bits).
        let now = self.mem.bytes()[o..o + n].to_vec();
        self.put(o, &now)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use elastica_firmware::app::App;
    use elastica_firmware::storage::Store;
    use elastica_proto::{Frame, MAX_ENCODED, Message, config_key as key, encode};

    /// A fresh directory, removed when dropped.
    struct Dir(PathBuf);
    impl Dir {
        fn path(&self) -> &Path {
            &self.0
        }
    }
    impl Drop for Dir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
    fn dir() -> Dir {
        use std::sync::atomic::{AtomicU32, Ordering};
        static N: AtomicU32 = AtomicU32::new(0);
        let p = std::env::temp_dir().join(format!(
            "elastica-flash-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::SeqCst)
        ));
        std::fs::create_dir_all(&p).unwrap();
        Dir(p)
    }

    fn app(flash: FileFlash) -> App<FileFlash> {
        let store = Store::new(flash, 0, SECTOR as u32).unwrap();
        App::new(store, 7)
    }

    /// Feeds a request (or an MT-SICS line) one byte at a time.
    fn feed(app: &mut App<FileFlash>, bytes: &[u8]) {
        let mut tx = [0u8; 1024];
        for &b in bytes {
            app.on_bytes(0, &[b], &mut tx);
        }
        // A configuration change is stored and applied in the next two
        // ticks.
        for t in 1..=2 {
            app.poll(t, &mut tx);
        }
    }

    fn frame(msg: Message) -> Vec<u8> {
        let mut buf = [0u8; MAX_ENCODED];
        let n = encode(&Frame { seq: 1, msg }, &mut buf).unwrap();
        buf[..n].to_vec()
    }

    /// Every kind of save, cut after every byte the
    /// file takes in turn (the process killed there), leaves the old or
    /// the new record, never the factory defaults, and no damage
    /// unreported.
    #[test]
    fn a_save_cut_at_every_byte_keeps_the_old_or_the_new_record() {
        type Check = fn(&App<FileFlash>) -> bool;
        let cal = elastica_proto::Calibration {
            alpha_rad: 30f64.to_radians(),
            p1_n: 5.0,
            b_nm2: 0.0993,
            lbar_m: 0.5,
            psi0_offset_rad: 0.001,
            psie_offset_rad: -0.002,
            quad_counts_per_m: 1e4,
        };
        let saves: [(&str, Vec<u8>, Check); 4] = [
            (
                "WriteCalibration",
                frame(Message::WriteCalibration(cal)),
                |a| a.pipeline().config().b_nm2 == 0.0993,
            ),
            (
                "SetConfig b_nm2",
                frame(Message::SetConfig {
                    key: key::B_NM2,
                    value: 0.0991,
                }),
                |a| a.pipeline().config().b_nm2 == 0.0991,
            ),
            (
                "SetConfig display_unit",
                frame(Message::SetConfig {
                    key: key::DISPLAY_UNIT,
                    value: 1.0,
                }),
                |a| a.pipeline().config().display_unit.code() == 1,
            ),
            ("MT-SICS TA 20 g", b"TA 20 g\r\n".to_vec(), |a| {
                a.pipeline().zero_tare().tared
            }),
        ];
        for (what, request, is_new) in saves {
            let d = dir();
            let path = d.path().join("flash");
            // A device with a calibration stored twice (both slots full).
            let mut a = app(FileFlash::open(&path).unwrap());
            for b in [0.0987, 0.0988] {
                feed(
                    &mut a,
                    &frame(Message::SetConfig {
                        key: key::B_NM2,
                        value: b,
                    }),
                );
            }
            assert_eq!(a.pipeline().config().b_nm2, 0.0988);
            drop(a);
            let base = std::fs::read(&path).unwrap();
            let mut cut_at = 0;
            loop {
                std::fs::write(&path, &base).unwrap();
                let mut f = FileFlash::open(&path).unwrap();
                f.budget = Some(cut_at);
                let mut a = app(f);
                feed(&mut a, &request);
                let done = a.into_store().release().budget.is_some_and(|b| b > 0);
                // Restarted after the kill.
                let f = FileFlash::open(&path).unwrap();
                assert_eq!(f.damage(), None, "{what}: the file keeps its size");
                let a = app(f);
                let c = a.pipeline().config();
                assert!(
                    c.b_nm2 == 0.0988 || is_new(&a),
                    "{what} cut after {cut_at} bytes: b_nm2 {} (factory defaults?)",
                    c.b_nm2
                );
                if done {
                    assert!(is_new(&a), "{what}: the whole save is read back");
                    break;
                }
                cut_at += 1;
            }
            assert!(cut_at > 32, "{what}: only {cut_at} cuts");
        }
    }

    /// An empty or short file (what truncate-then-write left after a
    /// kill) is damage, reported as such, not a fresh device; a missing
    /// file is a fresh device; a directory is refused.
    #[test]
    fn a_short_file_is_damage_and_a_directory_no_flash() {
        let d = dir();
        let path = d.path().join("flash");
        let f = FileFlash::open(&path).unwrap();
        assert_eq!(f.damage(), None);
        assert_eq!(std::fs::metadata(&path).unwrap().len(), SIZE as u64);
        for len in [0, 1024, 100, 2049] {
            std::fs::write(&path, vec![0xFF; len]).unwrap();
            let f = FileFlash::open(&path).unwrap();
            assert!(
                f.damage()
                    .is_some_and(|m| m.contains(&format!("{len} bytes"))),
                "{len}"
            );
            assert_eq!(std::fs::metadata(&path).unwrap().len(), SIZE as u64);
        }
        let e = FileFlash::open(d.path()).err().unwrap();
        assert!(e.contains("cannot use"), "{e}");
    }
}
