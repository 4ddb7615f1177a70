#!/usr/bin/env bash
# recorder_mcap_graph_test: records a short lockstep loop (mcap_lockstep.yaml: simulator, driver,
# gravity compensation, recorder with mcap: true; domain 190, bus ports 47881/47882) through the
# CLI, then reads recording.mcap back with @mcap/core and @foxglove/rosmsg2-serialization
# (mcap_check/check.mjs) against the CSV files of the same run.
# Usage: mcap_graph_test.sh BUILD_DIR SOURCE_DIR CHECK_DIR (CHECK_DIR: check.mjs + node_modules)
# Fails (never skips) when node or the npm packages are missing: CI installs them (.ci/setup).
set -euo pipefail
build=$1 src=$2 check=$3
if ! command -v node >/dev/null 2>&1; then
  echo "FAIL: node not found: install nodejs and npm (bash .ci/setup), then rebuild (npm ci runs at build time)"
  exit 1
fi
for p in @mcap/core @foxglove/rosmsg2-serialization @foxglove/rosmsg-msgs-common; do
  if [ ! -f "$check/node_modules/$p/package.json" ]; then
    echo "FAIL: $check/node_modules/$p missing: npm ci did not run at build time (needs npm: bash .ci/setup)"
    exit 1
  fi
done
out=$(mktemp -d /tmp/recorder_mcap_graph_test.XXXXXX)
trap 'rm -rf "$out"' EXIT
# The loop ends itself: the controller stops the graph at state cycle 1500 (--duration only bounds it).
status=0
SELFMOTION_PLUGIN_PATH="$build/lib/selfmotion/test_plugins/ppseco_driver" SELFMOTION_DOMAIN=190 \
  "$build/bin/selfmotion" run "$src/tests/components/recorder/mcap_lockstep.yaml" --duration 100 \
  --summary "$out/summary.json" \
  --set recorder.mcap=true --set "recorder.output_dir=$out/run" \
  --set sim.local_port=47881 --set sim.peer_port=47882 \
  --set driver.local_port=47882 --set driver.peer_port=47881 >"$out/run.log" 2>&1 || status=$?
if [ "$status" -ne 0 ]; then
  cat "$out/run.log"
  echo "FAIL: selfmotion run exited $status"
  exit 1
fi
grep -E "recording.mcap|joint_state:|command:|truth:" "$out/run.log" || true
if ! grep -q '"outcome": *"done"' "$out/summary.json"; then
  cat "$out/summary.json"
  echo "FAIL: the run's outcome is not done"
  exit 1
fi
# The joint names of configs/robots/hit_arm.urdf (its revolute joints, base to tip).
node "$check/check.mjs" "$out/run" joint_1,joint_2,joint_3,joint_4,joint_5,joint_6,joint_7
