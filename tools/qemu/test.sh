#!/usr/bin/env bash
# End-to-end test of the emulated board: the host tool, over the pty QEMU
# gives UART0, identifies the instrument, streams readings, zeroes, tares,
# sets and reads back a configuration value. Fails (never skips) when QEMU
# is missing. Run by .ci/run; needs a built host tool (cargo build -p elastica-host).
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
elastica="$here/target/debug/elastica"
[ -x "$elastica" ] || (cd "$here" && cargo build -q -p elastica-host)
out="$(mktemp)"
"$here/tools/qemu/run.sh" >"$out" 2>&1 &
runner=$!
trap 'kill $runner 2>/dev/null; rm -f "$out"' EXIT
for _ in $(seq 600); do
    grep -q '^port: ' "$out" && break
    kill -0 $runner 2>/dev/null || { cat "$out" >&2; echo "FAIL: the emulator did not start" >&2; exit 1; }
    sleep 0.1
done
port="$(sed -n 's/^port: //p' "$out")"
[ -n "$port" ] || { echo "FAIL: no port line" >&2; exit 1; }
fail() { echo "FAIL: $*" >&2; exit 1; }

# The first answer may take a moment while the board boots.
id=""
for _ in $(seq 20); do
    id="$("$elastica" status --port "$port" --json 2>/dev/null)" && break
    sleep 0.5
done
grep -q '"device_id": "000000000e1a5386"' <<<"$id" || fail "identify: $id"
grep -q '"protocol": 1' <<<"$id" || fail "protocol: $id"

# Readings: 10 at 5 Hz, none dropped, the first plateau (6 N on the pan)
# within 3 sigma once stable.
mon="$("$elastica" monitor --port "$port" --count 10 --rate 5 --json 2>"$out.err")" || fail "monitor: $(cat "$out.err")"
grep -q '10 readings, 0 dropped' "$out.err" || fail "monitor summary: $(cat "$out.err")"
python3 - "$mon" <<'PY' || fail "readings: $mon"
import json, sys
rows = [json.loads(l) for l in sys.argv[1].splitlines()]
stable = [r for r in rows if r["stable"]]
assert stable, "no stable reading"
r = stable[0]
assert abs(r["p2_n"] - 6.0) <= 3 * max(r["sigma_n"], 1e-3), r
PY

# Zero and tare need a stable reading, and zero restarts the stability
# window (1 simulated s, several wall seconds here): a few tries.
retry() { for _ in 1 2 3 4 5 6 7 8 9 10; do "$@" >/dev/null 2>&1 && return 0; sleep 1; done; "$@"; }
retry "$elastica" zero --port "$port" || fail "zero"
retry "$elastica" tare --port "$port" || fail "tare"
st="$("$elastica" status --port "$port" --json)"
grep -q 'zeroed' <<<"$st" && grep -q 'tared' <<<"$st" || fail "status after zero and tare: $st"
"$elastica" config set --port "$port" scale_interval_n 0.02 >/dev/null || fail "config set"
got="$("$elastica" config get --port "$port" scale_interval_n --json)"
grep -q '"value": 2.0000000000000000e-2' <<<"$got" || fail "config get: $got"
# Calibration write and read back (WriteCalibration / ReadCalibration).
printf 'psi0_offset_rad = 0.001\npsie_offset_rad = -0.002\n' >"$out.cal.toml"
"$elastica" config push --port "$port" "$out.cal.toml" >/dev/null || fail "config push"
"$elastica" config pull --port "$port" "$out.back.toml" >/dev/null || fail "config pull"
python3 - "$out.back.toml" <<'PY' || fail "calibration read back: $(cat "$out.back.toml")"
import sys, tomllib
t = tomllib.load(open(sys.argv[1], "rb"))
assert abs(t["psi0_offset_rad"] - 0.001) < 1e-9 and abs(t["psie_offset_rad"] + 0.002) < 1e-9, t
assert abs(t["scale_interval_n"] - 0.02) < 1e-12, t
PY
rm -f "$out.err" "$out.cal.toml" "$out.back.toml"
echo "qemu end-to-end: ok (identify, 10 readings, zero, tare, config and calibration round trips)"
