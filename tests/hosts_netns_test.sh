#!/usr/bin/env bash
# Issue 17 §5, several hosts (docs/operations.md "Several hosts"): a mission
# whose ground station (with `cartomatic mission`, the operator's machine),
# simulator and robots each run in their own Linux network namespace, joined
# by veth links to a bridge, as machines on a LAN. Nothing but the namespaces'
# own links carries DDS: every process gets the Cyclone DDS configuration for
# a real interface (cv0, the host's link) with unicast discovery over the
# peers list ("peers", the default) or multicast discovery ("multicast").
#
# The test makes the namespaces, links and addresses (10.91.0.0/24, inside
# them only: the bridge sits in a namespace of its own and the machine's own
# namespace gets nothing) and removes them on any exit (trap). It checks that
# the mission completes, each process ran in its host's namespace, the
# robots' keyframes reached the station, and that the traffic crossed each
# host's link. Skips (77) where the machine cannot make namespaces.
#
# Usage: hosts_netns_test.sh BIN_DIR OUT_DIR DOMAIN [peers|multicast]
set -uo pipefail

bin=${1:?BIN_DIR}
out=${2:?OUT_DIR}
domain=${3:?DOMAIN}
mode=${4:-peers}
robots=2
case "$mode" in peers | multicast) ;; *) echo "mode must be peers or multicast, got '$mode'" >&2; exit 2 ;; esac
for p in cartomatic cartomatic-sim minirex-node gcs-server; do
  [ -x "$bin/$p" ] || { echo "FAIL: $bin/$p not found (build it)" >&2; exit 1; }
done

skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v ip >/dev/null || skip "no 'ip' command (iproute2) for network namespaces"
command -v python3 >/dev/null || skip "no python3 to read summary.json"

# Names unique to this run, so that two runs on one machine never meet.
tag="c$$"
lan="carto_${tag}_lan"
hosts=(gcs sim)
for ((r = 0; r < robots; r++)); do hosts+=("r$r"); done
ns() { echo "carto_${tag}_$1"; }
made=()
mission_pid=""

cleanup() {
  local rc=$?
  if [ -n "$mission_pid" ] && kill -0 "$mission_pid" 2>/dev/null; then
    kill -TERM "$mission_pid" 2>/dev/null
    for _ in $(seq 1 100); do kill -0 "$mission_pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$mission_pid" 2>/dev/null
  fi
  # Whatever of ours is still in a namespace (the mission's children).
  for n in "${made[@]}"; do
    for pid in $(ip netns pids "$n" 2>/dev/null); do kill -KILL "$pid" 2>/dev/null; done
  done
  for n in "${made[@]}"; do ip netns del "$n" 2>/dev/null; done
  left=$(ip netns list 2>/dev/null | grep -c "carto_${tag}_" || true)
  [ "$left" = 0 ] || echo "WARNING: $left namespaces of this run are left (carto_${tag}_*)" >&2
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

rm -rf "$out"
mkdir -p "$out"
if ! ip netns add "$lan" 2>"$out/netns_error.txt"; then
  skip "cannot create a network namespace (needs root / CAP_NET_ADMIN): $(cat "$out/netns_error.txt")"
fi
made+=("$lan")
ip -n "$lan" link add br0 type bridge || fail "no bridge in $lan"
# No IGMP querier on this LAN: flood multicast rather than snoop it.
ip -n "$lan" link set br0 type bridge mcast_snooping 0
ip -n "$lan" link set br0 up
peers=""
i=0
for h in "${hosts[@]}"; do
  n=$(ns "$h")
  ip netns add "$n" || fail "ip netns add $n"
  made+=("$n")
  addr="10.91.0.$((10 + i))"
  # The host's end is cv0 in its namespace, the LAN's end p<host> on the bridge.
  ip link add name cv0 netns "$n" type veth peer name "p$h" netns "$lan" || fail "veth for $h"
  ip -n "$lan" link set "p$h" master br0 up
  ip -n "$n" addr add "$addr/24" dev cv0
  ip -n "$n" link set cv0 up
  ip -n "$n" link set lo up
  peers+="        <Peer address=\"$addr\"/>"$'\n'
  i=$((i + 1))
done

# The DDS configuration every host uses (docs/operations.md "Several hosts").
config="$out/cyclonedds_hosts.xml"
if [ "$mode" = peers ]; then
  multicast=false
else
  multicast=true
fi
cat >"$config" <<EOF
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="cv0" multicast="$multicast"/>
      </Interfaces>
      <AllowMulticast>$multicast</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <Peers>
$peers      </Peers>
    </Discovery>
    <SharedMemory><Enable>false</Enable></SharedMemory>
  </Domain>
</CycloneDDS>
EOF

# A small generated building, lockstep: the outcome is in simulated time.
scenario="$out/scenario_in.json"
cat >"$scenario" <<EOF
{"building": {"rooms": 4, "length": 12.0, "resolution": 0.05, "seed": 3, "wall_cells": 3},
 "robots": $robots, "speed": 0.0, "seed": 1, "time_limit_s": 40, "strategy": "minpos"}
EOF

echo "hosts: ${hosts[*]} on $lan (10.91.0.10..), DDS $mode, domain $domain"
start_s=$SECONDS
ip netns exec "$(ns gcs)" env CYCLONEDDS_URI="file://$config" \
  "$bin/cartomatic" mission --scenario "$scenario" --out "$out/mission" --domain "$domain" \
  --sim-wrapper "ip netns exec $(ns sim)" --robot-wrapper "ip netns exec carto_${tag}_r{robot}" \
  --lockstep-timeout 30 --keyframe-wait 30 >"$out/mission.log" 2>&1 &
mission_pid=$!

# Each program in its host's namespace, seen while the mission runs (polled,
# capped at 60 s wall).
declare -A want=([gcs]=gcs-server [sim]=cartomatic-sim)
for ((r = 0; r < robots; r++)); do want[r$r]=minirex-node; done
declare -A seen=()
for _ in $(seq 1 300); do
  for h in "${hosts[@]}"; do
    [ -n "${seen[$h]:-}" ] && continue
    for pid in $(ip netns pids "$(ns "$h")" 2>/dev/null); do
      if [ "$(cat /proc/"$pid"/comm 2>/dev/null)" = "${want[$h]:0:15}" ]; then seen[$h]=$pid; fi
    done
  done
  [ "${#seen[@]}" = "${#hosts[@]}" ] && break
  kill -0 "$mission_pid" 2>/dev/null || break
  sleep 0.2
done

# The mission ends on its time limit; cap the wait (wall) generously.
for _ in $(seq 1 1500); do
  kill -0 "$mission_pid" 2>/dev/null || break
  sleep 0.2
done
if kill -0 "$mission_pid" 2>/dev/null; then
  tail -20 "$out/mission.log" >&2
  fail "cartomatic mission still running after 300 s"
fi
wait "$mission_pid"
rc=$?
mission_pid=""
wall_s=$((SECONDS - start_s))
echo "mission exit code $rc after ${wall_s} s wall"
[ "$rc" = 0 ] || { tail -30 "$out/mission.log" >&2; fail "cartomatic mission exited with $rc"; }

for h in "${hosts[@]}"; do
  [ -n "${seen[$h]:-}" ] || fail "${want[$h]} was never seen in namespace $(ns "$h")"
  echo "  $h: ${want[$h]} (pid ${seen[$h]}) ran in $(ns "$h")"
done

# Every host's traffic crossed its link (bytes the LAN's end received).
for h in "${hosts[@]}"; do
  bytes=$(ip netns exec "$lan" cat "/sys/class/net/p$h/statistics/rx_bytes")
  echo "  $h sent $bytes bytes over its link"
  [ "$bytes" -gt 20000 ] || fail "$h sent only $bytes bytes over its link: DDS did not use it"
done

python3 - "$out/mission/summary.json" "$robots" <<'EOF' || fail "summary.json: see above"
import json, sys
s = json.load(open(sys.argv[1]))
robots = int(sys.argv[2])
bad = []
if s.get("outcome") not in ("time_limit", "all_finished"):
    bad.append("outcome %r, expected time_limit or all_finished" % s.get("outcome"))
if s.get("coverage", 0) < 0.15:
    bad.append("coverage %.3f < 0.15 in 40 simulated s" % s.get("coverage", 0))
rs = s.get("robots", [])
if len(rs) != robots:
    bad.append("%d robots in the summary, expected %d" % (len(rs), robots))
for r in rs:
    if r.get("distance_m", 0) < 0.5:
        bad.append("robot %s drove %.2f m" % (r.get("robot"), r.get("distance_m", 0)))
kf = s.get("gcs", {}).get("keyframes", {})
if not kf.get("complete"):
    bad.append("the station lacks keyframes: %s" % kf.get("note"))
print("  outcome %s, coverage %.3f, station keyframes: %s" %
      (s.get("outcome"), s.get("coverage", 0), kf.get("note")))
for b in bad:
    print("FAIL: " + b, file=sys.stderr)
sys.exit(1 if bad else 0)
EOF
echo "PASS: a mission over $((${#hosts[@]})) hosts (network namespaces), DDS $mode, ${wall_s} s wall"
