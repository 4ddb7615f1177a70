#!/usr/bin/env bash
# recorder_mcap_graph_test: records two lockstep runs with mcap: true through the CLI (domain
# 190, bus ports 47881/47882), each to its own end, and reads each recording.mcap back with
# @mcap/core, @foxglove/rosmsg2-serialization and @foxglove/omgidl-serialization
# (mcap_check/check.mjs) against the CSV files of the same run:
#  - mcap_lockstep.yaml: simulator, driver, gravity compensation (stops the graph at cycle 1500),
#    recorder of joint_state, command, truth; the urdf from the robot section;
#  - configs/solar_panel.yaml, the paper's graph (done when the task is): all six recorded types,
#    decimation 7.
# Usage: mcap_graph_test.sh BUILD_DIR SOURCE_DIR CHECK_DIR (CHECK_DIR: check.mjs + node_modules)
# Fails (never skips) when node or the npm packages are missing: CI installs them (.ci/setup).
set -euo pipefail
build=$1 src=$2 check=$3
if ! command -v node >/dev/null 2>&1; then
  echo "FAIL: node not found: install nodejs and npm (bash .ci/setup), then rebuild (npm ci runs at build time)"
  exit 1
fi
for p in @mcap/core @foxglove/rosmsg2-serialization @foxglove/rosmsg-msgs-common @foxglove/omgidl-serialization @foxglove/omgidl-parser; do
  if [ ! -f "$check/node_modules/$p/package.json" ]; then
    echo "FAIL: $check/node_modules/$p missing: npm ci did not run at build time (needs npm: bash .ci/setup)"
    exit 1
  fi
done
out=$(mktemp -d /tmp/recorder_mcap_graph_test.XXXXXX)
trap 'rm -rf "$out"' EXIT
bus=(--set sim.local_port=47881 --set sim.peer_port=47882 --set driver.local_port=47882 --set driver.peer_port=47881)

# run NAME GRAPH [--set ...]: the graph until it ends itself (--duration only bounds a hang),
# outcome done, then the check of its recording.
run() {
  local name=$1 graph=$2
  shift 2
  local status=0
  SELFMOTION_PLUGIN_PATH="$build/lib/selfmotion/test_plugins/ppseco_driver" SELFMOTION_DOMAIN=190 \
    "$build/bin/selfmotion" run "$graph" --duration 100 --summary "$out/$name.json" \
    --set recorder.mcap=true --set "recorder.output_dir=$out/$name" "${bus[@]}" "$@" >"$out/$name.log" 2>&1 || status=$?
  if [ "$status" -ne 0 ]; then
    cat "$out/$name.log"
    echo "FAIL: $name: selfmotion run exited $status"
    exit 1
  fi
  grep -E "\] (recording.mcap|[a-z_]+: [0-9]+ samples)" "$out/$name.log" | sed 's/^.*\] /  /' || true
  if ! grep -q '"outcome": *"done"' "$out/$name.json"; then
    cat "$out/$name.json"
    echo "FAIL: $name: the run's outcome is not done"
    exit 1
  fi
  # The joint names of configs/robots/hit_arm.urdf (its revolute joints, base to tip).
  echo -n "$name: "
  node "$check/check.mjs" "$out/$name" joint_1,joint_2,joint_3,joint_4,joint_5,joint_6,joint_7
}

run lockstep_loop "$src/tests/components/recorder/mcap_lockstep.yaml"
run solar_panel "$src/configs/solar_panel.yaml" --set recorder.decimation=7
