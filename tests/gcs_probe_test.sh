#!/usr/bin/env bash
# Probes of a real gcs-server as an attacker and an unlucky operator would
# (issue 18 §3, harden5; docs/operations.md "New probes of the same classes"):
#   - the operator token never reaches the station's log; the data folder is
#     0700 and its files 0600;
#   - a second station on the same data folder is refused (exit 1, naming it);
#   - HTTP: a chunked body, two pipelined requests on one connection, a header
#     flood, an oversized chunked body, a JSON body nested 30k deep, a body that
#     is not UTF-8: each answered with its 4xx, never a 500, a hang or a crash,
#     and the station still answers afterwards.
# Usage: gcs_probe_test.sh GCS_SERVER WORK_DIR DOMAIN
# Waits for states (the "listening" line, the second station's exit) with
# generous caps; no result depends on wall-clock timing.
set -uo pipefail
gcs="$1"; work="$2"; domain="$3"
rm -rf "$work"
mkdir -p "$work"
fail=0
check() {  # NAME CONDITION-TEXT
  if eval "$2"; then echo "ok   $1"; else echo "FAIL $1 ($2)"; fail=1; fi
}
cleanup() { [[ -n ${pid:-} ]] && kill "$pid" 2>/dev/null; wait 2>/dev/null; }
trap cleanup EXIT

"$gcs" --data-dir "$work/gcs" --bind 127.0.0.1 --port 0 --domain "$domain" \
  2>"$work/gcs.log" &
pid=$!
port=""
for _ in $(seq 1 600); do  # Up to 60 s for the "listening" line.
  port=$(sed -n 's|.*listening on http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$work/gcs.log")
  [[ -n $port ]] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
if [[ -z $port ]]; then
  echo "FAIL gcs-server did not start:"; cat "$work/gcs.log"; exit 1
fi
base="http://127.0.0.1:$port"
token=$(cat "$work/gcs/token")

check "the token is not in the log" "! grep -qF '$token' '$work/gcs.log'"
check "data folder 0700" "[[ \$(stat -c %a '$work/gcs') == 700 ]]"
for f in "$work"/gcs/*; do
  [[ -f $f ]] && check "$(basename "$f") 0600" "[[ \$(stat -c %a '$f') == 600 ]]"
done

# A second station on the same data folder.
timeout 60 "$gcs" --data-dir "$work/gcs" --bind 127.0.0.1 --port 0 --domain "$domain" \
  >"$work/gcs2.log" 2>&1
code=$?
check "a second station on the folder exits 1" "[[ $code -eq 1 ]]"
check "… naming the holder" "grep -q 'in use by another gcs-server (pid $pid)' '$work/gcs2.log'"

status() { curl -s -o /dev/null -w '%{http_code}' --max-time 30 "$@"; }
json=(-H 'Content-Type: application/json' -H "Origin: $base")
code=$(status -X POST "${json[@]}" -H 'Transfer-Encoding: chunked' \
  --data-binary '{"token":"wrong"}' "$base/api/v1/login")
check "chunked login body -> 401 ($code)" "[[ $code == 401 ]]"
sleep 1.1  # The wrong token above started this address's backoff (5 free, then 1 s).

# Two requests in one write on one connection: two answers, in order.
answers=$(exec 3<>"/dev/tcp/127.0.0.1/$port"
  printf 'GET /api/v1/health HTTP/1.1\r\nHost: x\r\n\r\nGET /api/v1/nope HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n' >&3
  timeout 30 cat <&3 | grep -ao 'HTTP/1.1 [0-9][0-9][0-9]' | tr '\n' ' ')
check "pipelined: 200 then 404 ($answers)" "[[ '$answers' == 'HTTP/1.1 200 HTTP/1.1 404 ' ]]"

headers=()
for i in $(seq 1 400); do headers+=(-H "X-Flood-$i: $(printf '%060d' "$i")"); done
code=$(status "${headers[@]}" "$base/api/v1/health")
check "header flood (400 headers, 26 KB) -> 431 ($code)" "[[ $code == 431 ]]"

head -c 200000 /dev/zero | tr '\0' 'a' >"$work/big.txt"
code=$(status -X POST "${json[@]}" -H 'Transfer-Encoding: chunked' -H "Authorization: Bearer $token" \
  --data-binary @"$work/big.txt" "$base/api/v1/missions")
check "chunked body of 200 KB -> 413 ($code)" "[[ $code == 413 ]]"

deep=$(printf '%*s' 30000 '' | tr ' ' '[')$(printf '%*s' 30000 '' | tr ' ' ']')
printf '{"robots":%s}' "$deep" >"$work/deep.json"
code=$(status -X POST "${json[@]}" -H "Authorization: Bearer $token" \
  --data-binary @"$work/deep.json" "$base/api/v1/missions")
check "JSON nested 30k deep -> 400 ($code)" "[[ $code == 400 ]]"

printf '{"robots":1,"strategy":"\xff\xfe"}' >"$work/bad_utf8.json"
code=$(status -X POST "${json[@]}" -H "Authorization: Bearer $token" \
  --data-binary @"$work/bad_utf8.json" "$base/api/v1/missions")
check "body not UTF-8 -> 400 ($code)" "[[ $code == 400 ]]"

check "still answering" "[[ \$(status $base/api/v1/health) == 200 ]]"
check "still running" "kill -0 $pid"
check "no 500 in the log" "! grep -q ' 500 ' '$work/gcs.log'"
kill "$pid"
wait "$pid"
code=$?
pid=""
check "clean exit on SIGTERM ($code)" "[[ $code -eq 0 ]]"
exit $fail
