//! The log store on a simulated NOR flash that loses power at every
//! possible step of a commit: after the restart the state read back is
//! the one before the commit or the one after, whole, never a mix and
//! never nothing; a record of earlier firmware survives every cut of its
//! migration.

use elastica_firmware::storage::{Items, Store};

mod common;
use common::{SECTOR, SimFlash};

const SIZE: u32 = 2 * SECTOR as u32;

fn open(flash: SimFlash) -> Store<SimFlash> {
    let mut s = Store::new(flash, 0, SIZE).unwrap();
    s.reload().unwrap();
    s
}

fn state(pairs: &[(u8, f64)]) -> Items {
    let mut s = Items::new();
    for &(k, v) in pairs {
        s.set(k, v).unwrap();
    }
    s
}

/// Commits `change` on a copy of `base` cut after every step, and checks
/// what a restart reads; the number of cuts.
fn cut_everywhere(base: &SimFlash, change: &[(u8, f64)]) -> usize {
    let before = open(base.clone()).items().clone();
    let mut after = before.clone();
    for &(k, v) in change {
        after.set(k, v).unwrap();
    }
    for budget in 0.. {
        let mut f = base.clone();
        f.budget = Some(budget);
        let mut s = open(f);
        let done = s.commit(change).is_ok();
        let mut f = s.release();
        f.budget = None;
        let s = open(f);
        let got = s.items();
        assert!(
            *got == before || *got == after,
            "cut after {budget} steps: {got:?}"
        );
        if done {
            assert_eq!(*got, after);
            return budget;
        }
    }
    unreachable!()
}

#[test]
fn every_cut_of_every_commit_leaves_the_old_or_the_new_state() {
    let mut s = open(SimFlash::new());
    let first: Vec<(u8, f64)> = (1..=10).map(|k| (k, k as f64 * 0.5)).collect();
    s.commit(&first).unwrap();
    let mut base = s.release();
    let mut compactions = 0;
    // Enough commits to fill the sector several times over: appends and
    // compactions into the other sector alike.
    for i in 0..150u32 {
        let k = 1 + (i % 10) as u8;
        let change = [(k, i as f64), (11 + (i % 3) as u8, -(i as f64))];
        let steps = cut_everywhere(&base, &change);
        // An append programs its three units; a compaction erases a
        // sector and writes the whole state.
        if steps > 3 * 16 {
            compactions += 1;
        }
        let mut s = open(base);
        s.commit(&change).unwrap();
        base = s.release();
    }
    // 128 units a sector, a whole state of 14, three units a commit.
    assert!(compactions >= 3, "compactions seen: {compactions}");
    let s = open(base);
    assert_eq!(s.items().get(10), Some(149.0));
    assert!(!s.damaged());
}

#[test]
fn a_fresh_flash_holds_nothing_and_the_first_commit_everything() {
    let mut s = open(SimFlash::new());
    assert!(s.items().is_empty() && !s.has_log() && !s.damaged());
    s.commit(&[(3, 0.1), (5, 0.01)]).unwrap();
    // A change of nothing writes nothing.
    let bytes = s.release().mem;
    let mut s = open(SimFlash {
        mem: bytes.clone(),
        budget: None,
        stuck: None,
        erases: 0,
    });
    s.commit(&[(3, 0.1)]).unwrap();
    assert_eq!(s.release().mem, bytes);
    let s = open(SimFlash {
        mem: bytes,
        budget: None,
        stuck: None,
        erases: 0,
    });
    assert_eq!(*s.items(), state(&[(3, 0.1), (5, 0.01)]));
    assert!(s.has_log());
}

/// A fresh store's first save programs its blank sector without erasing
/// it first (an erase stalls an STM32F411 for 1 to 2 s): the commit's 64
/// bytes are all the flash work it takes, one step fewer is a cut.
#[test]
fn a_blank_sector_is_written_without_an_erase() {
    let commit = |budget| {
        let mut s = open(SimFlash {
            mem: vec![0xFF; 8 * SECTOR],
            budget: Some(budget),
            stuck: None,
            erases: 0,
        });
        s.commit(&[(3, 0.1), (5, 0.01)]).is_ok()
    };
    // Header, two values, commit: four units of 16 bytes.
    assert!(commit(64));
    assert!(!commit(63));
}

/// Items this firmware does not know (a newer firmware's keys) are kept
/// across appends and compactions.
#[test]
fn unknown_items_are_kept() {
    let mut s = open(SimFlash::new());
    s.commit(&[(3, 0.1), (200, 42.0)]).unwrap();
    for i in 0..200 {
        s.commit(&[(3, i as f64)]).unwrap();
    }
    let s = open(s.release());
    assert_eq!(s.items().get(200), Some(42.0));
    assert_eq!(s.items().get(3), Some(199.0));
}

/// A record of firmware 0.4 is adopted; the first commit writes the log
/// into the other slot. Cut at any step, the old record is still whole
/// (its slot never touched) or the log holds the new state.
#[test]
fn every_cut_of_a_migration_keeps_the_old_record() {
    let payload = common::golden_payload("format4");
    let mut base = SimFlash::new();
    common::write_legacy(&mut base, 0, 4, 1, &payload);
    let slot0 = base.mem[..SIZE as usize].to_vec();
    let adopted = state(&[(3, 0.0987), (5, 0.02)]);
    let mut done = false;
    for budget in 0.. {
        let mut f = base.clone();
        f.budget = Some(budget);
        let mut s = open(f);
        assert!(!s.has_log());
        let mut buf = [0u8; 384];
        let r = s.legacy_record(0, &mut buf).unwrap().unwrap();
        assert_eq!((r.slot, r.format, r.len), (0, 4, payload.len()));
        s.adopt(adopted.clone(), r.slot);
        let ok = s.commit(&[(5, 0.05)]).is_ok();
        let mut f = s.release();
        f.budget = None;
        assert_eq!(f.mem[..SIZE as usize], slot0[..], "the old record's slot");
        let s = open(f);
        if s.has_log() {
            assert_eq!(*s.items(), state(&[(3, 0.0987), (5, 0.05)]));
        } else {
            assert!(!ok);
        }
        if ok {
            done = true;
            break;
        }
    }
    assert!(done);
}

/// Garbage in both sectors (neither a log nor a record of earlier
/// firmware): damaged, nothing read; the first save writes the log and
/// erases the garbage beside it, so the damage ends with that save (a
/// fuzz finding: the garbage used to stay, and the store with it damaged).
#[test]
fn a_save_ends_the_damage_of_garbage_beside_the_log() {
    let mut f = SimFlash::new();
    for (i, b) in f.mem[..2 * SIZE as usize].iter_mut().enumerate() {
        *b = (i as u8).wrapping_mul(31) ^ 0x5A;
    }
    let mut s = open(f);
    assert!(s.damaged() && s.items().is_empty());
    s.commit(&[(5, 0.02)]).unwrap();
    assert!(!s.damaged());
    let s = open(s.release());
    assert!(!s.damaged());
    assert_eq!(*s.items(), state(&[(5, 0.02)]));
}

/// The byte offset of the first erased unit of the active log (sector
/// 0 here), from the end of what `s` wrote.
fn first_erased_unit(f: &SimFlash) -> usize {
    let unit = elastica_firmware::storage::UNIT;
    (0..SECTOR / unit)
        .map(|u| u * unit)
        .find(|&o| f.mem[o..o + unit].iter().all(|&b| b == 0xFF))
        .unwrap()
}

/// One flipped bit in the erased tail ahead of the log's end, where the
/// next save would write: the start sees it (damaged), the next save is
/// written elsewhere, and after a restart it is there, whole.
#[test]
fn a_flipped_bit_in_the_erased_tail_is_seen_and_no_save_is_lost() {
    let mut s = open(SimFlash::new());
    s.commit(&[(1, 1.5), (2, 2.5)]).unwrap();
    let mut f = s.release();
    let unit = elastica_firmware::storage::UNIT;
    // The next save's second unit, and one far ahead.
    for at in [first_erased_unit(&f) + unit + 3, SECTOR - 5] {
        let mut g = f.clone();
        g.mem[at] &= !0x10;
        let mut s = open(g);
        assert!(s.damaged(), "the tail at {at} is not erased");
        s.commit(&[(1, 7.0), (3, 3.5)]).unwrap();
        assert!(!s.damaged(), "the save rewrote it");
        let s = open(s.release());
        assert_eq!(*s.items(), state(&[(1, 7.0), (2, 2.5), (3, 3.5)]));
        assert!(!s.damaged());
    }
    // Unspoilt: the tail is erased, nothing is damaged.
    f = open(f).release();
    assert!(!open(f).damaged());
}

/// A flash that spoils a unit as it is written (a bit that will not
/// program): the save reads it back, writes the whole state into the
/// other sector, and the restart reads it there.
#[test]
fn a_unit_that_does_not_read_back_sends_the_save_elsewhere() {
    let mut s = open(SimFlash::new());
    s.commit(&[(1, 1.5), (2, 2.5)]).unwrap();
    let mut f = s.release();
    // A bit of the next unit to be written will not program: the start
    // reads it erased, the save's read-back finds it.
    f.stuck = Some((first_erased_unit(&f), 0xFF));
    let mut s = open(f);
    assert!(!s.damaged());
    s.commit(&[(1, 7.0)]).unwrap();
    let mut f = s.release();
    f.stuck = None;
    let s = open(f);
    assert_eq!(*s.items(), state(&[(1, 7.0), (2, 2.5)]));
}

/// At start a board erases the spare sector (a stall it can take there),
/// so that the compaction that fills the active sector erases nothing.
#[test]
fn a_spare_erased_at_start_leaves_the_compaction_only_programs() {
    // Saves, each after a start, until a compaction has moved the log and
    // a start finds the old sector to erase.
    let mut flash = SimFlash::new();
    let mut i = 0u32;
    loop {
        let mut s = open(flash);
        s.commit(&[(1, f64::from(i))]).unwrap();
        i += 1;
        assert!(i < 10_000, "never a compaction");
        let mut started = open(s.release());
        let erased = started.erase_spare().unwrap();
        flash = started.release();
        if erased {
            break;
        }
    }
    let mut s = open(flash);
    assert!(!s.erase_spare().unwrap(), "erased once");
    // Saves through the next compaction (a sector is 128 units here, a
    // save 2): none erases, and the compaction did happen (a start finds a
    // spare to erase again).
    let mut f = s.release();
    f.erases = 0;
    let mut s = open(f);
    for j in 0..100 {
        s.commit(&[(1, f64::from(j) + 0.5)]).unwrap();
    }
    let f = s.release();
    assert_eq!(f.erases, 0, "a save during weighing erased");
    assert!(open(f).erase_spare().unwrap(), "the compaction happened");
}
