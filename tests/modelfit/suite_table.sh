#!/bin/bash
# The concealed-effect suite as a table: runs the synthetic flight-fit tests (each case a closed-loop
# flight with one hidden effect, or none) and prints, per case, how the flight hides the effect, what
# flight-fit named, every parameter as truth/fit, and the held-out improvement.
#   tests/modelfit/suite_table.sh [BUILD_DIR] [GTEST_FILTER]
# e.g. suite_table.sh build '*/weak_motor*' for a few cases. A full run takes several minutes.
# STACK=1 also runs the cases flown through the real stack in lockstep (modelfit_sitl_test: about
# ten more minutes), their rows named stack_*.
set -euo pipefail
build="${1:-build}"
filter="${2:-*OneEffect*:NoEffect*}"
bin="$build/bin/modelfit_diagnose_test"
[ -x "$bin" ] || { echo "no $bin: build the target modelfit_diagnose_test first" >&2; exit 2; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT
status=0
"$bin" --gtest_filter="$filter" >"$out" 2>&1 || status=$?
if [ "${STACK:-0}" = 1 ]; then
  stack="$build/bin/modelfit_sitl_test"
  [ -x "$stack" ] || { echo "no $stack: build the target modelfit_sitl_test first" >&2; exit 2; }
  "$stack" >>"$out" 2>&1 || status=$?
fi
printf "| %s | %s | %s | %s | %s |\n" "case" "concealment" "named" "parameter true/fit" "held-out improvement"
printf "|---|---|---|---|---|\n"
grep '^SUITE|' "$out" | while IFS='|' read -r _ name how named params improvement; do
  printf "| %s | %s | %s | %s | %s |\n" "$name" "$how" "$named" "${params% }" "$improvement"
done
# The verdict of the tests themselves: a row can look right and its case still fail a check.
passed=$(grep -c '^\[       OK \]' "$out" || true)
failed=$(grep -c '^\[  FAILED  \] .*(' "$out" || true)
echo
echo "tests: $passed passed, $failed failed"
grep '^\[  FAILED  \] .*(' "$out" || true
exit "$status"
