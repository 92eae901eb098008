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
# Which f64 routines the image links: libgcc's Thumb-2 assembly (the tick
# budget is measured with them) has __aeabi_dadd as an alias of __adddf3;
# compiler_builtins' portable ones (a build without arm-none-eabi-gcc,
# about 760 bytes larger and slower) have a wrapper of its own.
if command -v nm >/dev/null; then
    add=$(nm "$elf" | awk '$3 == "__aeabi_dadd" { print $1 }')
    adddf=$(nm "$elf" | awk '$3 == "__adddf3" { print $1 }')
    if [ -n "$add" ] && [ "$add" = "$adddf" ]; then
        echo "  f64 routines: libgcc's (as the tick budget is measured)"
    elif [ -n "$add" ]; then
        echo "  WARNING: f64 routines: compiler_builtins' (no arm-none-eabi-gcc at build time): slower than the tick budget was measured with" >&2
    fi
fi
[ "$flash" -le "$flash_budget" ] || { echo "FAIL: flash over budget" >&2; exit 1; }
[ "$ram" -le "$ram_budget" ] || { echo "FAIL: RAM over budget" >&2; exit 1; }
