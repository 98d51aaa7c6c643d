#!/usr/bin/env bash
# Runs the main job: the ground station (gcs-server), the simulator and 5
# minirex-node processes on the hospital section floor plan, on DDS — through
# `cartomatic mission` (docs/operations.md). It prints the dashboard's URL and
# the operator token; log in, start the mission, watch it, download the maps.
# Ctrl-C stops everything. Outputs (maps, trajectories, coverage, summary.json,
# the ground station's database and archive) land in out/demo.
#
# Usage: deploy/demo.sh [--headless] [--duration SECONDS] [--robots N] [--map MAP.yaml]
#                       [--port P] [--speed X] [--strategy S] [--out DIR] [other cartomatic mission flags]
# --headless: no operator — the mission starts by itself through the ground
# station and the script ends with it. --duration is the mission's time limit in
# simulated seconds (default: the contest's 30 minutes). Without ../shared/data it
# falls back to a generated 14-room building.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

carto_install_packages
carto_build
carto_build_web

args=()
has_robots=0 has_out=0 has_map=0 headless=0 port=8080
while [ $# -gt 0 ]; do
  case "$1" in
    --duration)
      [ $# -ge 2 ] || { say "--duration needs a value (simulated seconds)"; exit 2; }
      args+=(--time-limit "$2"); shift 2; continue ;;
    --port)
      [ $# -ge 2 ] || { say "--port needs a value"; exit 2; }
      port="$2"; shift 2; continue ;;
    --headless) headless=1; shift; continue ;;
    --robots) has_robots=1 ;;
    --out) has_out=1 ;;
    --map|--scenario|--generate-building) has_map=1 ;;
  esac
  args+=("$1")
  shift
done
[ $has_robots -eq 1 ] || args+=(--robots 5)
[ $has_out -eq 1 ] || args+=(--out "$CARTO_ROOT/out/demo")
# The ground station is always there; with an operator, the mission waits for
# the dashboard's start and everything stays up afterwards for the downloads.
args+=(--gcs-port "$port")
[ $headless -eq 1 ] || args+=(--operator)
if [ $has_map -eq 0 ]; then
  map="$CARTOMATIC_DATA/maps/hospital_section.yaml"
  if [ -f "$map" ]; then
    args+=(--map "$map")
  else
    say "No floor plan at $map: using a generated 14-room building"
    args+=(--generate-building 14)
  fi
fi
say "Running: cartomatic mission ${args[*]}"
exec "$CARTO_BUILD/bin/cartomatic" mission "${args[@]}"
