#!/bin/bash
# Diagnosis time and peak memory for 30, 60, 120 and 240 s recordings at 500 Hz, one after the other
# (never beside other work: the machine is shared). Usage: bench_modelfit.sh BUILD_DIR
set -euo pipefail
bin="${1:-build}/bin/modelfit_bench"
printf "%-10s %-9s %-12s %-13s %-10s %s\n" "flight_s" "samples" "diagnose_s" "peak_rss_MB" "x_realtime" "named"
for s in 30 60 120 240; do
  read -r sec n t mb named < <("$bin" "$s")
  printf "%-10s %-9s %-12s %-13s %-10s %s\n" "$sec" "$n" "$t" "$mb" "$(awk -v a="$t" -v b="$sec" 'BEGIN{printf "%.2f", a/b}')" "$named"
done
