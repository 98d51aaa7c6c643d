#!/usr/bin/env bash
# Issue 5 §4: a robot node survives the simulator's exit and restart. One
# minirex-node on its own DDS domain; the simulator runs 3 simulated seconds,
# exits, and runs again from t = 0. The node must answer both runs in lockstep
# (each run's stats count its commands), notice the clock going back, and stop
# cleanly on SIGTERM with exit code 0.
# Usage: node_sim_restart_test.sh BIN_DIR WORK_DIR DOMAIN
set -euo pipefail
bin=$1 work=$2 domain=$3
rm -rf "$work" && mkdir -p "$work"
cat > "$work/scenario.json" <<'JSON'
{"building": {"rooms": 4, "length": 12, "seed": 3}, "starts": [[1.965, 7.815, 0.0]],
 "time_limit_s": 3, "speed": 0}
JSON
"$bin/minirex-node" --robot 0 --start 1.965,7.815,0 --domain "$domain" --out "$work/node" \
  > "$work/node.log" 2>&1 &
node=$!
trap 'kill -9 $node 2>/dev/null || true' EXIT
for run in 1 2; do
  "$bin/cartomatic-sim" run --scenario "$work/scenario.json" --domain "$domain" \
    --attach-timeout 60 --lockstep-timeout 10 --stats "$work/sim$run.json" > "$work/sim$run.log" 2>&1
  kill -0 $node || { echo "FAIL: the node died during simulator run $run"; cat "$work/node.log"; exit 1; }
  # 3 s in 50 ms periods: 60 answers (a few more while the simulator holds at t = 0).
  commands=$(grep -o '"commands": [0-9]*' "$work/sim$run.json" | grep -o '[0-9]*$')
  [ "${commands:-0}" -ge 55 ] || { echo "FAIL: run $run got ${commands:-0} commands"; exit 1; }
  echo "simulator run $run: $commands commands from the node"
done
kill -TERM $node
wait $node && rc=0 || rc=$?
trap - EXIT
[ $rc -eq 0 ] || { echo "FAIL: node exit code $rc after SIGTERM"; cat "$work/node.log"; exit 1; }
grep -q '"clock_regressions": 1' "$work/node/robot_0/stats.json" ||
  { echo "FAIL: the node did not see the clock restart"; cat "$work/node/robot_0/stats.json"; exit 1; }
grep -q "simulated time went back" "$work/node.log"
echo "PASS: the node answered both simulator runs and stopped cleanly"
