#!/bin/bash
# Bad samples on DDS: while the paper's experiment runs (configs/solar_panel.yaml, one host on
# loopback, lockstep), a second process writes commands with NaN, infinity, a torque of 1e4 N m
# and an unknown mode on the driver's command topic, and distance reports with NaN, infinity and
# a witness count of 1000 (of 8) on the controller's distance topic. The driver and the
# controller must refuse and count every kind, the arm must never see one (no collision, no
# fault, the task done).
#   bad_samples_test.sh BUILD_DIR SOURCE_DIR
set -u
SM_TEST=bad_samples
here=$(dirname "$0")
source "$here/run_hosts.sh"
export SELFMOTION_DOMAIN=114
G=$SM_SRC/configs/solar_panel.yaml
"$SM_BIN" run "$G" --log-level warn --summary "$SM_OUT/run.json" --set "recorder.output_dir=$SM_OUT/rec" \
  --set sim.local_port=47602 --set sim.peer_port=47601 --set driver.local_port=47601 --set driver.peer_port=47602 &
run=$!
# The injector starts with the run (the lockstep run may take only 3 s): it waits until its
# writers match the run's readers, then writes for up to 9 s or until the run is over.
"$1/bin/selfmotion_intruder" "$G" - 9 bad >"$SM_OUT/injected.json" &
injector=$!
trap 'kill -TERM $run $injector 2>/dev/null' EXIT
wait $run
rc=$?
kill -INT $injector 2>/dev/null
wait $injector
trap - EXIT
echo "run: exit $rc"
[ $rc -eq 0 ] || exit 1
python3 - "$SM_OUT" <<'PY'
import json, sys
out = sys.argv[1]
inj = json.load(open(out + "/injected.json"))
a = json.load(open(out + "/run.json"))
print("bad samples injected:", inj)
keys = ["driver.rejected_non_finite", "driver.rejected_over_effort", "driver.rejected_bad_mode",
        "driver.rejected_unknown_state", "driver.rejected_commands", "controller.rejected_distance",
        "controller.rejected_samples", "collided", "min_distance_m", "max_ee_error_m", "final_ee_error_m", "task_done"]
for k in keys:
    print(f"  {k}: {a.get(k)}")
fails = []
def between(key, lo, hi):
    v = a.get(key, -1)
    if not (lo <= v <= hi):
        fails.append(f"{key} = {v}, expected {lo}..{hi}")
between("driver.rejected_non_finite", 1, inj["command_nan_torque"] + inj["command_inf_position"])
between("driver.rejected_over_effort", 1, inj["command_over_effort"])
between("driver.rejected_bad_mode", 1, inj["command_bad_mode"])
between("controller.rejected_distance", 1, inj["distance_nan"] + inj["distance_inf_witness"] + inj["distance_count_1000"])
if a["collided"] is not False or a["task_done"] is not True:
    fails.append("the run collided or did not finish")
print("PASS" if not fails else "FAIL: " + "; ".join(fails))
sys.exit(1 if fails else 0)
PY
