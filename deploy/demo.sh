#!/usr/bin/env bash
# Runs the main job. Today: the MiniRex world simulator with 5 robots on the
# hospital section floor plan, driving a scripted wander, and writes a PNG of
# the world with each robot's path.
#
# Usage: deploy/demo.sh [--headless] [--duration SECONDS] [--robots N] [--map MAP.yaml] [--out DIR]
# Without ../shared/data it falls back to a generated 14-room building.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

carto_install_packages
carto_build

args=("$@")
has_flag() { local f; for f in "${args[@]}"; do [ "$f" = "$1" ] && return 0; done; return 1; }
has_flag --duration || args+=(--duration 60)
has_flag --robots || args+=(--robots 5)
has_flag --out || args+=(--out "$CARTO_ROOT/out/demo")
if ! has_flag --map; then
  map="$CARTOMATIC_DATA/maps/hospital_section.yaml"
  if [ -f "$map" ]; then
    args+=(--map "$map")
  else
    say "No floor plan at $map: using a generated 14-room building"
    args+=(--generate-building 14)
  fi
fi
say "Running: cartomatic-sim ${args[*]}"
"$CARTO_BUILD/bin/cartomatic-sim" wander "${args[@]}"
