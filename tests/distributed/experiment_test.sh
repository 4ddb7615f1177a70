#!/bin/bash
# The paper's experiment over three test hosts (network namespaces): arm, perception and
# planner processes of configs/solar_panel_distributed.yaml, lockstep across the bus. Passes
# when the arm host's summary meets the single-host thresholds (docs/EXPERIMENT.md):
# min_distance_m >= 0.045, not collided, max_ee_error_m <= 0.002, final_ee_error_m <= 0.0002.
#   experiment_test.sh BUILD_DIR SOURCE_DIR [extra `selfmotion run` arguments for every host]
set -u
SM_TEST=experiment
here=$(dirname "$0")
source "$here/netns.sh"
source "$here/run_hosts.sh"
shift 2
netns_require_root
netns_up "$(netns_tag sx)" 3
export SELFMOTION_DOMAIN=${SELFMOTION_DOMAIN:-110}
G=${SM_GRAPH:-$SM_SRC/configs/solar_panel_distributed.yaml}

netns_spawn perception 2 "$SM_BIN" run "$G" --host perception --log-level warn --summary "$SM_OUT/perception.json" "$@"
netns_spawn planner 3 "$SM_BIN" run "$G" --host planner --log-level warn --summary "$SM_OUT/planner.json" "$@"
sleep 1.5
t0=$SECONDS
netns_exec 1 timeout 140 "$SM_BIN" run "$G" --host arm --log-level warn --set "recorder.output_dir=$SM_OUT/rec" \
  --summary "$SM_OUT/arm.json" "$@"
rc=$?
echo "arm host: exit $rc after $((SECONDS - t0)) s"
kill -TERM "$perception" "$planner" 2>/dev/null
wait "$perception" "$planner" 2>/dev/null
[ $rc -eq 0 ] || exit 1

python3 - "$SM_OUT" <<'PY'
import json, sys
out = sys.argv[1]
a = json.load(open(out + "/arm.json"))
p = json.load(open(out + "/perception.json"))
print("distributed experiment (lockstep, 3 namespaces):")
for k in ["outcome", "min_distance_m", "collided", "max_ee_error_m", "final_ee_error_m", "task_done", "safe_hold_cycles",
          "simulated_time_s", "controller.deadline_missed_distance", "controller.deadline_missed_reference",
          "controller.deadline_missed_joint_state", "controller.rejected_samples", "driver.rejected_commands"]:
    print(f"  {k}: {a.get(k)}")
print(f"  deadline_misses (periodic nodes): arm {a['deadline_misses']}, perception {p['deadline_misses']}")
ok = (a["min_distance_m"] >= 0.045 and a["collided"] is False and a["max_ee_error_m"] <= 0.002
      and a["final_ee_error_m"] <= 0.0002 and a["task_done"] is True and a["outcome"] == "done")
print("PASS" if ok else "FAIL: thresholds min_distance_m >= 0.045, not collided, max_ee_error_m <= 0.002, "
      "final_ee_error_m <= 0.0002, task done, outcome done")
sys.exit(0 if ok else 1)
PY
