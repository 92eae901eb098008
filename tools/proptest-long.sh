#!/usr/bin/env bash
# The long randomised property run: run it before resolving any
# physics or pipeline issue. CI runs every property test on one pinned seed
# (PROPTEST_RNG_SEED in .ci/run), so that a change cannot fail CI on a case
# it did not cause; this run draws a fresh seed per round instead.
#
#   tools/proptest-long.sh [ROUNDS]     # default 20 rounds
#
# Each round runs every property test of core, proto, the firmware and the
# simulator in release mode with its own random seed. A failure prints the
# seed that found it; proptest keeps the shrunk case in the test's
# .proptest-regressions file, which every later run replays first: commit
# it with the fix (and, for a physics case, a named regression test).
set -euo pipefail
cd "$(dirname "$0")/.."
rounds="${1:-20}"
log="$(mktemp)"
for i in $(seq 1 "$rounds"); do
    seed=$(od -An -N8 -tu8 /dev/urandom | tr -d ' ')
    echo "== round $i/$rounds: PROPTEST_RNG_SEED=$seed"
    if ! PROPTEST_RNG_SEED="$seed" cargo test --release -q \
        -p elastica-core -p elastica-proto -p elastica-firmware -p elastica-sim >"$log" 2>&1; then
        grep -E "FAILED|panicked|minimal failing|Test failed" "$log" | head -n 40
        echo "failed with PROPTEST_RNG_SEED=$seed (full log: $log)"
        exit 1
    fi
    grep -cE "^test result: ok" "$log" | sed 's/^/   test binaries passed: /'
done
rm -f "$log"
echo "all $rounds rounds passed"
