#!/usr/bin/env bash
# DDS Security (issue 18 §6, docs/operations.md "DDS Security"): the test makes
# its own CAs with deploy/dds_security.sh, then pairs a secured listener of
# MissionCommand (robot_0) with senders:
#   1. the fleet's own gcs identity         -> matched, commands received
#   2. a gcs identity from another CA       -> not matched, nothing received
#   3. no security at all                   -> not matched, nothing received
#   4. the fleet's CA but a certificate the rogue CA signed -> refused at creation
# Usage: dds_security_test.sh PROBE DDS_SECURITY_SH WORK_DIR DOMAIN
set -euo pipefail
probe="$1"; security="$2"; work="$3"
export CARTOMATIC_DDS_DOMAIN="$4"
rm -rf "$work"
mkdir -p "$work"
bash "$security" "$work/fleet" gcs robot_0 >/dev/null
bash "$security" "$work/rogue" gcs >/dev/null
# 4: the fleet's configuration with the rogue's certificate and key.
mkdir -p "$work/forged"
cp "$work/rogue/gcs/cert.pem" "$work/rogue/gcs/key.pem" "$work/forged/"
sed -e "s|file:$work/fleet/gcs/cert.pem|file:$work/forged/cert.pem|" \
    -e "s|file:$work/fleet/gcs/key.pem|file:$work/forged/key.pem|" \
    "$work/fleet/gcs/cyclonedds.xml" >"$work/forged/cyclonedds.xml"
grep -q "forged/cert.pem" "$work/forged/cyclonedds.xml"
plain="$(cd "$(dirname "$security")" && pwd)/cyclonedds.xml"

fail=0
check() {  # NAME CONDITION-TEXT: prints and counts a failure.
  if eval "$2"; then echo "ok   $1"; else echo "FAIL $1 ($2)"; fail=1; fi
}
# Listener (secured robot_0) for 20 s; sender for 14 s, 2 s after it.
pair() {  # NAME SENDER_URI
  local name="$1" sender_uri="$2"
  CYCLONEDDS_URI="file://$work/fleet/robot_0/cyclonedds.xml" "$probe" listen 20 \
    >"$work/$name.listen" 2>&1 &
  local lpid=$!
  sleep 2
  set +e
  CYCLONEDDS_URI="$sender_uri" "$probe" send 14 >"$work/$name.send" 2>&1
  echo "exit $?" >>"$work/$name.send"
  set -e
  wait "$lpid" || true
  echo "-- $name: listener: $(head -1 "$work/$name.listen"); sender: $(head -1 "$work/$name.send")"
}
num() { grep -o "$1 [0-9]*" "$2" | head -1 | grep -o '[0-9]*$' || echo -1; }

pair secured "file://$work/fleet/gcs/cyclonedds.xml"
check "secured sender is matched" "[ $(num sent "$work/secured.send") -gt 0 ] && grep -q ' [1-9][0-9]* readers matched' '$work/secured.send'"
check "secured listener receives the commands" "[ $(num received "$work/secured.listen") -gt 0 ]"

pair rogue_ca "file://$work/rogue/gcs/cyclonedds.xml"
check "another CA's identity is not matched" "grep -q ' 0 readers matched' '$work/rogue_ca.send'"
check "nothing from another CA's identity" "[ $(num received "$work/rogue_ca.listen") -eq 0 ] && grep -q ' 0 writers matched' '$work/rogue_ca.listen'"

pair unsecured "file://$plain"
check "an unsecured participant is not matched" "grep -q ' 0 readers matched' '$work/unsecured.send'"
check "nothing from an unsecured participant" "[ $(num received "$work/unsecured.listen") -eq 0 ] && grep -q ' 0 writers matched' '$work/unsecured.listen'"

set +e
CYCLONEDDS_URI="file://$work/forged/cyclonedds.xml" "$probe" send 2 >"$work/forged.send" 2>&1
forged_rc=$?
set -e
echo "-- forged: $(head -1 "$work/forged.send") (exit $forged_rc)"
check "a certificate the fleet's CA did not sign cannot create a participant" "[ $forged_rc -eq 3 ]"

[ "$fail" -eq 0 ] && echo "dds_security_test: 7 passed, 0 failed" || { echo "dds_security_test: failed"; exit 1; }
