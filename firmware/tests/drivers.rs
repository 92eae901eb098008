//! Drivers against exact embedded-hal-mock bus transactions.

use elastica_firmware::drivers::as5048a::{As5048a, Error, read_command, with_parity};
use elastica_firmware::drivers::quadrature::{Quadrature, Step};
use elastica_firmware::drivers::timer::Extend16;
use embedded_hal_mock::eh1::digital::{Mock as Pin, State, Transaction as PinT};
use embedded_hal_mock::eh1::spi::{Mock as Spi, Transaction as SpiT};

fn frame(out: u16, back: u16) -> Vec<SpiT<u8>> {
    vec![
        SpiT::transaction_start(),
        SpiT::transfer_in_place(out.to_be_bytes().to_vec(), back.to_be_bytes().to_vec()),
        // Chip select held half a clock after the last edge.
        SpiT::delay(elastica_firmware::drivers::as5048a::CS_HOLD_NS),
        SpiT::transaction_end(),
    ]
}

#[test]
fn parity_and_commands() {
    assert_eq!(read_command(0x3FFF), 0xFFFF);
    assert_eq!(read_command(0x3FFD), 0x7FFD);
    assert_eq!(with_parity(0x0001), 0x8001);
    assert_eq!(read_command(0x0001), 0x4001);
}

#[test]
fn reads_the_angle_in_two_frames() {
    // Answer 0x1234 has five ones: parity bit set -> 0x9234.
    let mut t = frame(0xFFFF, 0x0000);
    t.extend(frame(0x0000, with_parity(0x1234)));
    let mut spi = Spi::new(&t);
    let mut dev = As5048a::new(spi.clone());
    assert_eq!(dev.angle(), Ok(0x1234));
    spi.done();
}

#[test]
fn bad_parity_and_error_flag_are_reported() {
    let mut t = frame(0xFFFF, 0);
    t.extend(frame(0x0000, 0x1234)); // wrong parity (odd)
    // Error flag: the driver then reads and clears the error register.
    t.extend(frame(0xFFFF, 0));
    t.extend(frame(0x0000, with_parity(0x4000)));
    t.extend(frame(0x4001, 0));
    t.extend(frame(0x0000, with_parity(0x0002)));
    let mut spi = Spi::new(&t);
    let mut dev = As5048a::new(spi.clone());
    assert_eq!(dev.angle(), Err(Error::Parity));
    assert_eq!(dev.angle(), Err(Error::Device));
    spi.done();
}

#[test]
fn diagnostics_decode_the_register() {
    let mut t = frame(0x7FFD, 0);
    t.extend(frame(0x0000, with_parity(0x0100 | 0x0800 | 0x2A)));
    let mut spi = Spi::new(&t);
    let d = As5048a::new(spi.clone()).diagnostics().unwrap();
    assert_eq!(
        (d.agc, d.ready, d.cordic_overflow, d.field_low, d.field_high),
        (0x2A, true, false, true, false)
    );
    spi.done();
}

fn levels(seq: &[(bool, bool)]) -> (Vec<PinT>, Vec<PinT>) {
    let s = |h: bool| PinT::get(if h { State::High } else { State::Low });
    (
        seq.iter().map(|p| s(p.0)).collect(),
        seq.iter().map(|p| s(p.1)).collect(),
    )
}

#[test]
fn quadrature_counts_both_ways_and_flags_invalid_steps() {
    // Start 00, up through 10, 11, 01, 00 (+4), back down 01 (-1), then an
    // invalid jump 01 -> 10.
    let seq = [
        (false, false),
        (true, false),
        (true, true),
        (false, true),
        (false, false),
        (false, true),
        (true, false),
    ];
    let (ta, tb) = levels(&seq);
    let (mut a, mut b) = (Pin::new(&ta), Pin::new(&tb));
    let mut q = Quadrature::new(a.clone(), b.clone()).unwrap();
    let steps: Vec<Step> = (0..6).map(|_| q.poll().unwrap()).collect();
    assert_eq!(
        steps,
        vec![
            Step::Up,
            Step::Up,
            Step::Up,
            Step::Up,
            Step::Down,
            Step::Invalid
        ]
    );
    assert_eq!((q.position(), q.invalid_transitions()), (3, 1));
    a.done();
    b.done();
}

#[test]
fn sixteen_bit_counter_extends_across_wraps() {
    let mut e = Extend16::new(65_530);
    assert_eq!(e.update(65_535), 5);
    assert_eq!(e.update(4), 10); // wrapped forward
    assert_eq!(e.update(65_000), 10 - 540); // and back
    let mut e = Extend16::new(0);
    let mut raw: u16 = 0;
    for _ in 0..10 {
        raw = raw.wrapping_add(30_000);
        e.update(raw);
    }
    assert_eq!(e.value(), 300_000);
}

/// The magnet watch reads at its fixed rate, takes a field that is too
/// weak (or a failed read) as a bad magnet, and marks that encoder's
/// samples invalid until the diagnostics are good again.
#[test]
fn a_bad_magnet_makes_its_samples_invalid() {
    use elastica_firmware::drivers::as5048a::{Diagnostics, MagnetWatch};
    use elastica_firmware::pipeline::AngleSample;
    let mut w = MagnetWatch::new();
    assert!(w.due(5));
    assert!(!w.due(104));
    assert!(w.due(105));
    let mut wrap = MagnetWatch::new();
    assert!(
        wrap.due(u32::MAX - 10) && !wrap.due(u32::MAX) && wrap.due(89),
        "across the wrap"
    );
    let good = Diagnostics {
        agc: 0x40,
        ready: true,
        cordic_overflow: false,
        field_high: false,
        field_low: false,
    };
    let s = AngleSample {
        code: 1234,
        valid: true,
    };
    assert_eq!(w.ok(), None);
    assert!(w.vet(s).valid, "not read yet: taken as it is");
    w.update::<()>(Ok(Diagnostics {
        field_low: true,
        ..good
    }));
    assert_eq!(w.ok(), Some(false));
    assert_eq!(
        w.vet(s),
        AngleSample {
            code: 1234,
            valid: false
        }
    );
    w.update::<()>(Ok(good));
    assert!(w.vet(s).valid);
    w.update(Err(()));
    assert!(!w.vet(s).valid, "a failed read is a bad magnet");
    for bad in [
        Diagnostics {
            ready: false,
            ..good
        },
        Diagnostics {
            cordic_overflow: true,
            ..good
        },
        Diagnostics {
            field_high: true,
            ..good
        },
    ] {
        assert!(!bad.magnet_ok(), "{bad:?}");
    }
    assert!(good.magnet_ok());
}
