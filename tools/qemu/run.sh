#!/usr/bin/env bash
# Builds the emulated board (boards/qemu-an386) and runs it in QEMU's
# mps2-an386 (Cortex-M4F) with UART0 on a pseudo-terminal. Prints
# `port: /dev/pts/N` first, like `elastica sim-device`, then serves until
# killed; every host command works against that port.
#
#   tools/qemu/run.sh &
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
(cd "$board" && cargo build --release --quiet)
elf="$board/target/thumbv7em-none-eabihf/release/elastica-board-qemu-an386"
log="$(mktemp)"
qemu-system-arm -machine mps2-an386 -display none -monitor none \
    -serial pty -kernel "$elf" >"$log" 2>&1 &
qemu=$!
trap 'kill $qemu 2>/dev/null; rm -f "$log"' EXIT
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
