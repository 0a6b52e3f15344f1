#!/usr/bin/env bash
# Leak check of the FMI C ABI: builds examples/lifecycle_cycles in release and runs it under
# valgrind memcheck. Fails if valgrind reports any error, or if the LEAK SUMMARY shows bytes
# "definitely lost" or "indirectly lost" (possibly/still reachable are reported, not failed:
# the Rust runtime and libloading keep some allocations until exit).
# Usage: scripts/valgrind_cycles.sh [cycles] [--leak]   (default 1000; --leak must FAIL)
set -euo pipefail
cd "$(dirname "$0")/.."
CYCLES="${1:-1000}"
shift || true   # further arguments go to the example (e.g. --leak to self-test this script)
CARGO="${CARGO:-cargo}"

"$CARGO" build --release --lib --example lifecycle_cycles
EXE=target/release/examples/lifecycle_cycles
LIB=target/release/libtsfuzzy_fmu.so
test -x "$EXE" && test -f "$LIB"

LOG="$(mktemp -t valgrind_cycles.XXXXXX.log)"
START=$(date +%s.%N)
set +e
valgrind \
    --leak-check=full \
    --errors-for-leak-kinds=definite,indirect \
    --show-leak-kinds=definite,indirect \
    --error-exitcode=1 \
    --log-file="$LOG" \
    "$EXE" "$CYCLES" "$@"
RC=$?
set -e
END=$(date +%s.%N)

echo "---- valgrind ($LOG)"
sed -n '/HEAP SUMMARY/,$p' "$LOG"
printf 'wall time: %.1f s\n' "$(echo "$END - $START" | bc)"

lost() { # bytes for "definitely lost" / "indirectly lost"; 0 if the line is absent
    local n
    n=$(grep -E "==[0-9]+==\s+$1:" "$LOG" | tail -1 | sed -E 's/.*: *([0-9,]+) bytes.*/\1/' | tr -d ,)
    echo "${n:-0}"
}
DEF=$(lost "definitely lost")
IND=$(lost "indirectly lost")
if ! grep -q "LEAK SUMMARY\|All heap blocks were freed" "$LOG"; then
    echo "FAIL: no leak summary in the valgrind log"; exit 1
fi
if [ "$RC" -ne 0 ]; then
    echo "FAIL: valgrind/example exit code $RC"; exit 1
fi
if [ "$DEF" != "0" ] || [ "$IND" != "0" ]; then
    echo "FAIL: definitely lost $DEF bytes, indirectly lost $IND bytes"; exit 1
fi
echo "OK: definitely lost $DEF bytes, indirectly lost $IND bytes"
