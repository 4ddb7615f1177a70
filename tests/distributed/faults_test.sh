#!/bin/bash
# A lost perception host in the distributed experiment over three network namespaces:
#   kill: the perception process is killed (SIGKILL) mid-motion and restarted 2 s later;
#   cut:  the perception host's link is taken down mid-motion for 2 s, then brought back.
# The controller must hold within 20 ms of the missing distance report's deadline, nothing
# collides, and the motion resumes and completes once the host is back.
#   lockstep (default; configs/solar_panel_distributed.yaml, controller.lockstep_wait_ms=200): the
#     report of cycle k is due 200 ms after joint state k reached the arm host; the plant is paused
#     while the controller waits, so the result does not depend on the machine's load. 200 ms, not
#     less: a loaded 2-core machine takes more than 20 ms for a camera scan now and then, and a
#     living host that is late is not a lost one (20 ms gave a safe hold at every scan there).
#   realtime (configs/solar_panel_distributed_realtime.yaml): the report's DDS deadline, 20 ms
#     after the last one arrived; needs a machine that keeps 1 kHz (docs/DISTRIBUTED.md).
# Detection times are measured on the wire, by `selfmotion echo --stamp` on the arm host (first
# safe-hold status against the deadline of the report it lacked), and by the controller's report.
#   faults_test.sh BUILD_DIR SOURCE_DIR kill|cut [lockstep|realtime]
set -u
mode=$3
clock=${4:-lockstep}
SM_TEST=faults_${mode}_$clock
here=$(dirname "$0")
source "$here/netns.sh"
source "$here/run_hosts.sh"
netns_require_root
netns_up "$(netns_tag "f${mode:0:1}${clock:0:1}")" 3
case $mode-$clock in
  kill-lockstep) export SELFMOTION_DOMAIN=111 ;;
  cut-lockstep) export SELFMOTION_DOMAIN=112 ;;
  kill-realtime) export SELFMOTION_DOMAIN=115 ;;
  *) export SELFMOTION_DOMAIN=116 ;;
esac
# The fault comes at this cycle of the arm host's status (2 s start hold, then 2.5 s into the 6 s
# motion), whatever the speed of the machine.
fault_cycle=${FAULT_CYCLE:-4500}
if [ "$clock" = realtime ]; then
  G=$SM_SRC/configs/solar_panel_distributed_realtime.yaml
  sets=()
else
  G=$SM_SRC/configs/solar_panel_distributed.yaml
  sets=(--set controller.lockstep_wait_ms=200 --set trajectory.hold_ramp_s=0.05)
fi
run=("$SM_BIN" run "$G" --log-level warn)
echo_arm=("$SM_BIN" echo --graph "$G" --host arm --stamp --timeout 120)

netns_spawn perception 2 "${run[@]}" --host perception --summary "$SM_OUT/perception1.json"
netns_spawn planner 3 "${run[@]}" --host planner
netns_spawn echo_d 1 "${echo_arm[@]}" sm/monitor/distance --type selfmotion::msgs::DistanceReport >"$SM_OUT/distance.jsonl"
netns_spawn echo_s 1 "${echo_arm[@]}" sm/controller/status --type selfmotion::msgs::ControllerStatus >"$SM_OUT/status.jsonl"
netns_spawn echo_j 1 "${echo_arm[@]}" sm/driver/joint_state --type selfmotion::msgs::JointState >"$SM_OUT/joint_state.jsonl"
sleep 1.5
netns_spawn arm 1 timeout 140 "${run[@]}" --host arm "${sets[@]}" --set "recorder.output_dir=$SM_OUT/rec" \
  --summary "$SM_OUT/arm.json"
wait_for_line "$SM_OUT/status.jsonl" '"mode"' 40 || { echo "FAIL: no controller status"; exit 1; }
wait_for_cycle "$SM_OUT/status.jsonl" "$fault_cycle" 60 || { echo "FAIL: the run never reached cycle $fault_cycle"; exit 1; }
t_fault=$(monotonic_ns)
if [ "$mode" = kill ]; then
  kill -KILL "$perception"
else
  netns_cut 2
fi
sleep 2
t_back=$(monotonic_ns)
if [ "$mode" = kill ]; then
  netns_spawn perception 2 "${run[@]}" --host perception --summary "$SM_OUT/perception2.json"
else
  netns_join 2
fi
wait "$arm"
rc=$?
echo "arm host: exit $rc"
kill -TERM "$perception" "$planner" "$echo_d" "$echo_s" "$echo_j" 2>/dev/null
wait 2>/dev/null
[ $rc -eq 0 ] || exit 1

python3 - "$SM_OUT" "$t_fault" "$t_back" "$mode" "$clock" "$fault_cycle" <<'PY'
import json, sys
out, t_fault, t_back, mode, clock = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5]
fault_cycle = int(sys.argv[6])
DEADLINE_NS, HOLD = (200_000_000 if clock == "lockstep" else 20_000_000), 5
def lines(f):
    for l in open(f"{out}/{f}"):
        l = l.strip()
        if l:
            yield json.loads(l)
status = sorted(((s["received_ns"], s["mode"], s["stamp"]["cycle"]) for s in lines("status.jsonl")))
hold = next(((t, c) for t, m, c in status if m == HOLD and t >= t_fault), None)
if hold is None:
    print(f"FAIL: no safe hold after the fault (at cycle {fault_cycle}; last status cycle {status[-1][2]})")
    sys.exit(1)
t_hold, cycle = hold
MOTION = (2000, 8000)  # cycles of the 6 s motion, after the 2 s start hold
if clock == "lockstep":
    # The hold answers joint state `cycle`, whose distance report never came: due 200 ms after it.
    js = {j["stamp"]["cycle"]: j["received_ns"] for j in lines("joint_state.jsonl")}
    due = js[cycle] + DEADLINE_NS
    what = f"joint state {cycle} + 200 ms"
else:
    last = max(d["received_ns"] for d in lines("distance.jsonl") if d["received_ns"] <= t_hold)
    due = last + DEADLINE_NS
    what = "last distance report + 20 ms"
detect_ms = (t_hold - due) * 1e-6
resumed = next((t for t, m, c in status if m != HOLD and t > t_back), None)
a = json.load(open(out + "/arm.json"))
print(f"fault '{mode}' of the perception host ({'SIGKILL' if mode == 'kill' else 'link down'}, 2 s), {clock}:")
print(f"  fault at cycle {fault_cycle}, safe hold at cycle {cycle} (the motion: cycles {MOTION[0]}-{MOTION[1]})")
print(f"  safe hold {((t_hold - t_fault) * 1e-6):.1f} ms after the fault; detection on the wire: "
      f"{detect_ms:.2f} ms after the deadline ({what})")
print(f"  controller's report: hold_detection_max_ms {a.get('controller.hold_detection_max_ms')}, "
      f"hold_detection_last_ms {a.get('controller.hold_detection_last_ms')}, safe_holds {a.get('controller.safe_holds')}, "
      f"deadline_missed_distance {a.get('controller.deadline_missed_distance')}")
print(f"  motion resumed {((resumed - t_back) * 1e-6) if resumed else float('nan'):.0f} ms after the host came back")
for k in ["outcome", "fault", "min_distance_m", "collided", "max_ee_error_m", "final_ee_error_m", "task_done",
          "safe_hold_cycles", "deadline_misses", "driver.final_state"]:
    print(f"  {k}: {a.get(k)}")
# The wire times are the echo's receipt times: the echo can take the joint state a few ms after
# the controller did (seen: 2.9 ms on a loaded machine), so a hold may look early by that much;
# more than 5 ms early would mean the measurement is off, not the controller.
ok = (MOTION[0] <= cycle < MOTION[1] and -5.0 <= detect_ms and detect_ms <= 20.0 and a["collided"] is False and a["task_done"] is True
      and resumed is not None and a["final_ee_error_m"] <= 0.002 and a["min_distance_m"] >= 0.04
      and a.get("driver.final_state") != "fault" and a["outcome"] == "done" and a["fault"] == "")
print("PASS" if ok else "FAIL: expected a hold during the motion within 20 ms of the deadline, no collision (>= 40 mm), the task "
      "resumed and done (final error <= 2 mm, outcome done), the joints not faulted")
sys.exit(0 if ok else 1)
PY
