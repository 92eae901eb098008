//! The host's digest of f64 arithmetic on awkward operands
//! (`elastica_tests::float_digest`), to compare with the emulated board's
//! (`tools/qemu/test.sh`).
fn main() {
    println!(
        "float_digest {:016x}",
        elastica_tests::float_digest::digest(20_000)
    );
}
