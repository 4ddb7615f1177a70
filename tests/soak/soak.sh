#!/bin/bash
# The 10-minute real-time soak (docs/SOAK.md): the single-host experiment with its task looping
# (configs/solar_panel_soak.yaml) runs for SOAK_DURATION_S on loopback while the process's
# resident memory (VmRSS) is sampled every 5 s. At the end it prints and checks:
#   - the run ended cleanly: exit status 0, no fault in the summary, outcome stopped (--duration);
#   - memory is flat: mean RSS over the last minute minus mean RSS over the second minute
#     (after the first minute's warm-up: map filled, first loops, pools grown) below
#     SOAK_RSS_GROWTH_MAX_KB (2048: a leak of one allocation per 1 kHz cycle would add about
#     17 MB over nine minutes, one of 56 KB per loop about 2 MB; allocator noise is far less);
#   - at least one loop completed, nothing collided (loops, min true distance, max ee error shown);
#   - no line of the log at error or critical level;
# and reports the deadline misses per periodic node (checked only if SOAK_MAX_DEADLINE_MISSES is
# set: a shared machine misses deadlines that say nothing about the code).
#   tests/soak/soak.sh [BUILD_DIR] [SOURCE_DIR] [OUT_DIR]
# Environment: SOAK_DURATION_S (600), SOAK_RSS_GROWTH_MAX_KB (2048), SOAK_MAX_DEADLINE_MISSES,
# SOAK_PORT_BASE (47900; the simulator and driver take it and the next), SELFMOTION_DOMAIN (150),
# SOAK_PLOT (a PNG of RSS over time, drawn with gnuplot; default OUT_DIR/rss.png), SOAK_NICE (the
# process's niceness, default -10: on a shared machine the simulated plant's bus thread, at normal
# priority, is otherwise starved by other work until the joints' watchdog faults them; 0 to
# leave it; without root, nice warns and the run goes on at normal niceness).
# OUT_DIR/rss.csv also has the anonymous and file-backed parts of RSS, the process's CPU time and
# the machine's CPU pressure (/proc/pressure/cpu, some avg10), to tell a leak from a high-water
# mark and a deadline miss of the code from one of a busy machine.
# Exit 0 when every check passes, 1 otherwise, 2 on bad usage.
set -u
src=$(cd "${2:-$(dirname "$0")/../..}" && pwd)
build=$(cd "${1:-$src/build}" 2>/dev/null && pwd) || { echo "soak: no build dir '${1:-$src/build}'"; exit 2; }
out=${3:-$(mktemp -d /tmp/selfmotion_soak.XXXXXX)}
mkdir -p "$out" && out=$(cd "$out" && pwd)
bin=$build/bin/selfmotion
[ -x "$bin" ] || { echo "soak: no $bin (build the selfmotion target)"; exit 2; }
duration=${SOAK_DURATION_S:-600}
growth_max_kb=${SOAK_RSS_GROWTH_MAX_KB:-2048}
port=${SOAK_PORT_BASE:-47900}
plot=${SOAK_PLOT:-$out/rss.png}
export SELFMOTION_DOMAIN=${SELFMOTION_DOMAIN:-150}

graph=$src/configs/solar_panel_soak.yaml
cmd=("$bin" run "$graph" --duration "$duration" --summary "$out/summary.json"
     --set "sim.local_port=$port" --set "sim.peer_port=$((port + 1))"
     --set "driver.local_port=$((port + 1))" --set "driver.peer_port=$port"
     --set "recorder.output_dir=$out/recording")
nice_n=${SOAK_NICE:--10}
[ "$nice_n" != 0 ] && cmd=(nice -n "$nice_n" "${cmd[@]}")
echo "soak: ${cmd[*]}"
echo "soak: domain $SELFMOTION_DOMAIN, $duration s, output in $out"
"${cmd[@]}" >"$out/run.log" 2>&1 &
pid=$!
trap 'kill "$pid" 2>/dev/null' INT TERM

# RSS every 5 s, on a fixed grid from the start (a late sample does not shift the next ones).
echo "t_s,rss_kb,anon_kb,file_kb,cpu_s,cpu_pressure_pct" >"$out/rss.csv"
tick=$(getconf CLK_TCK)
t0=$(date +%s.%N)
k=0
while kill -0 "$pid" 2>/dev/null; do
  mem=$(awk '/^VmRSS:/ {r = $2} /^RssAnon:/ {a = $2} /^RssFile:/ {f = $2} END {if (r) print r "," a "," f}' \
    "/proc/$pid/status" 2>/dev/null)
  cpu=$(awk -v hz="$tick" '{sub(/^.*\) /, ""); printf "%.2f", ($12 + $13) / hz}' "/proc/$pid/stat" 2>/dev/null)
  psi=$(awk -F'[ =]' '/^some/ {print $3}' /proc/pressure/cpu 2>/dev/null)
  [ -n "$mem" ] && awk -v a="$(date +%s.%N)" -v b="$t0" -v m="$mem" -v c="$cpu" -v p="${psi:-nan}" \
    'BEGIN {printf "%.1f,%s,%s,%s\n", a - b, m, c, p}' >>"$out/rss.csv"
  k=$((k + 1))
  wait_s=$(awk -v b="$t0" -v k="$k" -v n="$(date +%s.%N)" 'BEGIN {d = b + 5 * k - n; printf "%.3f", (d > 0 ? d : 0)}')
  sleep "$wait_s"
done
wait "$pid"
rc=$?

if command -v gnuplot >/dev/null 2>&1 && [ "$(wc -l <"$out/rss.csv")" -gt 2 ]; then
  gnuplot <<GP 2>"$out/gnuplot.log" || echo "soak: gnuplot failed (see $out/gnuplot.log)"
set terminal pngcairo size 800,400 noenhanced font ",10"
set output "$plot"
set datafile separator ","
set key off
set grid
set xlabel "time since start (s)"
set ylabel "resident memory, VmRSS (MB)"
set title "selfmotion run configs/solar_panel_soak.yaml: RSS every 5 s"
plot "$out/rss.csv" every ::1 using 1:(\$2/1024.0) with linespoints pt 7 ps 0.4
GP
  [ -s "$plot" ] && echo "soak: RSS plot $plot"
fi

python3 - "$out" "$rc" "$duration" "$growth_max_kb" "${SOAK_MAX_DEADLINE_MISSES:-}" <<'PY'
import csv, json, re, sys
out, rc, duration, growth_max_kb, max_misses = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4]), sys.argv[5]
failures = []
def check(ok, what):
    print(("PASS  " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)

check(rc == 0, f"selfmotion run exit status {rc}")
try:
    s = json.load(open(f"{out}/summary.json"))
except (OSError, ValueError) as e:
    s = {}
    check(False, f"summary.json readable ({e})")
if s:
    check(not s.get("fault"), f"no fault in the summary ('{s.get('fault', '')}')")
    # A looping task is never done: --duration ends it.
    check(s.get("outcome") == "stopped", f"outcome stopped by --duration (got '{s.get('outcome')}')")

table = list(csv.DictReader(open(f"{out}/rss.csv")))
rows = [(float(r["t_s"]), int(r["rss_kb"])) for r in table]
warm = min(60.0, duration / 5)
first = [r for t, r in rows if warm <= t < 2 * warm]
last = [r for t, r in rows if t >= duration - warm]
if first and last:
    a, b = sum(first) / len(first), sum(last) / len(last)
    peak = max(r for _, r in rows)
    xs = [(t, r) for t, r in rows if t >= warm]
    n = len(xs)
    mt, mr = sum(t for t, _ in xs) / n, sum(r for _, r in xs) / n
    var = sum((t - mt) ** 2 for t, _ in xs)
    slope = sum((t - mt) * (r - mr) for t, r in xs) / var * 60 if var > 0 else 0.0
    print(f"RSS   {len(rows)} samples; mean {a / 1024:.1f} MB over {warm:.0f}-{2 * warm:.0f} s, "
          f"{b / 1024:.1f} MB over the last {warm:.0f} s, peak {peak / 1024:.1f} MB; "
          f"fit from {warm:.0f} s: {slope:+.1f} KB/min")
    def mean_of(key, window):
        v = [float(r[key]) for r in table if window(float(r["t_s"]))]
        return sum(v) / len(v) if v else float("nan")
    anon = mean_of("anon_kb", lambda t: t >= duration - warm) - mean_of("anon_kb", lambda t: warm <= t < 2 * warm)
    filed = mean_of("file_kb", lambda t: t >= duration - warm) - mean_of("file_kb", lambda t: warm <= t < 2 * warm)
    print(f"        of which anonymous {anon:+.0f} KB, file-backed {filed:+.0f} KB")
    check(b - a < growth_max_kb, f"RSS growth {b - a:+.0f} KB < {growth_max_kb:.0f} KB")
    cpu = [float(r["cpu_s"]) for r in table if r["cpu_s"]]
    psi = [float(r["cpu_pressure_pct"]) for r in table if r["cpu_pressure_pct"] not in ("", "nan")]
    if len(cpu) > 1 and rows[-1][0] > 0:
        print(f"CPU   the run used {cpu[-1] / rows[-1][0]:.2f} cores on average"
              + (f"; machine CPU pressure (some, avg10) mean {sum(psi) / len(psi):.0f} %, max {max(psi):.0f} %"
                 if psi else ""))
else:
    check(False, f"RSS sampled in both windows ({len(first)} and {len(last)} samples)")

if s:
    total = s.get("deadline_misses")
    print(f"MISS  deadline misses: {total} in total")
    for node in s.get("nodes", []):
        print(f"        {node['name']:<11} {node['deadline_misses']:>7} misses in {node['steps']:>8} steps, "
              f"longest step {node['step_time_max_s'] * 1e3:.2f} ms")
    if max_misses:
        check(total is not None and total <= int(max_misses), f"deadline misses {total} <= {max_misses}")
    loops = s.get("loops_completed", 0)
    expected = int((duration - 2.0) // 16.0)
    print(f"TASK  loops completed: {loops} (without holds: {expected}); "
          f"min true distance {s.get('min_distance_m', float('nan')) * 1e3:.1f} mm "
          f"(first loop {s.get('loop_min_distance_first_m', float('nan')) * 1e3:.1f}, "
          f"last {s.get('loop_min_distance_last_m', float('nan')) * 1e3:.1f}); "
          f"max ee error {s.get('max_ee_error_m', float('nan')) * 1e3:.3f} mm "
          f"(first loop {s.get('loop_max_ee_error_first_m', float('nan')) * 1e3:.3f}, "
          f"last {s.get('loop_max_ee_error_last_m', float('nan')) * 1e3:.3f}); "
          f"safe-hold cycles {s.get('safe_hold_cycles')}, emergency cycles {s.get('emergency_cycles')}")
    check(loops >= 1, f"{loops} loop(s) completed (>= 1)")
    check(s.get("collided") is False, f"collided: {s.get('collided')}")

bad = [l.rstrip() for l in open(f"{out}/run.log", errors="replace") if re.search(r"\[(error|critical)\]", l)]
for l in bad[:10]:
    print("        " + l)
warnings = sum(1 for l in open(f"{out}/run.log", errors="replace") if "[warning]" in l)
check(not bad, f"{len(bad)} log line(s) at error or critical level ({warnings} warnings)")
print(f"soak: {'FAILED: ' + '; '.join(failures) if failures else 'all checks passed'} (files in {out})")
sys.exit(1 if failures else 0)
PY
