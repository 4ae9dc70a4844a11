#!/usr/bin/env bash
# The lock-free handoffs between flightd's threads (lib/rt: TripleBuffer, SpscQueue) under
# ThreadSanitizer. x86 orders memory more strongly than C++ promises, so a missing acquire or
# release passes every stress test here and breaks on arm64; TSan checks the orders the code
# declares, not the ones the CPU happens to give. Their own two-thread stress tests are built
# with -fsanitize=thread and must run clean; then a copy with one release weakened to relaxed in
# each must be reported, so that a TSan that sees nothing cannot pass this test.
# Usage: tsan_lockfree.sh CXX SOURCE_DIR WORK_DIR
set -euo pipefail
cxx=$1 src=$2 work=$3
mkdir -p "$work/mutated/flight/rt"
export TSAN_OPTIONS="halt_on_error=1 exitcode=66 ${TSAN_OPTIONS:-}"
build() {  # OUT TEST_SOURCE [EXTRA_INCLUDE]
  "$cxx" -std=c++20 -O1 -g -fsanitize=thread ${3:+-I"$3"} -I"$src/lib/rt/include" "$2" -o "$1" -lgtest -lgtest_main -pthread
}
status=0
for t in spsc_queue triple_buffer; do
  build "$work/$t" "$src/tests/unit/${t}_test.cpp"
  if "$work/$t" > "$work/$t.log" 2>&1; then
    echo "tsan: $t clean ($(grep -c '^\[       OK \]' "$work/$t.log") tests)"
  else
    echo "tsan: $t FAILED under ThreadSanitizer:"; cat "$work/$t.log"; status=1
  fi
done
# The same tests against a copy of the header with the publishing store weakened.
sed 's/head_.store(head + 1, std::memory_order_release)/head_.store(head + 1, std::memory_order_relaxed)/' \
  "$src/lib/rt/include/flight/rt/spsc_queue.hpp" > "$work/mutated/flight/rt/spsc_queue.hpp"
sed 's/middle_.exchange(static_cast<uint8_t>(back_ | kFresh), std::memory_order_acq_rel)/middle_.exchange(static_cast<uint8_t>(back_ | kFresh), std::memory_order_relaxed)/' \
  "$src/lib/rt/include/flight/rt/triple_buffer.hpp" > "$work/mutated/flight/rt/triple_buffer.hpp"
for t in spsc_queue triple_buffer; do
  if cmp -s "$src/lib/rt/include/flight/rt/$t.hpp" "$work/mutated/flight/rt/$t.hpp"; then
    echo "tsan: the mutation of $t.hpp no longer applies (the line changed): update this script"; status=1; continue
  fi
  build "$work/${t}_mutated" "$src/tests/unit/${t}_test.cpp" "$work/mutated"
  if "$work/${t}_mutated" > "$work/${t}_mutated.log" 2>&1; then
    echo "tsan: a relaxed publish in $t went unreported: ThreadSanitizer is not checking"; status=1
  elif grep -q "ThreadSanitizer: data race" "$work/${t}_mutated.log"; then
    echo "tsan: a relaxed publish in $t is reported as a data race, as it must be"
  else
    echo "tsan: $t with a relaxed publish failed, but not with a data race:"; tail -20 "$work/${t}_mutated.log"; status=1
  fi
done
exit $status
