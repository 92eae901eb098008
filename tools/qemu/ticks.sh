#!/usr/bin/env bash
# Instructions per 1 kHz tick of the application alone, on the emulated
# Cortex-M4F (QEMU mps2-an386, -icount shift=0: counts, not timings),
# built as the STM32 image is (opt-level "s"), for every scenario of the
# conformance suite on one rod, each fed in lockstep from a recorded feed
# (the simulator runs on the host: tests/src/bin/feed.rs), with a host's
# requests (stream with guidance, MT-SICS, tare, configuration changes
# and their table builds). The store's flash work is charged at the
# F411 datasheet's times. Prints a table and fails when any tick is over
# the budget.
#
#   tools/qemu/ticks.sh                      # every scenario, reference rod
#   tools/qemu/ticks.sh --rod noisy-encoders step-load overload
#   tools/qemu/ticks.sh --report-only        # prints, never fails
#   tools/qemu/ticks.sh --stack-out FILE     # also writes the stack peak (bytes)
#   TICKS_RAW=1 tools/qemu/ticks.sh          # also each run's whole line
#   TICKS_OVER=1 tools/qemu/ticks.sh homing  # also each tick over the budget:
#                                            # t_ms bytes sample background stall
#
# The budget (50,000 instructions) is the counting binary's BUDGET
# (boards/qemu-an386/src/bin/ticks.rs), which it prints with each run.
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
board="$here/boards/qemu-an386"
budget=""
rod=reference
fail=1
stack_out=""
stack_peak=0
scenarios=()
while [ $# -gt 0 ]; do
    case "$1" in
        --rod) rod="$2"; shift 2 ;;
        --report-only) fail=0; shift ;;
        --stack-out) stack_out="$2"; shift 2 ;;
        -h|--help) sed -n '2,19p' "$0"; exit 0 ;;
        *) scenarios+=("$1"); shift ;;
    esac
done
command -v qemu-system-arm >/dev/null || {
    echo "error: qemu-system-arm not found (apt-get install qemu-system-arm)" >&2
    exit 1
}
command -v arm-none-eabi-gcc >/dev/null || {
    echo "error: arm-none-eabi-gcc not found (apt-get install gcc-arm-none-eabi): the image's f64 routines come from its libgcc (firmware/build.rs)" >&2
    exit 1
}
(cd "$here" && cargo build --release --quiet -p elastica-tests --bin feed)
(cd "$board" && cargo build --release --quiet --bin ticks)
feed="$here/target/release/feed"
elf="$board/target/thumbv7em-none-eabihf/release/ticks"
if [ ${#scenarios[@]} -eq 0 ]; then
    # Every scenario the simulator knows (the conformance suite's list).
    mapfile -t scenarios < <("$feed" 2>&1 | sed -n 's/^scenarios: //p' | tr ',' '\n' | tr -d ' ')
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
printf '%-20s %7s %7s %9s %7s %8s %8s %8s %9s %7s %7s %7s %6s\n' \
    scenario ticks mean worst at_ms bytes sample backgr stall over work at_ms stack
bad=0
for sc in "${scenarios[@]}"; do
    "$feed" "$sc" "$rod" --out "$work/feed.bin" 2>/dev/null
    line="$(cd "$work" && timeout 900 qemu-system-arm -machine mps2-an386 -icount shift=0 \
        -display none -monitor none -serial stdio -semihosting \
        -kernel "$elf" | tr -d '\r' | grep -E '^(ticks|error|over )')" || true
    if [ -n "${TICKS_OVER:-}" ]; then
        echo "$line" | grep '^over ' | sed "s/^/$sc /"
        line="$(echo "$line" | grep -v '^over ')"
    fi
    case "$line" in
        ticks*) ;;
        *) echo "$sc: ${line:-no result}" >&2; bad=1; continue ;;
    esac
    val() { echo "$line" | awk -v k="$1" '{ for (i = 1; i < NF; i++) if ($i == k) print $(i + 1) }'; }
    printf '%-20s %7s %7s %9s %7s %8s %8s %8s %9s %7s %7s %7s %6s\n' "$sc" \
        "$(val ticks)" "$(val mean)" "$(val worst)" "$(val worst_at_ms)" \
        "$(val worst_bytes)" "$(val worst_sample)" "$(val worst_background)" \
        "$(val worst_stall)" "$(val over_budget)" "$(val work_worst)" "$(val work_at_ms)" "$(val stack_bytes)"
    budget="$(val budget)"
    [ "$(val stack_bytes)" -le "$stack_peak" ] || stack_peak="$(val stack_bytes)"
    [ -z "${TICKS_RAW:-}" ] || echo "  $line"
    [ "$(val worst)" -le "$budget" ] || bad=1
done
[ -z "$stack_out" ] || echo "$stack_peak" > "$stack_out"
echo "budget: $budget instructions per tick. worst: the worst tick (its host bytes + its sample + one background step + the flash stall of that tick at the datasheet's typical times), made of the next four columns; over: ticks over the budget; work: the worst tick without the flash stall; stack: peak bytes"
if [ "$bad" -ne 0 ]; then
    if [ "$fail" -eq 0 ]; then
        echo "over the budget: a tick, or a run without a result (--report-only: not a failure)"
    else
        echo "FAIL: a tick over the budget (or a run without a result)" >&2
        exit 1
    fi
fi
