# Helpers shared by the distributed tests (sourced after netns.sh): the CLI, a test-unique
# output folder, the clock the stamps use, and the summary checks.
SM_BIN="$1/bin/selfmotion"
SM_SRC="$2"
SM_OUT=$(mktemp -d "/tmp/selfmotion_${SM_TEST:-dist}.XXXXXX")

# CLOCK_MONOTONIC in ns: the stamps of every namespace share the one kernel clock.
monotonic_ns() { python3 -c 'import time; print(time.clock_gettime_ns(time.CLOCK_MONOTONIC))'; }

# wait_for_line FILE PATTERN SECONDS: true once FILE has a line matching PATTERN.
wait_for_line() {
  local end=$((SECONDS + $3))
  while [ $SECONDS -lt $end ]; do
    grep -q -- "$2" "$1" 2>/dev/null && return 0
    sleep 0.1
  done
  return 1
}

# wait_for_cycle FILE CYCLE SECONDS: true once the newest stamp in FILE (JSON lines of
# `selfmotion echo`) has reached CYCLE. Faults are injected at a cycle, not after a wall-clock
# delay: a lockstep run goes as fast as the machine allows, so a delay lands at a different point
# of the motion (or after its end) on every machine.
wait_for_cycle() {
  local end=$((SECONDS + $3)) c
  while [ $SECONDS -lt $end ]; do
    c=$(tail -n 3 "$1" 2>/dev/null | grep -o '"cycle":[0-9]*' | tail -n 1 | cut -d: -f2)
    [ -n "$c" ] && [ "$c" -ge "$2" ] && return 0
    sleep 0.01
  done
  return 1
}
