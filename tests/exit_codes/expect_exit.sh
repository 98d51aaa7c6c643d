#!/usr/bin/env bash
# One row of the exit-code table (docs/operations.md "Exit codes"): runs a
# command and checks its exit code and that stderr+stdout name the problem.
#   expect_exit.sh CODE SUBSTRING [--needs PATH] [--fifo PATH] -- COMMAND ARGS...
# --needs PATH skips the row (exit 77, CTest's SKIP_RETURN_CODE) when PATH, a
# file of the reference data (../shared/data), is missing.
# --fifo PATH makes a FIFO at PATH first (nothing ever writes to it: a reader
# that blocks on it would hang until CTest's timeout).
set -u
expected=$1
substring=$2
shift 2
if [[ ${1:-} == --needs ]]; then
  if [[ ! -e $2 ]]; then
    echo "SKIP: $2 is missing (the reference data, CARTOMATIC_DATA)"
    exit 77
  fi
  shift 2
fi
if [[ ${1:-} == --fifo ]]; then
  rm -f "$2"
  mkdir -p "$(dirname "$2")"
  mkfifo "$2"
  shift 2
fi
[[ ${1:-} == -- ]] && shift
output=$(timeout 60 "$@" 2>&1)
code=$?
echo "$output" | tail -5
if [[ $code -ne $expected ]]; then
  echo "FAIL: exit code $code, expected $expected: $*"
  exit 1
fi
if [[ -n $substring && $output != *"$substring"* ]]; then
  echo "FAIL: output does not contain '$substring': $*"
  exit 1
fi
echo "ok: exit code $code"
