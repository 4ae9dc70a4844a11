#!/usr/bin/env bash
# Experiment 4, seed 004's formation restriction with our stack: three vehicles in a line along y,
# 2 m apart (v0 the master at y = 0, v1 at 2 m, v2 at 4 m), all in one lockstep run
# (flight-sitl --vehicles 3). They take off and settle; then the master follows a ground
# station's sinusoidal y reference y = A sin(w t) (A = 1 m) and each follower follows the
# master's position and velocity plus its offset, relayed over the short-range link
# (deploy/links/formation.yaml). Flown at several peak speeds v = A w; for each, the smallest
# distance between any two vehicles (PlantTruth). Prints a table and the speed at which the
# minimum separation drops below the safety distance (interpolated between the runs), and writes
# an SVG of minimum separation against peak speed.
# Usage: formation_speed.sh BUILD_DIR [OUT_SVG] [CONTROLLER] [SAFETY_M] [SPEEDS...]
set -euo pipefail
build=$(cd "$1" && pwd)
svg=${2:-$build/formation-speed.svg}
controller=${3:-lqr}
safety=${4:-1.5}
shift $(( $# < 4 ? $# : 4 ))
speeds=("$@")
[ ${#speeds[@]} -gt 0 ] || speeds=(0.5 1.0 1.5 2.0 2.5 3.0)
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/flight-formation.XXXXXX)
trap 'rm -rf "$work"' EXIT
amp=1.0
for v in "${speeds[@]}"; do
  period=$(python3 -c "import math; print(2 * math.pi * $amp / $v)")
  # Take-off and settle (4 s), then a period and a half of the sine.
  duration=$(python3 -c "print(4 + 1.5 * $period)")
  mkdir -p "$work/$v"
  "$build/bin/flight-sitl" --lockstep --quiet --seed 3 --controller "$controller" --vehicles 3 --spacing 2 \
    --safety-distance "$safety" --mission "$src/deploy/missions/follow_start.yaml" --follow \
    --ground-pattern sine --ground-speed 0 --ground-amplitude "$amp" --ground-period "$period" \
    --formation-link "$src/deploy/links/formation.yaml" --duration "$duration" \
    --run-dir "$work/$v" --json "$work/$v/summary.json" --plot "$work/$v/formation.svg" > "$work/$v/out.txt" 2>&1 || true
  [ -s "$work/$v/summary.json" ] || { echo "$v m/s: no summary; see:"; tail -20 "$work/$v/out.txt"; exit 1; }
  # Keep the plot of each run beside the summary plot.
  cp "$work/$v/formation.svg" "${svg%.svg}-$v.svg"
done
python3 - "$work" "$svg" "$safety" "${speeds[@]}" <<'PY'
import json, sys
work, svg, safety, speeds = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4:]
rows = []
print(f"safety distance {safety} m, spacing 2 m, amplitude 1 m")
print(f"{'peak v (m/s)':>12} {'min sep (m)':>11} {'at (s)':>7} {'pair':>6} {'< safety (s)':>12} {'follower rms (cm)':>17} {'ok':>4}")
for v in speeds:
    s = json.load(open(f"{work}/{v}/summary.json"))
    f = s["formation"]
    rms = max(x["tracking_rms_m"] for x in f["vehicles"][1:]) * 100
    rows.append((float(v), f["min_separation_m"]))
    print(f"{float(v):>12.2f} {f['min_separation_m']:>11.3f} {f['min_separation_t_s']:>7.2f} {f['min_separation_pair']:>6} "
          f"{f['below_safety_s']:>12.2f} {rms:>17.1f} {'yes' if s['ok'] else 'NO':>4}")
# Where the minimum separation first crosses the safety distance, linearly between two runs.
cross = None
for (v0, d0), (v1, d1) in zip(rows, rows[1:]):
    if d0 >= safety > d1:
        cross = v0 + (d0 - safety) / (d0 - d1) * (v1 - v0)
        break
if cross is None:
    print("the minimum separation does not cross the safety distance in this speed range")
else:
    print(f"minimum separation below {safety} m from a peak speed of {cross:.2f} m/s (seed 004: 1.4 m/s)")
W, H, L, R, T, B = 720, 360, 60, 20, 30, 40
vs = [v for v, _ in rows]; ds = [d for _, d in rows] + [safety, 2.0]
v0, v1, d0, d1 = min(vs), max(vs), 0.0, max(ds) * 1.05
X = lambda v: L + (v - v0) / (v1 - v0 if v1 > v0 else 1) * (W - L - R)
Y = lambda d: H - B - (d - d0) / (d1 - d0) * (H - T - B)
out = [f"<svg xmlns='http://www.w3.org/2000/svg' width='{W}' height='{H}' font-family='sans-serif' font-size='11'>",
       "<rect width='100%' height='100%' fill='white'/>",
       f"<text x='{W/2}' y='18' text-anchor='middle' font-size='13'>seed 004 formation: 3 vehicles 2 m apart, minimum separation against peak y speed</text>",
       f"<rect x='{L}' y='{T}' width='{W-L-R}' height='{H-T-B}' fill='none' stroke='#000'/>",
       f"<line x1='{L}' y1='{Y(safety):.1f}' x2='{W-R}' y2='{Y(safety):.1f}' stroke='#c0392b' stroke-dasharray='4 3'/>",
       f"<text x='{W-R-4}' y='{Y(safety)-4:.1f}' text-anchor='end' fill='#c0392b'>safety distance {safety} m</text>"]
for k in range(6):
    d = d0 + k * (d1 - d0) / 5
    out.append(f"<text x='{L-4}' y='{Y(d)+4:.1f}' text-anchor='end'>{d:.2f}</text>")
for v in vs:
    out.append(f"<text x='{X(v):.1f}' y='{H-B+14}' text-anchor='middle'>{v:.2f}</text>")
out.append(f"<text x='{W/2}' y='{H-6}' text-anchor='middle'>peak speed of the master's y reference (m/s); y: minimum separation (m)</text>")
out.append("<polyline fill='none' stroke='#2471a3' stroke-width='1.5' points='" + " ".join(f"{X(v):.1f},{Y(d):.1f}" for v, d in rows) + "'/>")
for v, d in rows:
    out.append(f"<circle cx='{X(v):.1f}' cy='{Y(d):.1f}' r='3' fill='#2471a3'/>")
if cross is not None:
    out.append(f"<line x1='{X(cross):.1f}' y1='{T}' x2='{X(cross):.1f}' y2='{H-B}' stroke='#888' stroke-dasharray='2 2'/>")
    out.append(f"<text x='{X(cross)+4:.1f}' y='{T+14}' fill='#555'>{cross:.2f} m/s</text>")
out.append("</svg>")
open(svg, "w").write("\n".join(out) + "\n")
print(f"plot: {svg} (each run: {svg[:-4]}-<speed>.svg)")
PY
