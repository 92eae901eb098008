#!/usr/bin/env bash
# Instructions per operation on the emulated Cortex-M4F: builds the board's
# `cost` binary and runs it in QEMU mps2-an386 with -icount shift=0, where
# one instruction takes 1 ns of virtual time and SysTick (25 MHz) counts one
# per 40 instructions. Prints `name instructions` lines, and `*_stack_bytes`
# lines: the deepest stack a run reached, by painting 256 KiB below the stack
# pointer first (see BENCHMARKS.md).
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
board="$here/boards/qemu-an386"
(cd "$board" && cargo build --release --quiet --bin cost)
exec timeout 600 qemu-system-arm -machine mps2-an386 -icount shift=0 \
    -display none -monitor none -serial stdio -semihosting \
    -kernel "$board/target/thumbv7em-none-eabihf/release/cost"
