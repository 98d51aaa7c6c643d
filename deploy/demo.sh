#!/usr/bin/env bash
# Runs the main job: the ground station (gcs-server), the simulator and 5
# minirex-node processes on the hospital section floor plan, on DDS — through
# `cartomatic mission` (docs/operations.md). It prints the dashboard's URL and
# the operator token; log in, start the mission, watch it, download the maps.
# Ctrl-C stops everything. Outputs (maps, trajectories, coverage, summary.json,
# the ground station's database and archive) land in out/demo.
#
# Usage: deploy/demo.sh [--headless] [--duration SECONDS] [--robots N] [--map MAP.yaml]
#                       [--generate-building ROOMS] [--hospital-floor] [--no-rgbd] [--port P]
#                       [--speed X]
#                       [--strategy S] [--start X,Y[,THETA]] [--out DIR]
#                       [--allow-origin ORIGIN] [other cartomatic mission flags]
# --headless: no operator — the mission starts by itself through the ground
# station and the script ends with it. --duration is the mission's time limit in
# simulated seconds (default: the contest's 30 minutes). Without ../shared/data it
# falls back to a generated 14-room building.
# --robots N: 1..32 (issue 17 §4: `--robots 20` is the 20-robot fleet; the
# dashboard gives each of up to 24 robots its own colour). --hospital-floor runs
# on the generated whole hospital floor instead (5 wings of 24 rooms, ~8,900 m²,
# robot/sim/building_generator.h HospitalFloorOptions; docs/simulator.md).
# --start X,Y[,THETA] puts the robots' start area there (metres in the floor
# plan's frame, heading in radians); by default it is the most open point
# inside the building, away from any open ground drawn around it
# (docs/operations.md "Where the robots start").
# RGB-D is on: the simulated Kinects render frames, the robots send keyframes and
# the dashboard's 3D view (the "3D" switch over the map) shows the coloured 3D map
# growing; map3d.ply is in the downloads afterwards. --no-rgbd runs the 2D mission
# only. The world and the RGB-D settings go into OUT/demo_scenario.json (a
# --scenario FILE of your own is used as it is).
# --allow-origin ORIGIN (repeatable; issue 19): the station also accepts
# WebSocket upgrades from this Origin, e.g. https://app.foxglove.dev for the
# browser build of Foxglove (cartomatic mission passes it on to gcs-server).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

carto_install_packages
# Only the programs the mission runs (and the objects model the robots load):
# not the tests and benchmarks, which a demo does not need.
carto_build cartomatic cartomatic-sim minirex-node gcs-server objects_model
carto_build_web

# The scenario's RGB-D settings (docs/simulator.md, key `rgbd`): the simulated
# Kinect at the mission's resolution and rate.
RGBD_JSON='{"rate_hz": 2, "width": 160, "height": 120}'

json_string() {  # a JSON string literal of $1
  local s=${1//\\/\\\\}
  s=${s//\"/\\\"}
  printf '"%s"' "$s"
}

args=()
robots=5 headless=0 port=8080 rgbd=1 out="$CARTO_ROOT/out/demo"
world_json="" scenario_file=""
while [ $# -gt 0 ]; do
  case "$1" in
    --no-rgbd) rgbd=0; shift; continue ;;
    --map)
      [ $# -ge 2 ] || { say "--map needs a value (MAP.yaml)"; exit 2; }
      [ -f "$2" ] || { say "--map: no file $2"; exit 2; }
      world_json="\"map\": $(json_string "$(cd "$(dirname "$2")" && pwd)/$(basename "$2")")"
      shift 2; continue ;;
    --generate-building)
      [ $# -ge 2 ] || { say "--generate-building needs a value (rooms)"; exit 2; }
      [[ "$2" =~ ^[0-9]+$ ]] || { say "--generate-building: '$2' is not a number of rooms"; exit 2; }
      world_json="\"building\": {\"rooms\": $2}"
      shift 2; continue ;;
    --hospital-floor)  # Issue 17 §4: sim::HospitalFloorOptions, seed 3 (as scale_bench).
      world_json='"building": {"seed": 3, "wings": 5, "rooms": 24, "length": 120.0, "resolution": 0.05, "wall_cells": 3, "min_room_depth": 5.0, "max_room_depth": 7.0}'
      shift; continue ;;
    --scenario)
      [ $# -ge 2 ] || { say "--scenario needs a value (FILE)"; exit 2; }
      scenario_file="$2"; shift 2; continue ;;
    --out)
      [ $# -ge 2 ] || { say "--out needs a value (DIR)"; exit 2; }
      out="$2"; shift 2; continue ;;
    --robots)
      [ $# -ge 2 ] || { say "--robots needs a value"; exit 2; }
      [[ "$2" =~ ^[0-9]+$ ]] && [ "$2" -ge 1 ] && [ "$2" -le 32 ] ||
        { say "--robots: '$2' is not a robot count (1..32)"; exit 2; }
      robots="$2"; shift 2; continue ;;
    --duration)
      [ $# -ge 2 ] || { say "--duration needs a value (simulated seconds)"; exit 2; }
      args+=(--time-limit "$2"); shift 2; continue ;;
    --port)
      [ $# -ge 2 ] || { say "--port needs a value"; exit 2; }
      port="$2"; shift 2; continue ;;
    --headless) headless=1; shift; continue ;;
    --allow-origin)  # Issue 19: checked by cartomatic mission, passed on to gcs-server.
      [ $# -ge 2 ] || { say "--allow-origin needs a value (e.g. https://app.foxglove.dev)"; exit 2; }
      args+=(--allow-origin "$2"); shift 2; continue ;;
    --start)  # Issue 17 §6: checked by cartomatic mission (X,Y[,THETA], inside the plan).
      [ $# -ge 2 ] || { say "--start needs a value (X,Y[,THETA])"; exit 2; }
      args+=(--start "$2"); shift 2; continue ;;
  esac
  args+=("$1")
  shift
done
args+=(--robots "$robots" --out "$out")
# The ground station is always there; with an operator, the mission waits for
# the dashboard's start and everything stays up afterwards for the downloads.
args+=(--gcs-port "$port")
[ $headless -eq 1 ] || args+=(--operator)
if [ -n "$scenario_file" ]; then
  args+=(--scenario "$scenario_file")
else
  if [ -z "$world_json" ]; then
    map="$CARTOMATIC_DATA/maps/hospital_section.yaml"
    if [ -f "$map" ]; then
      world_json="\"map\": $(json_string "$map")"
    else
      say "No floor plan at $map: using a generated 14-room building"
      world_json="\"building\": {\"rooms\": 14}"
    fi
  fi
  mkdir -p "$out"
  scenario="$out/demo_scenario.json"
  if [ $rgbd -eq 1 ]; then
    printf '{%s, "robots": %s, "rgbd": %s}\n' "$world_json" "$robots" "$RGBD_JSON" >"$scenario"
    say "RGB-D on: the dashboard's 3D view shows the 3D map; map3d.ply is offered afterwards"
  else
    printf '{%s, "robots": %s}\n' "$world_json" "$robots" >"$scenario"
  fi
  args+=(--scenario "$scenario")
fi
say "Running: cartomatic mission ${args[*]}"
exec "$CARTO_BUILD/bin/cartomatic" mission "${args[@]}"
