#!/usr/bin/env bash
# Builds the emulated board (boards/qemu-an386) and runs it in QEMU's
# mps2-an386 (Cortex-M4F) at the real board's 1 kHz with UART0 on a
# pseudo-terminal. Its sensor samples come from the host in lockstep: the
# simulator runs here first (tests/src/bin/feed.rs: a scenario, seed 1,
# ELASTICA_FEED_SECONDS of it, 400 by default, the rod at rest at its end
# after that) and the board reads the feed one sample a millisecond over
# semihosting. Prints `port: /dev/pts/N` first, like `elastica
# sim-device`, then serves until killed; every host command works against
# that port.
#
#   tools/qemu/run.sh &                       # weight-sequence
#   tools/qemu/run.sh homing &                # another scenario
#   elastica monitor --port /dev/pts/N --count 20 --rate 5
#
# Needs qemu-system-arm (Debian: apt-get install qemu-system-arm) and the
# thumbv7em-none-eabihf target (rustup target add thumbv7em-none-eabihf).
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
board="$here/boards/qemu-an386"
command -v qemu-system-arm >/dev/null || {
    echo "error: qemu-system-arm not found (apt-get install qemu-system-arm)" >&2
    exit 1
}
scenario="${1:-weight-sequence}"
(cd "$board" && cargo build --release --quiet)
(cd "$here" && cargo build --release --quiet -p elastica-tests --bin feed)
elf="$board/target/thumbv7em-none-eabihf/release/elastica-board-qemu-an386"
work="$(mktemp -d)"
log="$work/qemu.log"
"$here/target/release/feed" "$scenario" reference --seed 1 --quiet \
    --seconds "${ELASTICA_FEED_SECONDS:-400}" --out "$work/feed.bin" 2>/dev/null
(cd "$work" && exec qemu-system-arm -machine mps2-an386 -display none -monitor none \
    -serial pty -semihosting -kernel "$elf") >"$log" 2>&1 &
qemu=$!
trap 'kill $qemu 2>/dev/null; rm -rf "$work"' EXIT
trap 'exit 143' INT TERM
for _ in $(seq 100); do
    port="$(grep -o '/dev/pts/[0-9]*' "$log" | head -1 || true)"
    [ -n "$port" ] && break
    kill -0 $qemu 2>/dev/null || { cat "$log" >&2; exit 1; }
    sleep 0.05
done
[ -n "$port" ] || { echo "error: QEMU gave no pty" >&2; exit 1; }
# Hold the pty open: QEMU drops what the board sends while no one has it
# open and looks again only once a second, which would cost every new
# client its first second.
stty -F "$port" raw -echo
exec 3<>"$port"
echo "port: $port"
wait $qemu
