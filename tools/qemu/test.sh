#!/usr/bin/env bash
# End-to-end test of the emulated board: the host tool, over the pty QEMU
# gives UART0, identifies the instrument, streams readings, speaks MT-SICS,
# zeroes, tares, sets and reads back a configuration value. Fails (never skips) when QEMU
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
grep -q '"device_id":"000000000e1a5386"' <<<"$id" || fail "identify: $id"
grep -q '"protocol":2' <<<"$id" || fail "protocol: $id"
# Which build runs: the board's name, a commit, the release profile.
grep -q '"board":"qemu-an386"' <<<"$id" || fail "board: $id"
grep -Eq '"build_commit":"([0-9a-f]{12}|unknown)' <<<"$id" || fail "build commit: $id"
grep -q '"build_profile":"release"' <<<"$id" || fail "build profile: $id"

# The board samples at 1 kHz, its samples handed over by the host in
# lockstep: a stream asked at 1000 readings a second gets one for (almost)
# every millisecond of the board's clock.
"$elastica" monitor --port "$port" --count 200 --rate 1000 --json --unit N >"$out.fast" 2>"$out.err" || fail "monitor at 1 kHz: $(cat "$out.err")"
python3 - "$out.fast" <<'PY' || fail "the board's sample rate"
import json, sys
t = [json.loads(l)["t_s"] for l in open(sys.argv[1])]
steps = sorted(round((b - a) * 1000) for a, b in zip(t, t[1:]))
median = steps[len(steps) // 2]
assert median == 1, f"readings {median} ms apart (1 expected at 1 kHz): {steps[:5]}...{steps[-5:]}"
print(f"1 kHz: {len(t)} readings, median step {median} ms, longest {steps[-1]} ms", file=sys.stderr)
PY

# Readings through the weighing scenario the board runs (weight-sequence,
# seed 1): 60 at 5 Hz, none dropped, and every stable reading taken once
# the load has been unchanged for 1 s within 3 sigma of the simulated
# truth (the truth's schedule, from `elastica simulate` of the same
# scenario, does not depend on the board's sample rate).
"$elastica" simulate --scenario weight-sequence --seed 1 --duration-s 30 --out "$out.trace.csv" >/dev/null
"$elastica" monitor --port "$port" --count 60 --rate 5 --json --unit N >"$out.mon" 2>"$out.err" || fail "monitor: $(cat "$out.err")"
grep -q '60 readings, 0 dropped' "$out.err" || fail "monitor summary: $(cat "$out.err")"
python3 - "$out.trace.csv" "$out.mon" <<'PY' || fail "readings against the truth"
import bisect, csv, json, sys
trace = [r for r in csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#"))]
ts = [float(r["t_s"]) for r in trace]
p2 = [float(r["true_p2_n"]) for r in trace]
def truth(t):
    return p2[max(0, min(bisect.bisect_right(ts, t) - 1, len(p2) - 1))]
rows = [json.loads(l) for l in open(sys.argv[2])]
checked = 0
for r in rows:
    t = r["t_s"]
    if r["stable"] and t >= 1.0 and truth(t) == truth(t - 1.0):
        z = (r["p2_n"] - truth(t)) / r["sigma_n"]
        assert abs(z) <= 3.0, f"t {t} s: {r['p2_n']} N against {truth(t)} N ({z:.2f} sigma)"
        checked += 1
plateaus = {truth(r["t_s"]) for r in rows if r["stable"]}
assert checked >= 10 and len(plateaus) >= 4, (checked, plateaus)
print(f"{checked} settled readings on {len(plateaus)} weights within 3 sigma", file=sys.stderr)
PY

# MT-SICS on the same UART, as lab software speaks it: the serial number,
# the stable weight (6.3 N on the pan by now: 642 g at standard gravity),
# tare, clear the tare, zero.
sics() { "$elastica" sics --port "$port" --timeout-s 60 "$@"; }
r="$(sics I4)" || fail "I4: $r"
[ "$r" = 'I4 A "000000000E1A5386"' ] || fail "I4: $r"
r="$(sics S)" || fail "S: $r"
[[ "$r" =~ ^S\ S\ {1,10}(64[0-4])\ g$ ]] || fail "S (642 g expected): $r"
r="$(sics T)" || fail "T: $r"
[[ "$r" =~ ^T\ S\ {1,10}64[0-4]\ g$ ]] || fail "T: $r"
r="$(sics TAC)" || fail "TAC: $r"
[ "$r" = "TAC A" ] || fail "TAC: $r"
r="$(sics Z)" || fail "Z: $r"
[ "$r" = "Z A" ] || fail "Z: $r"
r="$(sics SI)" || fail "SI: $r"
[[ "$r" =~ ^S\ [SD]\ {1,10}-?[0-2]\ g$ ]] || fail "SI after Z: $r"

# Zero and tare need a stable reading, and zero restarts the stability
# window (1 simulated s, several wall seconds here): a few tries.
retry() { for _ in 1 2 3 4 5 6 7 8 9 10; do "$@" >/dev/null 2>&1 && return 0; sleep 1; done; "$@"; }
retry "$elastica" zero --port "$port" || fail "zero"
retry "$elastica" tare --port "$port" || fail "tare"
st="$("$elastica" status --port "$port" --json)"
grep -q 'zeroed' <<<"$st" && grep -q 'tared' <<<"$st" || fail "status after zero and tare: $st"
"$elastica" config set --port "$port" scale_interval_n 0.02 >/dev/null || fail "config set"
got="$("$elastica" config get --port "$port" scale_interval_n --json)"
grep -q '"value":0.02' <<<"$got" || fail "config get: $got"
# Guidance back to balance rides with the readings: the held force, the
# sleeve's 2 N limit and where the balance is (once the tables of the new
# configuration stand: a few tries).
for _ in $(seq 20); do
    "$elastica" monitor --port "$port" --count 5 --rate 5 --json --unit N >"$out.g" 2>"$out.err" || fail "monitor guidance: $(cat "$out.err")"
    grep -q '"held_n":-\?[0-9]' "$out.g" && break
done
python3 - "$out.g" <<'PY' || fail "guidance: $(cat "$out.g")"
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
g = [r for r in rows if r["held_n"] is not None]
assert g, rows
for r in g:
    assert r["limit_n"] == 2.0 and abs(r["held_n"]) < 2.0, r
    assert r["to_balance_m"] is not None and abs(r["to_balance_m"]) < 0.5, r
PY
# Homing: an instrument set to home says it is not homed and gives no
# weight; home is refused with the rod mid-travel (its left tip says so);
# set back to count from start, it is homed again.
"$elastica" config set --port "$port" homing 1 >/dev/null || fail "config set homing"
st="$("$elastica" status --port "$port" --json)"
grep -q '"homed":"no' <<<"$st" || fail "not homed after homing 1: $st"
refused=""
for _ in $(seq 20); do
    msg="$("$elastica" home --port "$port" 2>&1)" && fail "home mid-travel accepted: $msg"
    if grep -q "is not against the .* end stop" <<<"$msg"; then refused=yes; break; fi
    sleep 1 # the tables of the new configuration are still being built
done
[ -n "$refused" ] || fail "home: $msg"
"$elastica" config set --port "$port" homing 0 >/dev/null || fail "config set homing 0"
st="$("$elastica" status --port "$port" --json)"
grep -q '"homed":"yes"' <<<"$st" || fail "homed with homing 0: $st"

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
rm -f "$out.err" "$out.cal.toml" "$out.back.toml" "$out.trace.csv" "$out.mon" "$out.g"

# The image's f64 routines (libgcc's, firmware/build.rs) against the
# host's IEEE-754 arithmetic, bit for bit: one digest of 20,000 operand
# pairs, awkward ones first (the board's `floats` binary).
(cd "$here/boards/qemu-an386" && cargo build -q --release --bin floats)
board_digest="$(timeout 120 qemu-system-arm -machine mps2-an386 -icount shift=0 -display none \
    -monitor none -serial stdio -semihosting \
    -kernel "$here/boards/qemu-an386/target/thumbv7em-none-eabihf/release/floats" | tr -d '\r')"
host_digest="$(cd "$here" && cargo run -q --release -p elastica-tests --bin float_digest)"
[ "$board_digest" = "$host_digest" ] || fail "f64 arithmetic on the board ($board_digest) differs from the host's ($host_digest)"
echo "qemu end-to-end: ok (identify, 1 kHz, 60 readings through the weighing scenario, MT-SICS I4 S T TAC Z SI, zero, tare, guidance, homing, config and calibration round trips, f64 routines bit for bit)"
