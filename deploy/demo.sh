#!/usr/bin/env bash
# Runs the main job: a whole mission (`cartomatic mission`) with 5 MiniRex
# robots on the hospital section floor plan — the simulator and one
# minirex-node per robot as separate processes on DDS — and writes the maps,
# trajectories, coverage curve and summary.json to out/demo
# (docs/operations.md, "Missions"). Headless until the ground station lands.
#
# Usage: deploy/demo.sh [--headless] [--duration SECONDS] [--robots N] [--map MAP.yaml]
#                       [--speed X] [--strategy S] [--out DIR] [other cartomatic mission flags]
# --duration is the mission's time limit in simulated seconds (default: the
# contest's 30 minutes). Without ../shared/data it falls back to a generated
# 14-room building.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

carto_install_packages
carto_build

args=()
has_duration=0 has_robots=0 has_out=0 has_map=0 has_headless=0
while [ $# -gt 0 ]; do
  case "$1" in
    --duration)
      [ $# -ge 2 ] || { say "--duration needs a value (simulated seconds)"; exit 2; }
      args+=(--time-limit "$2"); has_duration=1; shift 2; continue ;;
    --robots) has_robots=1 ;;
    --out) has_out=1 ;;
    --map|--scenario|--generate-building) has_map=1 ;;
    --headless) has_headless=1 ;;
  esac
  args+=("$1")
  shift
done
[ $has_robots -eq 1 ] || args+=(--robots 5)
[ $has_out -eq 1 ] || args+=(--out "$CARTO_ROOT/out/demo")
[ $has_headless -eq 1 ] || args+=(--headless)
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
"$CARTO_BUILD/bin/cartomatic" mission "${args[@]}"
