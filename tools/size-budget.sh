#!/usr/bin/env bash
# Reports a firmware image's flash and RAM use against the budgets and
# fails when either is over. Flash = text + data (the initial values of
# .data live in flash); RAM = data + bss (statics) + the stack's peak when
# given (tools/qemu/ticks.sh measures it, --stack-out).
# Usage: tools/size-budget.sh ELF FLASH_BUDGET_BYTES RAM_BUDGET_BYTES [STACK_BYTES]
# The budgets are set once, in .ci/run (FLASH_BUDGET, RAM_BUDGET).
set -euo pipefail
elf="$1"; flash_budget="$2"; ram_budget="$3"; stack="${4:-}"
read -r text data bss < <(size "$elf" | awk 'NR == 2 { print $1, $2, $3 }')
flash=$((text + data)); statics=$((data + bss))
if [ -n "$stack" ]; then
    ram=$((statics + stack)); what="static $statics + stack peak $stack"
else
    ram=$statics; what="static; stack not included"
fi
printf '%s\n  flash %7d bytes of %7d (%d %%)\n  RAM   %7d bytes of %7d (%d %%): %s\n' \
    "$(basename "$elf")" "$flash" "$flash_budget" $((100 * flash / flash_budget)) \
    "$ram" "$ram_budget" $((100 * ram / ram_budget)) "$what"
[ "$flash" -le "$flash_budget" ] || { echo "FAIL: flash over budget" >&2; exit 1; }
[ "$ram" -le "$ram_budget" ] || { echo "FAIL: RAM over budget" >&2; exit 1; }
