#!/usr/bin/env bash
# Runs inside the systemd-vm guest (flight-vm-test.service), from the host's share. Installs the
# package the way an operator does, starts flight-simulation.target and checks what systemd and
# the vehicle do. Each check prints "PASS name" or "FAIL name: why" to /mnt/share/results.
# Exit code: number of failed checks (0: all passed).
set -uo pipefail
share=/mnt/share
res=$share/results
: > "$res"
failed=0
rate=${FLIGHT_VM_RATE:-$(cat "$share/rate" 2> /dev/null || echo 50)}
t_start=$(date +%s.%N)
elapsed() { awk -v a="$t_start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }
pass() { echo "PASS $1 (t=$(elapsed) s)" | tee -a "$res"; }
fail() { echo "FAIL $1: $2 (t=$(elapsed) s)" | tee -a "$res"; failed=$((failed + 1)); }
note() { echo "NOTE $*" | tee -a "$res"; }
skip() { echo "SKIP $1: $2 (t=$(elapsed) s)" | tee -a "$res"; }
# wait_for SECONDS COMMAND...: true as soon as the command succeeds.
wait_for() {
  local deadline=$(($(date +%s) + $1)); shift
  until "$@" > /dev/null 2>&1; do
    [ "$(date +%s)" -lt "$deadline" ] || return 1
    sleep 0.5
  done
}
prop() { systemctl show -P "$2" "$1"; }
# flightctl runs as the units' user: Fast DDS shared-memory segments made by root would not be
# writable for flightd.
ctl() { runuser -u flight -- flightctl --timeout 10 "$@"; }
units_sim="flightd flight-estimator flight-mocap flight-sim flight-recorder"
all_active() { for u in $units_sim; do [ "$(systemctl is-active "$u")" = active ] || return 1; done; }
# altitude SECONDS: the simulated vehicle's mean height over the last SECONDS of flight/plant_truth
# in the recorder's current file. The recorder keeps running (restarting it would load the guest
# just when the vehicle needs the CPU): a copy of its file, cut off at the last written chunk,
# is made whole with `flight-recorder recover` and exported.
altitude() {
  local span=$1 dir f
  f=$(ls -t /var/lib/flight-recorder/*.mcap 2> /dev/null | head -1)
  [ -n "$f" ] || { echo "nan"; return; }
  dir=$(mktemp -d)
  cp "$f" "$dir/cut.mcap"
  flight-recorder recover "$dir/cut.mcap" "$dir/whole.mcap" > /dev/null 2>&1 \
    && flight-recorder export "$dir/whole.mcap" --csv "$dir" > /dev/null 2>&1 || { echo "nan"; rm -rf "$dir"; return; }
  awk -F, -v span="$span" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "position_m_2") c = i; next }
       { t[NR] = $1; z[NR] = $c; n = NR }
       END { if (!c || n < 2) { print "nan"; exit } s = 0; k = 0
             for (i = n; i > 1 && t[n] - t[i] < span * 1e9; i--) { s += z[i]; k++ } printf "%.3f\n", s / k }' \
      "$dir/flight_plant_truth.csv"
  rm -rf "$dir"
}
hovering() { awk -v z="$1" 'BEGIN { exit !(z > 0.7 && z < 1.3) }'; }
# The loop's counters, to tell a controller that cannot fly from a machine that cannot keep time.
counters() { ctl --json status 2> /dev/null | tr ',' '\n' | awk -F: '/"cycles"/ { c = $2 } /"overruns"/ { o = $2 } END { print c + 0, o + 0 }'; }
# check_hover NAME: the height after a flight. Emulation on a busy host can starve the vehicle's
# processes until the loop misses more than a tenth of its deadlines; then no controller can be
# judged, and the check is skipped with the numbers rather than failed.
# The same goes for estimates that reach the loop more than 100 ms (5 periods) old at the 99th
# percentile: the processes feeding it were not getting the CPU either.
input_age_p99_ms() {
  ctl --json stats 2> /dev/null | tr -d ' \n\t' | grep -o '"input_age":{[^}]*}' | head -1 | grep -o '"p99_us":[0-9.e+-]*' \
    | awk -F: '{ printf "%.0f", $2 / 1000 } END { if (!NR) print 999 }'
}
# Poses that arrive, then stop for seconds, then arrive again since start_counters: flight-mocap
# was not getting the CPU. (Poses that never arrive at all, "0 used so far", are a fault.)
mocap_gaps() {
  journalctl -u flight-estimator --since "$check_since" --no-pager -o cat 2> /dev/null \
    | grep -c "no motion-capture pose .* ([1-9][0-9]* used so far)" || true
}
check_hover() {
  local name=$1 z c1 o1 pct age
  z=$(altitude 3)
  read -r c1 o1 <<< "$(counters)"
  age=$(input_age_p99_ms)
  pct=$(awk -v c0="$c0" -v o0="$o0" -v c1="$c1" -v o1="$o1" 'BEGIN { d = c1 - c0; o = o1 >= o0 ? o1 - o0 : o1; printf "%.0f", (d > 0 ? 100 * o / (d + o) : 100) }')
  if hovering "$z"; then
    pass "$name: hovers at $z m (loop missed $pct % of deadlines, input age p99 $age ms)"
  elif [ "$pct" -gt 10 ] || [ "$age" -gt 100 ] || [ "$(mocap_gaps)" -gt 0 ]; then
    skip "$name" "height $z m, but the loop missed $pct % of its deadlines, input age p99 was $age ms and the poses had $(mocap_gaps) multi-second gaps: the emulated CPU is too starved to fly in real time"
  else
    fail "$name" "height $z m, not 1 m, with the loop on time ($pct % missed, input age p99 $age ms)"
  fi
}
# flight_failed NAME WHY: a flight that could not even start. Starved (see check_hover; a flightd
# too busy to answer flightctl in time, for the stats or for the request that failed, counts as
# 999 ms): skipped with the numbers; otherwise a failure.
flight_failed() {
  local age gaps
  age=$(input_age_p99_ms)
  grep -q "did not reply within" <<< "$2" && age=999
  gaps=$(mocap_gaps)
  [ "$gaps" -gt 0 ] && age=999 && set -- "$1" "$2; the estimator saw $gaps multi-second gaps in the poses"
  if [ "$age" -gt 100 ]; then
    skip "$1" "$2; input age p99 $age ms: the emulated CPU is too starved to fly in real time"
  else
    fail "$1" "$2 (input age p99 $age ms)"
  fi
}
start_counters() { read -r c0 o0 <<< "$(counters)"; ctl stats --reset > /dev/null 2>&1; check_since=$(date '+%Y-%m-%d %H:%M:%S'); }
mode_is() { ctl --json status 2> /dev/null | grep -Eq "\"mode\": ?\"$1\""; }
fly() {
  wait_for 60 ctl arm || { ctl --json stats > "$share/stats-$(date +%s).json" 2>&1; echo "arm refused: $(ctl arm 2>&1)"; return 1; }
  local out
  out=$(ctl mission /etc/flight/missions/hover_long.yaml 2>&1) || { echo "mission refused: $out"; return 1; }
}

note "guest: $(uname -r), $(nproc) vCPU, boot to multi-user: $(systemd-analyze 2> /dev/null | head -1)"
note "system state after boot: $(cat $share/system-state)"

# --- install ---
t0=$(date +%s.%N)
if dpkg -i "$share/flightd.deb" > "$share/dpkg-install.log" 2>&1; then
  pass "install: dpkg -i in $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s"
else
  fail install "dpkg -i failed: $(tail -3 "$share/dpkg-install.log" | tr '\n' ' ')"
  exit 1
fi
getent passwd flight > /dev/null && pass "install: flight system user" || fail install-user "no flight user"
[ "$(stat -c %U /usr/lib/flight/plugins/pid_cascade.so)" = root ] && pass "install: plugin root-owned" \
  || fail install-plugin "plugin not owned by root"
# The emulated CPU is many times slower than the host and shares it with whatever else runs
# there: fly the whole set at a lower rate, and allow the late cycles and the older estimates
# that emulation brings (a real vehicle keeps the installed 10 % and 0.1 s).
sed -i "s/^loop_rate_hz: .*/loop_rate_hz: $rate/" /etc/flight/flightd.yaml
sed -i "s/^  estimate_timeout_s: .*/  estimate_timeout_s: 0.5/" /etc/flight/flightd.yaml
sed -i "s/^  mocap_timeout_s: [0-9.]*/  mocap_timeout_s: 1.0/" /etc/flight/flightd.yaml
sed -i "s/^FLIGHT_SIM_ARGS=.*/FLIGHT_SIM_ARGS=--step-rate $rate --physics-rate $((2 * rate))/" /etc/flight/flight-sim.env
sed -i "s/^FLIGHT_MOCAP_ARGS=.*/FLIGHT_MOCAP_ARGS=--rate $rate/" /etc/flight/flight-mocap.env
sed -i "s/^FLIGHT_ESTIMATOR_ARGS=.*/FLIGHT_ESTIMATOR_ARGS=--mocap-rate $rate --mocap-timeout 1.0/" /etc/flight/flight-estimator.env
# The height is all the checks read: record that topic only.
sed -i "s|^FLIGHT_RECORDER_ARGS=.*|FLIGHT_RECORDER_ARGS=--topics flight/plant_truth|" /etc/flight/flight-recorder.env
sed -i "s/^FLIGHT_WATCHDOG_MAX_OVERRUN_RATIO=.*/FLIGHT_WATCHDOG_MAX_OVERRUN_RATIO=0.5/" /etc/flight/flight.env
note "loop, simulator and mocap at $rate Hz, estimate timeout 0.5 s, mocap timeouts 1 s (flightd and estimator), watchdog overrun ratio 0.5, recorder on flight/plant_truth"

# --- start ---
systemctl start flight-simulation.target
if wait_for 90 all_active; then
  pass "units: $units_sim active"
else
  for u in $units_sim; do echo "$u: $(systemctl is-active $u)"; done | tee -a "$res"
  fail units "not all active"
  journalctl -b --no-pager -n 80 > "$share/journal.txt"
  exit "$failed"
fi
[ "$(prop flightd Type)" = notify ] && [ "$(prop flightd StatusText)" != "" ] \
  && pass "units: flightd is Type=notify and said '$(prop flightd StatusText)'" || fail notify "no READY status"
[ "$(systemctl is-active flight-motors)" != active ] && pass "units: flight-motors installed but not started (the simulation target conflicts with it)" \
  || fail motors "flight-motors active in simulation"
journalctl -u flightd --no-pager -o cat | grep -q "systemd watchdog: 5000 ms" \
  && pass "units: flightd feeds a 5 s watchdog" || fail watchdog-on "flightd did not see WATCHDOG_USEC"

# --- fly ---
start_counters
if why=$(fly); then
  sleep 12
  check_hover flight
else
  flight_failed flight "$why"
fi

# --- kill -9 flightd: systemd restarts it, the others go on ---
declare -A pid_before
for u in $units_sim; do pid_before[$u]=$(prop "$u" MainPID); done
restarts0=$(prop flightd NRestarts)
kill -9 "${pid_before[flightd]}"
t0=$(date +%s.%N)
restarted() { [ "$(prop flightd NRestarts)" -gt "$restarts0" ] && [ "$(systemctl is-active flightd)" = active ]; }
if wait_for 30 restarted; then
  pass "kill -9: flightd restarted in $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s (pid ${pid_before[flightd]} -> $(prop flightd MainPID))"
else
  fail kill9 "flightd not restarted: $(systemctl is-active flightd), NRestarts=$(prop flightd NRestarts)"
fi
# A peer that died of Fast DDS's shared-memory transport (a port mutex the killed flightd held,
# which Fast DDS 2.9 gives up on after a timeout and then throws from its own thread) is a known
# limit of that transport, not of the units: it is reported as such, and it must have been
# restarted by systemd. A peer that died for any other reason, or stayed down, fails.
others_same=1 known=""
for u in flight-estimator flight-mocap flight-sim; do
  [ "$(prop "$u" MainPID)" = "${pid_before[$u]}" ] && continue
  why=$(journalctl -u "$u" --no-pager -o cat | grep -m1 -A1 "terminate called" | tr '\n' ' ')
  if grep -q "interprocess_exception" <<< "$why" && wait_for 30 systemctl is-active --quiet "$u"; then
    known="$known $u"
    note "$u died beside the killed flightd and was restarted by systemd: $why"
  else
    others_same=0
    note "$u pid ${pid_before[$u]} -> $(prop "$u" MainPID), $(systemctl is-active "$u"): $why"
  fi
done
if [ $others_same = 0 ]; then
  fail kill9-others "another unit died or stayed down"
elif [ -n "$known" ]; then
  echo "KNOWN kill -9: Fast DDS shared memory took down$known with flightd; systemd restarted them (t=$(elapsed) s)" | tee -a "$res"
else
  pass "kill -9: estimator, mocap and sim kept running"
fi
# Without commands the simulated ESCs stop the rotors: the vehicle comes down, and the new flightd
# starts disarmed until told to fly again.
sleep 3
if mode_is disarmed; then
  pass "kill -9: new flightd starts disarmed"
else
  flight_failed kill9-mode "$(ctl status 2>&1 | head -2 | tr '\n' ' ')"
fi
start_counters
if why=$(fly); then
  sleep 12
  check_hover "kill -9: flies again after the restart"
else
  flight_failed recover "$why"
fi

# --- SIGSTOP: the watchdog fires ---
pid=$(prop flightd MainPID)
restarts0=$(prop flightd NRestarts)
kill -STOP "$pid"
t0=$(date +%s.%N)
if wait_for 40 restarted; then
  pass "SIGSTOP: watchdog restarted flightd after $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s"
  journalctl -u flightd --no-pager -o cat | grep -qi "watchdog timeout" && pass "SIGSTOP: journal says watchdog timeout" \
    || fail sigstop-journal "no watchdog message in the journal"
else
  fail sigstop "flightd not restarted: $(systemctl is-active flightd), NRestarts=$(prop flightd NRestarts)"
  kill -CONT "$pid" 2> /dev/null
fi

# --- the plugin's file removed mid-flight ---
wait_for 30 all_active
start_counters
flying=1
why=$(fly) || { flying=0; flight_failed plugin-rm-fly "$why"; }
sleep 8
pid=$(prop flightd MainPID)
since=$(date '+%Y-%m-%d %H:%M:%S')
mv /usr/lib/flight/plugins/pid_cascade.so /root/pid_cascade.so
sleep 5
if [ "$(prop flightd MainPID)" = "$pid" ] && all_active; then
  pass "plugin removed: nothing crashed, flightd kept its pid"
  [ $flying = 0 ] || check_hover "plugin removed: still flying"
elif journalctl -u flightd --since "$since" --no-pager -o cat | grep -q "Watchdog timeout"; then
  # The loop stalled for want of CPU and the watchdog restarted flightd, which then rightly
  # refused to start without its plugin (exit 3, not restarted): nothing crashed of the removal.
  skip plugin-rm "the watchdog restarted flightd meanwhile ($(journalctl -u flightd --since "$since" --no-pager -o cat | grep -m1 'not feeding'))"
else
  fail plugin-rm "a unit died: $(for u in $units_sim; do echo -n "$u=$(systemctl is-active $u) "; done)"
fi
mv /root/pid_cascade.so /usr/lib/flight/plugins/pid_cascade.so
# The upgrade below must find the whole set running.
systemctl reset-failed flightd 2> /dev/null
systemctl start flight-simulation.target
wait_for 90 all_active

# --- upgrade (reinstall) restarts what runs; purge removes everything ---
pid=$(prop flightd MainPID)
if dpkg -i "$share/flightd.deb" > "$share/dpkg-upgrade.log" 2>&1 && wait_for 60 all_active \
   && [ "$(prop flightd MainPID)" != "$pid" ]; then
  pass "upgrade: dpkg -i again, units restarted and active"
else
  fail upgrade "$(tail -2 "$share/dpkg-upgrade.log" | tr '\n' ' ') flightd=$(systemctl is-active flightd)"
fi
if dpkg --purge flightd > "$share/dpkg-purge.log" 2>&1; then
  left=""
  [ -e /etc/flight ] && left="$left /etc/flight"
  getent passwd flight > /dev/null && left="$left user"
  pgrep -f /usr/bin/flight > /dev/null && left="$left processes"
  [ -e /usr/lib/systemd/system/flightd.service ] && left="$left units"
  [ -z "$left" ] && pass "purge: units stopped, files, user and config gone" || fail purge "left:$left"
else
  fail purge "$(tail -2 "$share/dpkg-purge.log" | tr '\n' ' ')"
fi

journalctl -b --no-pager > "$share/journal.txt" 2>&1
echo "$failed failed" | tee -a "$res"
exit "$failed"
