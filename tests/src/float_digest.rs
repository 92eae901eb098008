//! A digest of f64 arithmetic over awkward operands (zeros, subnormals,
//! infinities, NaN, values near overflow and rounding ties), for checking
//! that the Cortex-M4F image's software routines (libgcc's, linked by
//! `firmware/build.rs`) give the host's IEEE-754 results bit for bit:
//! `tools/qemu/test.sh` compares the emulated board's digest
//! (`boards/qemu-an386/src/bin/floats.rs`) with this one computed on the
//! host. No allocation, no std: the board compiles this file too.

/// Operands: the awkward ones, then `n` pseudo-random bit patterns.
fn operand(i: u32, state: &mut u64) -> f64 {
    const AWKWARD: [f64; 16] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        f64::MIN_POSITIVE,
        f64::MIN_POSITIVE / 3.0,
        5e-324,
        f64::MAX,
        -f64::MAX,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        0.1,
        1.0 + f64::EPSILON,
        1.5 * (1u64 << 53) as f64,
        core::f64::consts::PI,
    ];
    if (i as usize) < AWKWARD.len() {
        return AWKWARD[i as usize];
    }
    // xorshift64*; every fourth operand a plain number of moderate size.
    *state ^= *state >> 12;
    *state ^= *state << 25;
    *state ^= *state >> 27;
    let bits = state.wrapping_mul(0x2545_F491_4F6C_DD1D);
    if i.is_multiple_of(4) {
        ((bits >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 1e3
    } else {
        f64::from_bits(bits)
    }
}

/// A NaN's bits are not specified by IEEE-754 (hardware and software
/// differ): every NaN counts as one.
fn bits(x: f64) -> u64 {
    if x.is_nan() {
        0x7FF8_0000_0000_0000
    } else {
        x.to_bits()
    }
}

/// FNV-1a over the results of add, subtract, multiply, divide, the
/// comparisons and the conversions to f32, i32 and u32 of `n` operand
/// pairs.
pub fn digest(n: u32) -> u64 {
    let mut h = 0xCBF2_9CE4_8422_2325u64;
    let mut mix = |v: u64| {
        for k in 0..8 {
            h ^= (v >> (8 * k)) & 0xFF;
            h = h.wrapping_mul(0x0100_0000_01B3);
        }
    };
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut prev = 1.0f64;
    for i in 0..n {
        let a = operand(i, &mut state);
        let b = prev;
        prev = a;
        mix(bits(a + b));
        mix(bits(a - b));
        mix(bits(a * b));
        mix(bits(a / b));
        let cmp = (a < b) as u64
            | ((a <= b) as u64) << 1
            | ((a == b) as u64) << 2
            | ((a > b) as u64) << 3
            | ((a >= b) as u64) << 4
            | (a.is_nan() as u64) << 5;
        mix(cmp);
        let f = a as f32;
        mix(if f.is_nan() {
            0x7FC0_0000
        } else {
            f.to_bits() as u64
        });
        mix(a as i32 as u32 as u64);
        mix(a as u32 as u64);
        mix(bits(f as f64));
        mix(bits((a as i32) as f64));
    }
    h
}
