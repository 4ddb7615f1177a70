# Test hosts on one machine (sourced by the tests of this folder): network namespaces joined by
# veth pairs to a bridge that lives in a namespace of its own, with TEST-NET-2 addresses
# (198.51.100.0/24) that exist only inside them. Needs root (CI runs as root).
#
#   netns_up TAG N     namespaces ${TAG}1..N with 198.51.100.1..N on eth0, bridge ns ${TAG}b
#   netns_exec I CMD   runs CMD in host I's namespace
#   netns_cut I / netns_join I   takes host I's bridge port down / up (a pulled cable)
#   netns_down         kills what netns_spawn started and deletes the namespaces (trap'd)
#
# Names are unique per test run (TAG from the test name and the shell's pid), so parallel tests
# never share a namespace; each test also uses its own DDS domain.

NETNS_TAG=""
NETNS_COUNT=0
NETNS_PIDS=()

netns_require_root() {
  if [ "$(id -u)" != 0 ] || ! ip netns list >/dev/null 2>&1; then
    echo "SKIP: network namespaces need root (CI runs as root)"
    exit 77
  fi
}

netns_up() {
  NETNS_TAG=$1
  NETNS_COUNT=$2
  trap netns_down EXIT
  trap 'exit 130' INT TERM
  ip netns add "${NETNS_TAG}b"
  ip -n "${NETNS_TAG}b" link add br0 type bridge
  ip -n "${NETNS_TAG}b" link set br0 up
  for i in $(seq 1 "$NETNS_COUNT"); do
    ip netns add "${NETNS_TAG}$i"
    ip link add eth0 netns "${NETNS_TAG}$i" type veth peer name "port$i" netns "${NETNS_TAG}b"
    ip -n "${NETNS_TAG}$i" addr add "198.51.100.$i/24" dev eth0
    ip -n "${NETNS_TAG}$i" link set lo up
    ip -n "${NETNS_TAG}$i" link set eth0 up
    ip -n "${NETNS_TAG}b" link set "port$i" master br0
    ip -n "${NETNS_TAG}b" link set "port$i" up
  done
  # The bridge forwards once its ports are up; wait until host 1 reaches every other host.
  for i in $(seq 2 "$NETNS_COUNT"); do
    for _ in $(seq 1 50); do
      ip netns exec "${NETNS_TAG}1" ping -c1 -W1 "198.51.100.$i" >/dev/null 2>&1 && break
      sleep 0.1
    done
  done
}

netns_exec() {
  local i=$1
  shift
  ip netns exec "${NETNS_TAG}$i" "$@"
}

# netns_spawn VAR I CMD...: starts CMD in host I's namespace in the background, its pid in VAR.
netns_spawn() {
  local var=$1 i=$2
  shift 2
  ip netns exec "${NETNS_TAG}$i" "$@" &
  local pid=$!
  NETNS_PIDS+=("$pid")
  printf -v "$var" '%s' "$pid"
}

netns_cut() { ip -n "${NETNS_TAG}b" link set "port$1" down; }
netns_join() { ip -n "${NETNS_TAG}b" link set "port$1" up; }

netns_down() {
  local pid
  for pid in "${NETNS_PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  sleep 0.5
  for pid in "${NETNS_PIDS[@]}"; do kill -KILL "$pid" 2>/dev/null; done
  wait 2>/dev/null
  [ -z "$NETNS_TAG" ] && return
  for i in $(seq 1 "$NETNS_COUNT"); do ip netns del "${NETNS_TAG}$i" 2>/dev/null; done
  ip netns del "${NETNS_TAG}b" 2>/dev/null
  NETNS_TAG=""
}

# A short unique tag: prefix (2-3 letters) + this shell's pid.
netns_tag() { echo "$1$$"; }
