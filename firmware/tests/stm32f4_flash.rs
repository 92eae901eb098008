//! The STM32F4 flash driver against a register mock that behaves as
//! RM0383 says: busy for a while after each operation, sticky error
//! flags cleared by writing 1, locked until the two keys, NOR semantics.

// Helpers outside #[test] functions fail a test by unwrapping too.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use elastica_firmware::drivers::stm32f4_flash::{
    Error, FlashRegs, KEYS, Parallelism, Stm32f4Flash, acr, cr, sector_of, sr,
};
use embedded_storage::nor_flash::{NorFlash, ReadNorFlash};
use std::sync::atomic::{AtomicU32, Ordering};

#[derive(Debug, Clone, Copy, PartialEq)]
enum Op {
    SrRead { busy: bool },
    Sr(u32),
    Cr(u32),
    Key(u32),
    Acr(u32),
    Word(u32, u32),
    Byte(u32, u8),
}

struct Mock {
    sr: u32,
    cr: u32,
    acr: u32,
    keys: usize,
    busy: u32,
    mem: Vec<u8>,
    log: Vec<Op>,
    /// Raised by the next program or erase.
    fail_next: u32,
    erases: u32,
    /// Bytes read.
    read_bytes: usize,
}

impl Mock {
    fn new() -> Mock {
        Mock {
            sr: 0,
            cr: cr::LOCK,
            acr: acr::ICEN | acr::DCEN | 3,
            keys: 0,
            busy: 0,
            mem: vec![0xFF; 512 * 1024],
            log: Vec::new(),
            fail_next: 0,
            erases: 0,
            read_bytes: 0,
        }
    }
    fn operation(&mut self) {
        self.busy = 3;
        self.sr |= std::mem::take(&mut self.fail_next);
    }
}

impl FlashRegs for Mock {
    fn sr(&mut self) -> u32 {
        let busy = self.busy > 0;
        self.busy = self.busy.saturating_sub(1);
        self.log.push(Op::SrRead { busy });
        self.sr | if busy { sr::BSY } else { 0 }
    }
    fn write_sr(&mut self, v: u32) {
        self.log.push(Op::Sr(v));
        self.sr &= !(v & (sr::ERRORS | sr::EOP));
    }
    fn cr(&mut self) -> u32 {
        self.cr
    }
    fn write_cr(&mut self, v: u32) {
        self.log.push(Op::Cr(v));
        if self.cr & cr::LOCK != 0 {
            // Locked: the write is refused.
            self.sr |= sr::PGSERR;
            return;
        }
        assert_eq!(self.busy, 0, "CR written while busy");
        self.cr = v;
        if v & cr::STRT != 0 && v & cr::SER != 0 {
            let n = (v & cr::SNB_MASK) >> cr::SNB_SHIFT;
            let (_, start, size) = (0..512 * 1024)
                .step_by(16 * 1024)
                .filter_map(|o| sector_of(o, 512))
                .find(|s| s.0 as u32 == n)
                .unwrap();
            self.mem[start as usize..(start + size) as usize].fill(0xFF);
            self.erases += 1;
            self.operation();
        }
    }
    fn write_keyr(&mut self, v: u32) {
        self.log.push(Op::Key(v));
        self.keys = if v == KEYS[self.keys.min(1)] {
            self.keys + 1
        } else {
            0
        };
        if self.keys == 2 {
            self.cr &= !cr::LOCK;
            self.keys = 0;
        }
    }
    fn acr(&mut self) -> u32 {
        self.acr
    }
    fn write_acr(&mut self, v: u32) {
        self.log.push(Op::Acr(v));
        if v & (acr::ICRST | acr::DCRST) != 0 {
            assert_eq!(v & (acr::ICEN | acr::DCEN), 0, "cache reset while enabled");
        }
        self.acr = v & !(acr::ICRST | acr::DCRST);
    }
    fn program_word(&mut self, offset: u32, v: u32) {
        self.log.push(Op::Word(offset, v));
        assert_eq!(self.busy, 0, "programmed while busy");
        if self.cr & cr::PG == 0 || (self.cr & cr::PSIZE_MASK) >> cr::PSIZE_SHIFT != 2 {
            self.sr |= sr::PGPERR;
            return;
        }
        for (i, b) in v.to_le_bytes().iter().enumerate() {
            self.mem[offset as usize + i] &= b;
        }
        self.operation();
    }
    fn program_byte(&mut self, offset: u32, v: u8) {
        self.log.push(Op::Byte(offset, v));
        self.mem[offset as usize] &= v;
        self.operation();
    }
    fn read(&mut self, offset: u32, out: &mut [u8]) {
        self.read_bytes += out.len();
        out.copy_from_slice(&self.mem[offset as usize..offset as usize + out.len()]);
    }
}

static FED: AtomicU32 = AtomicU32::new(0);
fn feed() {
    FED.fetch_add(1, Ordering::SeqCst);
}

type Flash = Stm32f4Flash<Mock, 512>;

fn flash(m: Mock) -> Flash {
    Stm32f4Flash::new(m, Parallelism::X32, feed)
}

#[test]
fn the_sectors_of_an_f411() {
    assert_eq!(sector_of(0, 512), Some((0, 0, 16 * 1024)));
    assert_eq!(sector_of(0x1_0000, 512), Some((4, 0x1_0000, 64 * 1024)));
    assert_eq!(sector_of(0x4_0000, 512), Some((6, 0x4_0000, 128 * 1024)));
    assert_eq!(sector_of(0x7_FFFF, 512), Some((7, 0x6_0000, 128 * 1024)));
    assert_eq!(sector_of(0x8_0000, 512), None);
    assert_eq!(
        sector_of(0x4_0000, 256),
        None,
        "a 256 KiB part has no sector 6"
    );
}

#[test]
fn an_erase_waits_for_the_controller_clears_old_flags_and_flushes_the_caches() {
    let mut m = Mock::new();
    m.busy = 4; // an operation of someone else still running
    m.sr = sr::PGSERR; // and a sticky flag from an earlier failure
    let mut f = flash(m);
    let fed = FED.load(Ordering::SeqCst);
    f.erase(0x4_0000, 0x6_0000).unwrap();
    assert!(
        FED.load(Ordering::SeqCst) >= fed + 2,
        "the watchdog fed around the erase"
    );
    let m = f.release();
    assert_eq!(m.erases, 1);
    let log = &m.log;
    let first_cr = log.iter().position(|o| matches!(o, Op::Cr(_))).unwrap();
    let idle = log
        .iter()
        .position(|o| *o == Op::SrRead { busy: false })
        .unwrap();
    assert!(idle < first_cr, "CR written before BSY cleared: {log:?}");
    let clear = log.iter().position(|o| *o == Op::Sr(sr::PGSERR)).unwrap();
    assert!(clear < first_cr, "the old flag not cleared first: {log:?}");
    // The erase: SER, sector 6, x32, then STRT.
    let start = log
        .iter()
        .find_map(|o| match o {
            Op::Cr(v) if v & cr::STRT != 0 => Some(*v),
            _ => None,
        })
        .unwrap();
    assert_eq!(start & cr::SNB_MASK, 6 << cr::SNB_SHIFT);
    assert_eq!(start & cr::PSIZE_MASK, 2 << cr::PSIZE_SHIFT);
    assert_ne!(start & cr::SER, 0);
    // Locked again, and the caches reset and enabled as they were.
    assert_ne!(m.cr & cr::LOCK, 0);
    assert!(
        log.iter()
            .any(|o| matches!(o, Op::Acr(v) if v & acr::DCRST != 0))
    );
    assert_eq!(m.acr, acr::ICEN | acr::DCEN | 3);
}

#[test]
fn an_error_is_reported_once_and_the_next_write_succeeds() {
    let mut m = Mock::new();
    m.fail_next = sr::PGAERR;
    let mut f = flash(m);
    assert_eq!(
        f.write(0x4_0000, &[1, 2, 3, 4, 5, 6, 7, 8]),
        Err(Error::Flags(sr::PGAERR))
    );
    // The HAL's driver would fail every later save until reset.
    f.write(0x4_0010, &[9, 10, 11, 12]).unwrap();
    let mut b = [0u8; 4];
    f.read(0x4_0010, &mut b).unwrap();
    assert_eq!(b, [9, 10, 11, 12]);
    assert_eq!(f.write(0x4_0001, &[0; 4]), Err(Error::Bounds), "unaligned");
    assert_eq!(
        f.erase(0x4_1000, 0x6_0000),
        Err(Error::Bounds),
        "not a sector"
    );
}

/// The store on this driver: a hundred saves (zeros, tares, a setting)
/// erase nothing; the first writes the blank sector without erasing it
/// (a 128 KiB erase stalls the CPU for 1 to 2 s); only a full sector
/// erases.
#[test]
fn saves_append_without_an_erase() {
    use elastica_firmware::storage::Store;
    let mut s = Store::new(flash(Mock::new()), 0x4_0000, 128 * 1024).unwrap();
    s.reload().unwrap();
    // The load reads both blank sectors through.
    let loaded = s.release().release().read_bytes;
    assert_eq!(loaded, 2 * 128 * 1024);
    let mut s = Store::new(flash(Mock::new()), 0x4_0000, 128 * 1024).unwrap();
    s.reload().unwrap();
    s.commit(&[(3, 0.1), (5, 0.01), (0xF0, 0.0)]).unwrap();
    // The first save reads nothing more than the five units it wrote
    // (header, three values, commit), each read back: not the blank
    // sector beside again (1.8 M instructions on the F411).
    let m = s.release().release();
    assert_eq!(m.read_bytes, loaded + 5 * elastica_firmware::storage::UNIT);
    let mut s = Store::new(flash(m), 0x4_0000, 128 * 1024).unwrap();
    s.reload().unwrap();
    for i in 0..100 {
        s.commit(&[(0xF0, 6.0 + i as f64 * 1e-3), (0xF2, 1.0)])
            .unwrap();
    }
    let m = s.release().release();
    assert_eq!(m.erases, 0, "a blank sector is not erased again");
    let mut s = Store::new(flash(m), 0x4_0000, 128 * 1024).unwrap();
    s.reload().unwrap();
    assert_eq!(s.items().get(0xF0), Some(6.099));
}
