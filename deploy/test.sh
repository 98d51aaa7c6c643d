#!/usr/bin/env bash
# Builds the project and runs every test (unit, multi-process, benchmarks' smoke runs).
# Usage: deploy/test.sh [extra ctest arguments, e.g. -R core_ or -L unit]
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

carto_install_packages
carto_build
carto_build_web

if [ ! -d "$CARTOMATIC_DATA" ]; then
  say "Reference data not found at $CARTOMATIC_DATA: tests that need it will be skipped"
fi
say "Running tests (ctest, $(nproc) in parallel)"
cd "$CARTO_BUILD"
ctest --output-on-failure -j"$(nproc)" --timeout 600 "$@"
say "All tests passed"
