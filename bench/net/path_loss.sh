#!/usr/bin/env bash
# Seed 004's path-loss run with our stack: the ground station (flight-ground) streams a sinusoidal
# reference moving away at 1.5 m/s from a vehicle that starts 875 m from it; the link's budget
# (18 dBm, -100 dBm, exponent 4) reaches 891 m. Flown twice in lockstep (pid_cascade, follow
# mode): flightd's setpoint_loss hold_last (keep flying the last reference, extrapolated: the
# naive behaviour) and hover (hold where the loss was noticed, then land). Prints distance from the
# station at the loss, at the end and at most, and flightd's events; writes a plot of distance
# against time (SVG) next to the table.
# Usage: path_loss.sh BUILD_DIR [OUT_SVG] [SPEED_MPS]
set -euo pipefail
build=$(cd "$1" && pwd)
svg=${2:-$build/path-loss.svg}
speed=${3:-1.5}
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/flight-path-loss.XXXXXX)
trap 'rm -rf "$work"' EXIT
for policy in hold_last hover; do
  mkdir -p "$work/$policy"
  "$build/bin/flight-sitl" --lockstep --quiet --seed 3 --mission "$src/deploy/missions/follow_start.yaml" \
    --follow --ground-link "$src/deploy/links/path_loss.yaml" --ground-pattern sine --ground-speed "$speed" \
    --setpoint-loss "$policy" --duration 40 --run-dir "$work/$policy" --json "$work/$policy/summary.json" \
    > "$work/$policy/out.txt" 2>&1 || true
  [ -s "$work/$policy/summary.json" ] || { echo "$policy: no summary; see:"; tail -20 "$work/$policy/out.txt"; exit 1; }
done
python3 - "$work" "$svg" <<'PY'
import json, sys
work, svg = sys.argv[1], sys.argv[2]
runs = {p: json.load(open(f"{work}/{p}/summary.json")) for p in ("hold_last", "hover")}
print(f"{'setpoint_loss':<14} {'at loss (m)':>11} {'final (m)':>10} {'max (m)':>9} {'landed':>7}  events")
for p, s in runs.items():
    g = s["ground"]
    landed = any("landed" in e["text"] for e in s["events"])
    keep = ("lost", "back", "landing", "disarmed", "following")
    ev = "; ".join(f"{e['t_s']:.1f} s {e['text']}" for e in s["events"] if any(k in e["text"] for k in keep))
    print(f"{p:<14} {g['distance_at_setpoint_loss_m']:>11.2f} {g['final_distance_m']:>10.2f} {g['max_distance_m']:>9.2f} {'yes' if landed else 'no':>7}  {ev}")
# Distance against time, both runs, the link's range as a line.
W, H, L, R, T, B = 720, 360, 60, 20, 30, 40
series = {p: s["ground"]["distance_series"] for p, s in runs.items()}
ts = [t for v in series.values() for t, _ in v]
ds = [d for v in series.values() for _, d in v] + [891.25]
t0, t1, d0, d1 = min(ts), max(ts), min(ds) - 1, max(ds) + 1
X = lambda t: L + (t - t0) / (t1 - t0) * (W - L - R)
Y = lambda d: H - B - (d - d0) / (d1 - d0) * (H - T - B)
colour = {"hold_last": "#c0392b", "hover": "#2471a3"}
out = [f"<svg xmlns='http://www.w3.org/2000/svg' width='{W}' height='{H}' font-family='sans-serif' font-size='11'>",
       f"<text x='{W/2}' y='18' text-anchor='middle' font-size='13'>seed 004 path loss: distance from the ground station</text>",
       f"<line x1='{L}' y1='{Y(891.25):.1f}' x2='{W-R}' y2='{Y(891.25):.1f}' stroke='#888' stroke-dasharray='4 3'/>",
       f"<text x='{W-R-4}' y='{Y(891.25)-4:.1f}' text-anchor='end' fill='#555'>link range 891 m</text>",
       f"<rect x='{L}' y='{T}' width='{W-L-R}' height='{H-T-B}' fill='none' stroke='#000'/>"]
for k in range(6):
    d = d0 + k * (d1 - d0) / 5
    out.append(f"<text x='{L-4}' y='{Y(d)+4:.1f}' text-anchor='end'>{d:.0f}</text>")
    t = t0 + k * (t1 - t0) / 5
    out.append(f"<text x='{X(t):.1f}' y='{H-B+14}' text-anchor='middle'>{t:.0f}</text>")
out.append(f"<text x='{W/2}' y='{H-6}' text-anchor='middle'>time since the mission started (s); y: distance (m)</text>")
for i, (p, v) in enumerate(series.items()):
    pts = " ".join(f"{X(t):.1f},{Y(d):.1f}" for t, d in v)
    out.append(f"<polyline fill='none' stroke='{colour[p]}' stroke-width='1.5' points='{pts}'/>")
    out.append(f"<text x='{L+10}' y='{T+16+14*i}' fill='{colour[p]}'>setpoint_loss: {p}</text>")
out.append("</svg>")
open(svg, "w").write("\n".join(out) + "\n")
print(f"plot: {svg}")
PY
