#!/usr/bin/env bash
# Reports a firmware image's flash and static RAM use against a budget and
# fails when either is over. Flash = text + data (the initial values of
# .data live in flash); RAM = data + bss (statics; the stack comes on top).
# Usage: tools/size-budget.sh ELF FLASH_BUDGET_BYTES RAM_BUDGET_BYTES
set -euo pipefail
elf="$1"; flash_budget="$2"; ram_budget="$3"
read -r text data bss < <(size "$elf" | awk 'NR == 2 { print $1, $2, $3 }')
flash=$((text + data)); ram=$((data + bss))
printf '%s\n  flash %7d bytes of %7d (%d %%)\n  RAM   %7d bytes of %7d (%d %%), static; stack not included\n' \
    "$(basename "$elf")" "$flash" "$flash_budget" $((100 * flash / flash_budget)) \
    "$ram" "$ram_budget" $((100 * ram / ram_budget))
[ "$flash" -le "$flash_budget" ] || { echo "FAIL: flash over budget" >&2; exit 1; }
[ "$ram" -le "$ram_budget" ] || { echo "FAIL: RAM over budget" >&2; exit 1; }
