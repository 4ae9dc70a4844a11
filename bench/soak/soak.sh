#!/usr/bin/env bash
# Soak: real-time flights of the default mission, each recorded, while stress-ng loads the machine
# (--cpu 4 --vm 2 --io 2). Prints one row per flight and a closing line; the target is every
# flight complete with hover RMS < 2 cm and every published sample in its recording.
# Baseline first: one flight with the machine idle, so that the loaded rows have a yardstick from
# the same command. Usage: bench/soak/soak.sh BUILD_DIR [FLIGHTS] [OUT_DIR]
set -euo pipefail
build=$(cd "$1" && pwd); flights=${2:-10}; out=${3:-/tmp/flight-soak-$$}
sitl=$build/bin/flight-sitl
[ -x "$sitl" ] || { echo "soak: $sitl not built"; exit 2; }
command -v stress-ng > /dev/null || { echo "soak: stress-ng is not installed (deploy/install-deps.sh)"; exit 2; }
mkdir -p "$out"
stress_pid=
cleanup() { [ -n "$stress_pid" ] && kill "$stress_pid" 2> /dev/null; wait 2> /dev/null || true; }
trap cleanup EXIT

# One flight: its summary JSON and its recording; prints the row.
fly() {
  local tag=$1 dir="$out/$1"
  mkdir -p "$dir"
  local t0=$SECONDS
  "$sitl" --quiet --seed "$((100 + ${tag//[!0-9]/}))" --run-dir "$dir/run" --json "$dir/summary.json" \
    --record "$dir/flight.mcap" --timeout 240 > "$dir/out.txt" 2>&1 || true
  python3 - "$dir" "$tag" "$((SECONDS - t0))" << 'PY'
import json, sys, os
d, tag, wall = sys.argv[1], sys.argv[2], sys.argv[3]
try:
    s = json.load(open(os.path.join(d, "summary.json")))
except Exception as e:
    print(f"{tag:<8} {'no summary':<10}"); sys.exit(0)
hover = s.get("hover", {}).get("rms_m", float("nan")) * 100
loop = s.get("flightd", {})
rec = s.get("recording", {})
complete = rec.get("complete")
gaps = rec.get("gaps", "?")
res = "ok" if s.get("ok") else "FAILED"
why = "" if s.get("ok") else s.get("failure", "")[:60].replace("\n", " ")
print(f"{tag:<8} {res:<7} {hover:9.2f} {loop.get('overruns', '?'):>9} {loop.get('trigger_timeouts', '?'):>9} "
      f"{s.get('truth_samples', 0):>8} {str(complete):>9} {str(gaps):>6} {wall:>6}  {why}")
PY
}

printf '%-8s %-7s %9s %9s %9s %8s %9s %6s %6s  %s\n' flight result hover_cm overruns trig_tmo truth rec_full gaps wall_s why
fly idle0
stress-ng --cpu 4 --vm 2 --io 2 --timeout $((flights * 150))s > "$out/stress.log" 2>&1 &
stress_pid=$!
sleep 2
for i in $(seq 1 "$flights"); do fly "load$i"; done
cleanup
stress_pid=
python3 - "$out" "$flights" << 'PY'
import json, sys, os
out, n = sys.argv[1], int(sys.argv[2])
ok = good = full = 0
for i in range(1, n + 1):
    try:
        s = json.load(open(os.path.join(out, f"load{i}", "summary.json")))
    except Exception:
        continue
    ok += bool(s.get("ok"))
    good += bool(s.get("ok")) and s.get("hover", {}).get("rms_m", 1) < 0.02
    full += bool(s.get("recording", {}).get("complete"))
print(f"\nunder stress-ng --cpu 4 --vm 2 --io 2: {ok} of {n} complete, {good} of {n} with hover RMS < 2 cm, "
      f"{full} of {n} recordings complete; files in {out}")
PY
