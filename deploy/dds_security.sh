#!/usr/bin/env bash
# DDS Security for a Cart-O-matic fleet (issue 18 §6, docs/operations.md "DDS
# Security"): makes, with openssl, an identity CA and a permissions CA, one
# identity certificate and key per participant name, a governance document
# (authentication required, join and topic access controlled, discovery,
# liveliness and data encrypted) and a permissions document granting each
# name the fleet's topics, both signed by the permissions CA (S/MIME), and one
# Cyclone configuration per name loading Debian's plugins
# (libdds_security_{auth,ac,crypto}.so). A process runs secured with
#   CYCLONEDDS_URI=file://DIR/NAME/cyclonedds.xml
# Usage: deploy/dds_security.sh [--days N] [--domains MIN-MAX] DIR NAME...
#   e.g.  deploy/dds_security.sh /etc/cartomatic/dds gcs sim robot_0 robot_1 robot_2 runner
# Re-running keeps the CAs in DIR/ca and adds or replaces the named identities
# (the permissions then grant exactly the names given this time).
set -euo pipefail

days=365
# Cyclone's access-control plugin cannot parse a governance document whose
# domain range goes above 230 ("Can not parse governance file", code 137; seen
# 2026-12-21 with 0-232), although a participant without security accepts up to
# 232: secured missions use domains 0..230.
domains="0-230"
while [ $# -gt 0 ]; do
  case "$1" in
    --days) days="$2"; shift 2 ;;
    --domains) domains="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    -*) echo "dds_security.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
    *) break ;;
  esac
done
if [ $# -lt 2 ]; then
  echo "dds_security.sh: usage: dds_security.sh [--days N] [--domains MIN-MAX] DIR NAME..." >&2
  exit 2
fi
dir="$1"; shift
names=("$@")
for n in "${names[@]}"; do
  [[ "$n" =~ ^[A-Za-z0-9_.-]{1,64}$ ]] ||
    { echo "dds_security.sh: participant name '$n': letters, digits, '_', '.', '-' only" >&2; exit 2; }
done
[[ "$days" =~ ^[0-9]+$ ]] && [ "$days" -ge 1 ] ||
  { echo "dds_security.sh: --days must be a whole number >= 1, got '$days'" >&2; exit 2; }
[[ "$domains" =~ ^([0-9]+)-([0-9]+)$ ]] && [ "${BASH_REMATCH[1]}" -le "${BASH_REMATCH[2]}" ] ||
  { echo "dds_security.sh: --domains must be MIN-MAX, got '$domains'" >&2; exit 2; }
dmin="${BASH_REMATCH[1]}"; dmax="${BASH_REMATCH[2]}"
command -v openssl >/dev/null || { echo "dds_security.sh: openssl not found (apt-get install openssl)" >&2; exit 2; }
plugins="${CARTO_DDS_SECURITY_LIBDIR:-/usr/lib/x86_64-linux-gnu/libddsc0debian}"
for p in auth ac crypto; do
  [ -f "$plugins/libdds_security_$p.so" ] ||
    { echo "dds_security.sh: $plugins/libdds_security_$p.so not found (Debian's libddsc0debian ships it)" >&2; exit 2; }
done

umask 077
mkdir -p "$dir/ca"
dir="$(cd "$dir" && pwd)"
ca="$dir/ca"
ossl() { openssl "$@" 2>/dev/null; }

# The CAs (EC P-256, self-signed), made once.
for which in identity permissions; do
  if [ ! -f "$ca/${which}_ca.pem" ]; then
    ossl ecparam -name prime256v1 -genkey -noout -out "$ca/${which}_ca_key.pem"
    ossl req -x509 -new -key "$ca/${which}_ca_key.pem" -days "$((days * 2))" -sha256 \
      -subj "/C=NL/O=Cartomatic/CN=Cartomatic ${which} CA" -out "$ca/${which}_ca.pem"
  fi
done

now="$(date -u +%Y-%m-%dT%H:%M:%S)"
until="$(date -u -d "+${days} days" +%Y-%m-%dT%H:%M:%S)"

# Governance: nobody joins unauthenticated; everything on the wire encrypted.
cat > "$dir/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML

# Permissions: one grant per name, every fleet topic, nothing else.
{
  cat <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
XML
  for n in "${names[@]}"; do
    cat <<XML
    <grant name="cartomatic_$n">
      <subject_name>CN=$n,O=Cartomatic,C=NL</subject_name>
      <validity><not_before>$now</not_before><not_after>$until</not_after></validity>
      <allow_rule>
        <domains><id_range><min>$dmin</min><max>$dmax</max></id_range></domains>
        <publish><topics><topic>*</topic></topics></publish>
        <subscribe><topics><topic>*</topic></topics></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
XML
  done
  echo "  </permissions>"
  echo "</dds>"
} > "$dir/permissions.xml"

for doc in governance permissions; do
  ossl smime -sign -in "$dir/$doc.xml" -text -out "$dir/$doc.p7s" \
    -signer "$ca/permissions_ca.pem" -inkey "$ca/permissions_ca_key.pem"
done

for n in "${names[@]}"; do
  d="$dir/$n"
  mkdir -p "$d"
  ossl ecparam -name prime256v1 -genkey -noout -out "$d/key.pem"
  ossl req -new -key "$d/key.pem" -subj "/C=NL/O=Cartomatic/CN=$n" -out "$d/req.csr"
  ossl x509 -req -in "$d/req.csr" -CA "$ca/identity_ca.pem" -CAkey "$ca/identity_ca_key.pem" \
    -CAcreateserial -days "$days" -sha256 -out "$d/cert.pem"
  rm -f "$d/req.csr"
  cat > "$d/cyclonedds.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<!-- Cart-O-matic participant '$n', secured (deploy/dds_security.sh). Loopback
     settings as deploy/cyclonedds.xml; replace lo by the fleet's interface. -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces><NetworkInterface name="lo" multicast="true"/></Interfaces>
      <AllowMulticast>true</AllowMulticast>
    </General>
    <SharedMemory><Enable>false</Enable></SharedMemory>
    <Tracing><Verbosity>none</Verbosity></Tracing>
    <Security>
      <Authentication>
        <Library path="$plugins/libdds_security_auth.so" initFunction="init_authentication" finalizeFunction="finalize_authentication"/>
        <IdentityCA>file:$ca/identity_ca.pem</IdentityCA>
        <IdentityCertificate>file:$d/cert.pem</IdentityCertificate>
        <PrivateKey>file:$d/key.pem</PrivateKey>
      </Authentication>
      <AccessControl>
        <Library path="$plugins/libdds_security_ac.so" initFunction="init_access_control" finalizeFunction="finalize_access_control"/>
        <PermissionsCA>file:$ca/permissions_ca.pem</PermissionsCA>
        <Governance>file:$dir/governance.p7s</Governance>
        <Permissions>file:$dir/permissions.p7s</Permissions>
      </AccessControl>
      <Cryptographic>
        <Library path="$plugins/libdds_security_crypto.so" initFunction="init_crypto" finalizeFunction="finalize_crypto"/>
      </Cryptographic>
    </Security>
  </Domain>
</CycloneDDS>
XML
done
echo "dds_security.sh: CAs in $ca; identities for ${names[*]}; run each as CYCLONEDDS_URI=file://$dir/NAME/cyclonedds.xml"
