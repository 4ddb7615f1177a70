#!/bin/bash
# DDS Security over four test hosts: the distributed experiment with every host authenticated
# and encrypted (configs/solar_panel_distributed_secure.yaml, with a PKI made here by
# configs/security/make_test_pki.sh), and on a fourth host, from before the arm host starts
# until it has stopped:
#   intruder: no security at all           -> discovers no reader or writer of the graph (it may
#                                             see that participants exist: SPDP is public), its
#                                             commands reach no reader
#   rogue:    certificates of another CA   -> the same
#   outsider: valid certificate, read-only -> authenticated, its command writer is refused
# and the driver receives only the commands the controller sent. The authorised graph must
# still meet the experiment's thresholds.
#   security_test.sh BUILD_DIR SOURCE_DIR
set -u
SM_TEST=security
here=$(dirname "$0")
source "$here/netns.sh"
source "$here/run_hosts.sh"
netns_require_root
# The graph files as committed, in a folder of their own (robots/, scenes/, known/ linked), so that
# the PKI made here sits where configs/solar_panel_distributed_secure.yaml expects it.
cfg=$SM_OUT/cfg
mkdir -p "$cfg/security"
for f in robots scenes known solar_panel.yaml solar_panel_distributed.yaml solar_panel_distributed_secure.yaml; do
  ln -s "$SM_SRC/configs/$f" "$cfg/$f"
done
pki=$cfg/security/pki
bash "$SM_SRC/configs/security/make_test_pki.sh" "$pki" >/dev/null || { echo "FAIL: make_test_pki.sh"; exit 1; }
host() {  # host NAME INDEX [SECURITY]
  echo "  $1: {address: 198.51.100.$2, multicast: false, max_participants: 10, lease_ms: 1000${3:+, security: $3}}"
}
# The authorised graph plus two participants on a fourth host: the outsider (valid certificate,
# read-only grant) and the rogue (a consistent PKI of its own, not trusted by the graph).
G=$cfg/secure_test.yaml
{
  echo "include: solar_panel_distributed_secure.yaml"
  host outsider 4 "{certificate: security/pki/outsider.pem, private_key: security/pki/outsider_key.pem}"
  r=security/pki/rogue
  host rogue 4 "{identity_ca: $r/identity_ca.pem, permissions_ca: $r/permissions_ca.pem, governance: $r/governance.p7s, permissions: $r/permissions.p7s, certificate: $r/intruder.pem, private_key: $r/intruder_key.pem}"
} | sed '2i hosts:' >"$G"
# The unauthenticated intruder: the same network, no security at all.
{ echo "graph: intruder"; echo "hosts:"; host arm 1; host perception 2; host planner 3; host intruder 4; } \
  >"$SM_OUT/intruder.yaml"

netns_up "$(netns_tag sc)" 4
export SELFMOTION_DOMAIN=113
netns_spawn perception 2 "$SM_BIN" run "$G" --host perception --log-level warn --summary "$SM_OUT/perception.json"
netns_spawn planner 3 "$SM_BIN" run "$G" --host planner --log-level warn
# The intruders try from before the arm host starts until after it has stopped (SIGINT), so
# their attempt spans the whole run however fast the machine runs it.
INTRUDER=$1/bin/selfmotion_intruder
netns_spawn i1 4 "$INTRUDER" "$SM_OUT/intruder.yaml" intruder 170 >"$SM_OUT/intruder.json" 2>"$SM_OUT/intruder.err"
netns_spawn i2 4 "$INTRUDER" "$G" rogue 170 >"$SM_OUT/rogue.json" 2>"$SM_OUT/rogue.err"
netns_spawn i3 4 "$INTRUDER" "$G" outsider 170 >"$SM_OUT/outsider.json" 2>"$SM_OUT/outsider.err"
sleep 1.5
netns_spawn arm 1 timeout 150 "$SM_BIN" run "$G" --host arm --log-level warn --set "recorder.output_dir=$SM_OUT/rec" \
  --summary "$SM_OUT/arm.json"
wait "$arm"
rc=$?
echo "arm host: exit $rc"
kill -INT "$i1" "$i2" "$i3" 2>/dev/null
wait "$i1" "$i2" "$i3"
kill -TERM "$perception" "$planner" 2>/dev/null
wait 2>/dev/null
cat "$SM_OUT"/intruder.json "$SM_OUT"/rogue.json "$SM_OUT"/outsider.json
[ $rc -eq 0 ] || exit 1

python3 - "$SM_OUT" <<'PY'
import json, sys
out = sys.argv[1]
r = {n: json.loads(open(f"{out}/{n}.json").read()) for n in ["intruder", "rogue", "outsider"]}
a = json.load(open(out + "/arm.json"))
nodes = {n["name"]: n for n in a["nodes"]}
sent = nodes["controller"]["sent"]["command"]
received = nodes["driver"]["received"]["command"]
fails = []
for n in ["intruder", "rogue"]:
    x = r[n]
    if x["participant"] == "ok" and (x["discovered_endpoints"] != 0 or x["matched_readers"] != 0):
        fails.append(f"{n}: discovered {x['discovered_endpoints']} endpoints, matched {x['matched_readers']} readers")
    if x["participant"] == "ok" and x["written"] == 0:
        fails.append(f"{n}: wrote no command, so the test proved nothing")
o = r["outsider"]
if o["participant"] != "ok" or o["discovered_endpoints"] < 1 or not o["writer"].startswith("refused"):
    fails.append(f"outsider: {o}")
# At most the controller's (its last one may still be in flight when the run stops), none refused.
if received > sent or received < sent - 2 or a.get("driver.rejected_commands") != 0:
    fails.append(f"driver received {received} commands ({a.get('driver.rejected_commands')} refused), "
                 f"the controller sent {sent}")
print("security (authenticated, encrypted; 3 hosts + intruders on a 4th):")
for n, x in r.items():
    print(f"  {n}: participant {x['participant']}, saw {x.get('discovered_participants')} participants (SPDP), "
          f"discovered {x.get('discovered_endpoints')} readers/writers (SEDP), "
          f"writer {x.get('writer')}, matched {x.get('matched_readers')} readers, wrote {x.get('written')} "
          f"over {x.get('seconds')} s")
print(f"  commands: controller sent {sent}, driver received {received}, driver rejected {a.get('driver.rejected_commands')}")
for k in ["min_distance_m", "collided", "max_ee_error_m", "final_ee_error_m", "task_done", "deadline_misses"]:
    print(f"  {k}: {a.get(k)}")
if not (a["min_distance_m"] >= 0.045 and a["collided"] is False and a["max_ee_error_m"] <= 0.002
        and a["final_ee_error_m"] <= 0.0002 and a["task_done"] is True):
    fails.append("the authorised graph missed the experiment's thresholds")
print("PASS" if not fails else "FAIL: " + "; ".join(fails))
sys.exit(1 if fails else 0)
PY
