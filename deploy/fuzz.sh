#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/, clang with ASan + UBSan) in their
# own build folder and runs each for a while on a copy of its seed corpus
# (docs/operations.md "Fuzzing"). A finding (crash, sanitizer report, leak,
# timeout) stops the script with exit 1 and leaves the input in
# build-fuzz/findings/<target>/; add it to tests/fuzz/corpus/<target>/ once fixed.
# Usage: deploy/fuzz.sh [--time S] [--runs N] [--no-build] [TARGET...]
#   --time S   seconds per target (default 60); --runs N: stop after N executions instead
#   --no-build run the targets as built (while another ninja builds the rest)
#   TARGET     names as in tests/fuzz (carmen_log, http_request, ...); default: all
# Prints one line per target: executions, executions/s, wall seconds, coverage
# (cov: edges, ft: features), the work corpus's size, findings.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

time_s=60
runs=""
build=1
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --time) time_s="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --no-build) build=0; shift ;;
    -h|--help) sed -n '2,12p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
case "$time_s" in ''|*[!0-9]*) echo "fuzz.sh: --time must be whole seconds, got '$time_s'" >&2; exit 2 ;; esac
case "$runs" in *[!0-9]*) echo "fuzz.sh: --runs must be a whole number of executions, got '$runs'" >&2; exit 2 ;; esac

FUZZ_BUILD="${CARTO_FUZZ_BUILD:-$CARTO_ROOT/build-fuzz}"
CORPUS="$CARTO_ROOT/tests/fuzz/corpus"
all_targets=()
for f in "$CARTO_ROOT"/tests/fuzz/*_fuzz.cpp; do
  n="$(basename "$f" _fuzz.cpp)"
  all_targets+=("$n")
done
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  [ -f "$CARTO_ROOT/tests/fuzz/${t}_fuzz.cpp" ] ||
    { echo "fuzz.sh: no fuzz target '$t' (have: ${all_targets[*]})" >&2; exit 2; }
done

CXX_FUZZ="${CXX_FUZZ:-$(command -v clang++-14 || command -v clang++ || true)}"
CC_FUZZ="${CC_FUZZ:-$(command -v clang-14 || command -v clang || true)}"
if [ -z "$CXX_FUZZ" ]; then
  say "clang++ not found: installing Debian's clang-14 (libFuzzer and the sanitizers come with it)"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends clang-14
  CXX_FUZZ="$(command -v clang++-14)"
  CC_FUZZ="$(command -v clang-14)"
fi
if [ ! -f "$FUZZ_BUILD/build.ninja" ]; then
  say "Configuring the fuzz build (clang, ASan + UBSan + libFuzzer) in $FUZZ_BUILD"
  launcher=()
  command -v ccache >/dev/null 2>&1 && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  cmake -S "$CARTO_ROOT" -B "$FUZZ_BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER="$CC_FUZZ" -DCMAKE_CXX_COMPILER="$CXX_FUZZ" -DCARTOMATIC_FUZZ=ON \
    -DCARTOMATIC_DATA="$CARTOMATIC_DATA" "${launcher[@]}" >/dev/null
fi
if [ "$build" -eq 1 ]; then
  say "Building ${#targets[@]} fuzz targets (ninja, $(nproc) jobs)"
  ninja -C "$FUZZ_BUILD" -j"$(nproc)" "${targets[@]/%/_fuzz}"
else
  for t in "${targets[@]}"; do
    [ -x "$FUZZ_BUILD/bin/${t}_fuzz" ] ||
      { echo "fuzz.sh: --no-build: $FUZZ_BUILD/bin/${t}_fuzz is not built" >&2; exit 2; }
  done
fi

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
failed=()
for t in "${targets[@]}"; do
  work="$FUZZ_BUILD/corpus/$t"
  findings="$FUZZ_BUILD/findings/$t"
  mkdir -p "$work" "$findings"
  log="$FUZZ_BUILD/findings/$t.log"
  limit=(-max_total_time="$time_s")
  [ -n "$runs" ] && limit=(-runs="$runs")
  if [ -n "$runs" ]; then say "Fuzzing $t ($runs runs)"; else say "Fuzzing $t ($time_s s)"; fi
  # The new inputs go to the work corpus; the committed seeds are read-only.
  start_s=$SECONDS
  corpus_before="$(find "$work" -type f | wc -l)"
  rc=0
  "$FUZZ_BUILD/bin/${t}_fuzz" "${limit[@]}" -rss_limit_mb=2048 -timeout=10 -max_len=65536 \
    -print_final_stats=1 -artifact_prefix="$findings/" "$work" "$CORPUS/$t" >"$log" 2>&1 || rc=$?
  interrupted=0
  if [ "$rc" -eq 0 ]; then
    status="no finding"
  elif grep -q 'libFuzzer: run interrupted' "$log"; then
    # Ctrl-C (SIGINT) or SIGTERM: libFuzzer stops cleanly (exit 72); nothing was found.
    status="interrupted after the executions shown, no finding"
    interrupted=1
  else
    status="FINDING (see $log, input in $findings/)"
    failed+=("$t")
  fi
  execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')"
  rate="$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')"
  cov="$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo '?')"
  ft="$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo '?')"
  corpus_n="$(find "$work" -type f | wc -l)"
  printf 'fuzz %-18s %10s execs %7s/s %6s s  cov %5s ft %6s  corpus %5s (+%s this run)  %s\n' \
    "$t" "$execs" "$rate" "$((SECONDS - start_s))" "$cov" "$ft" "$corpus_n" \
    "$((corpus_n - corpus_before))" "$status"
  if [ "$interrupted" -eq 1 ]; then
    say "Interrupted during $t; the targets after it did not run"
    exit 130
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  say "Findings in: ${failed[*]}"
  exit 1
fi
say "No finding in ${#targets[@]} targets"
