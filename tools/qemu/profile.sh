#!/usr/bin/env bash
# Where a tick's instructions go: runs one scenario's feed on the emulated
# Cortex-M4F (as ticks.sh does) with the sampling profiler of the `ticks`
# binary (feature `profile`: a timer interrupt every 4,000 instructions
# records the program counter), and prints the functions that took the
# most samples, inlined frames folded into the function they are in.
#
#   tools/qemu/profile.sh homing                        # the whole run
#   tools/qemu/profile.sh homing --from 9400 --to 12000 --parts sample
#   tools/qemu/profile.sh step-load --rod stiff-coarse --top 40
#
# Needs llvm-nm (Debian: llvm) and python3. A sample is 4,000
# instructions.
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
board="$here/boards/qemu-an386"
rod=reference
top=25
from=0
to=4294967295
parts="bytes,sample,background"
sc=""
while [ $# -gt 0 ]; do
    case "$1" in
        --rod) rod="$2"; shift 2 ;;
        --from) from="$2"; shift 2 ;;
        --to) to="$2"; shift 2 ;;
        --parts) parts="$2"; shift 2 ;;
        --top) top="$2"; shift 2 ;;
        -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
        *) sc="$1"; shift ;;
    esac
done
[ -n "$sc" ] || { echo "usage: tools/qemu/profile.sh SCENARIO [--rod R] [--from MS] [--to MS] [--parts bytes,sample,background] [--top N]" >&2; exit 2; }
command -v llvm-nm >/dev/null || { echo "error: llvm-nm not found (apt-get install llvm)" >&2; exit 1; }
(cd "$here" && cargo build --release --quiet -p elastica-tests --bin feed)
# Its own target directory, with frame pointers (the handler walks their
# chain for the callers), so that the counting build stays as it is.
(cd "$board" && PROFILE_FROM_MS="$from" PROFILE_TO_MS="$to" PROFILE_PARTS="$parts" \
    CARGO_TARGET_DIR="$board/target/profile" \
    RUSTFLAGS="-C link-arg=-Tlink.x -C force-frame-pointers=yes" \
    cargo build --release --quiet --bin ticks --features profile)
elf="$board/target/profile/thumbv7em-none-eabihf/release/ticks"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$here/target/release/feed" "$sc" "$rod" --out "$work/feed.bin" 2>/dev/null
(cd "$work" && timeout 900 qemu-system-arm -machine mps2-an386 -icount shift=0 \
    -display none -monitor none -serial stdio -semihosting -kernel "$elf") \
    | tr -d '\r' > "$work/out.txt"
grep '^ticks' "$work/out.txt" | tr ' ' '\n' | paste - - | grep -E '^(ticks|mean|worst|over_budget)\s' | tr '\n' ' '; echo
n="$(grep -c '^pc ' "$work/out.txt" || true)"
echo "$n samples of 4,000 instructions"
# Each sample to the function it is in, by the symbol table; a sample in
# the soft-float routines (or memcpy) to the function that called them,
# by the link register.
llvm-nm -n --defined-only -C "$elf" > "$work/syms.txt"
python3 - "$work/syms.txt" "$work/out.txt" "$top" <<'PY'
import bisect, collections, re, sys
addr, name = [], []
for line in open(sys.argv[1]):
    f = line.rstrip("\n").split(" ", 2)
    if len(f) == 3 and f[1] in "tTwW":
        addr.append(int(f[0], 16) & ~1)
        name.append(re.sub(r"::h[0-9a-f]{16}$", "", f[2]))
def find(x):
    i = bisect.bisect_right(addr, x) - 1
    return name[i] if i >= 0 else "?"
leaf = re.compile(r"compiler_builtins|__aeabi|^__|^libm::|memcpy|memset|memmove")
count = collections.Counter()
inclusive = collections.Counter()
n = 0
for line in open(sys.argv[2]):
    if not line.startswith("pc "):
        continue
    _, pc, lr, *chain = line.split()
    f = find(int(pc, 16))
    if leaf.search(f):
        # Charged to the nearest caller that is not a leaf itself: the
        # link register, else the frame chain's return addresses.
        callers = [find((int(x, 16) & ~1) - 2) for x in [lr] + chain]
        owner = next((c for c in callers if not leaf.search(c) and c not in ("?", "__etext", "__stext")), "?")
        f = owner + "  <- " + re.sub(r"^compiler_builtins::float::\w+::", "", f)
    count[f] += 1
    n += 1
    # Inclusive: every function on the sample's chain, once.
    names = {find(int(pc, 16)), find((int(lr, 16) & ~1) - 2)}
    names |= {find((int(r, 16) & ~1) - 2) for r in chain}
    for g in names:
        inclusive[g] += 1
top = int(sys.argv[3])
print("self (a soft-float routine charged to its caller):")
for f, c in count.most_common(top):
    print(f"{c:6d} {100 * c / max(n, 1):5.1f}%  {f}")
print("inclusive (the function or its callees, by the frame-pointer chain):")
for f, c in inclusive.most_common(top):
    print(f"{c:6d} {100 * c / max(n, 1):5.1f}%  {f}")
PY
