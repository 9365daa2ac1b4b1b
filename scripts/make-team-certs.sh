#!/usr/bin/env bash
# Makes (or completes) a team's DDS Security material (builtin PKI-DH, Access-Permissions,
# AES-GCM-GMAC):
#   make-team-certs.sh [--laptop NAME]... OUTDIR TEAM ROBOT [ROBOT...]
# OUTDIR/ca.pem, ca_key.pem           the team's CA (identity and permissions CA); made once, kept
# OUTDIR/governance.xml/.p7s          what is protected: every topic (encrypted, authenticated,
#                                     discovery protected; no unauthenticated participants)
# OUTDIR/<NAME>.pem, <NAME>_key.pem   an identity per robot or laptop, signed by the CA; an
#                                     existing identity is reused, never replaced
# OUTDIR/<NAME>_permissions.xml/.p7s  what <NAME> may publish/subscribe (written every run)
# Permissions (issue 23: nothing off a robot may move it):
#   robot   the actuator topics nao/joint_command and nao/leds only in its own partition (its
#           own processes: hal_nao reads them, motion and health write them); every other topic
#           in every partition, but it never writes team/identity_request (issue 18: only the
#           laptop gives a robot another number).
#   laptop  never writes an actuator topic; reads every topic of every robot and writes the rest
#           (tools, tests).
# Domains 0..230 (Cyclone rejects a governance beyond its highest domain id, 230).
# Keys are ECDSA P-256. Every file is owner-only (umask 077). `naostack deploy` runs this with the
# team's robots and the laptop, and installs each robot's own identity only.
set -euo pipefail
umask 077
laptops=()
while [ $# -gt 0 ]; do
  case "$1" in
  --laptop)
    laptops+=("${2:?--laptop needs a NAME}")
    shift 2
    ;;
  *) break ;;
  esac
done
if [ $# -lt 2 ] || { [ $# -lt 3 ] && [ ${#laptops[@]} -eq 0 ]; }; then
  echo "usage: $0 [--laptop NAME]... OUTDIR TEAM ROBOT [ROBOT...]" >&2
  exit 2
fi
out=$1 team=$2
shift 2
robots=("$@")
mkdir -p "$out"
chmod 700 "$out"
cd "$out"
days=3650
if [ ! -f ca.pem ]; then
  openssl ecparam -name prime256v1 -genkey -noout -out ca_key.pem 2>/dev/null
  openssl req -x509 -new -key ca_key.pem -sha256 -days $days -subj "/O=naostack/OU=$team/CN=$team CA" -out ca.pem
fi
cat > governance.xml <<GOV
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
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
GOV
openssl smime -sign -in governance.xml -text -out governance.p7s -signer ca.pem -inkey ca_key.pem
now=$(date -u +%Y-%m-%dT%H:%M:%S)
until=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
domains="<domains><id_range><min>0</min><max>230</max></id_range></domains>"
actuators="<topics><topic>nao/joint_command</topic><topic>nao/leds</topic></topics>"
# Only the laptop changes a robot's identity (naostack replace): a robot may read, never write it.
laptop_only="<topics><topic>team/identity_request</topic></topics>"
any="<partitions><partition>*</partition></partitions>"

identity() {  # NAME: key and certificate, kept when they exist
  local name=$1
  if [ -f "${name}_key.pem" ] && [ -f "$name.pem" ]; then
    return
  fi
  openssl ecparam -name prime256v1 -genkey -noout -out "${name}_key.pem" 2>/dev/null
  openssl req -new -key "${name}_key.pem" -subj "/O=naostack/OU=$team/CN=$name" -out "$name.csr"
  openssl x509 -req -in "$name.csr" -CA ca.pem -CAkey ca_key.pem -CAcreateserial -days $days -sha256 -out "$name.pem" 2>/dev/null
  rm -f "$name.csr"
}

permissions() {  # NAME RULES: the signed grant
  local name=$1 rules=$2
  cat > "${name}_permissions.xml" <<PERM
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="${name}">
      <subject_name>CN=${name},OU=${team},O=naostack</subject_name>
      <validity><not_before>${now}</not_before><not_after>${until}</not_after></validity>
${rules}
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
PERM
  openssl smime -sign -in "${name}_permissions.xml" -text -out "${name}_permissions.p7s" -signer ca.pem -inkey ca_key.pem
}

# Rules are taken in order, the first that matches decides.
for name in "${robots[@]}"; do
  identity "$name"
  own="<partitions><partition>${name}</partition></partitions>"
  permissions "$name" "      <allow_rule>
        ${domains}
        <publish>${actuators}${own}</publish>
        <subscribe>${actuators}${own}</subscribe>
      </allow_rule>
      <deny_rule>
        ${domains}
        <publish>${actuators}${any}</publish>
        <subscribe>${actuators}${any}</subscribe>
      </deny_rule>
      <deny_rule>
        ${domains}
        <publish>${laptop_only}${any}</publish>
      </deny_rule>
      <allow_rule>
        ${domains}
        <publish><topics><topic>*</topic></topics>${any}</publish>
        <subscribe><topics><topic>*</topic></topics>${any}</subscribe>
      </allow_rule>"
done
for name in "${laptops[@]}"; do
  identity "$name"
  permissions "$name" "      <deny_rule>
        ${domains}
        <publish>${actuators}${any}</publish>
      </deny_rule>
      <allow_rule>
        ${domains}
        <publish><topics><topic>*</topic></topics>${any}</publish>
        <subscribe><topics><topic>*</topic></topics>${any}</subscribe>
      </allow_rule>"
done
echo "team $team: CA, governance and identities for ${robots[*]} ${laptops[*]} in $out"
