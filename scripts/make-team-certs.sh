#!/usr/bin/env bash
# Makes a team's DDS Security material (builtin PKI-DH, Access-Permissions, AES-GCM-GMAC):
#   make-team-certs.sh OUTDIR TEAM NAME [NAME...]
# OUTDIR/ca.pem, ca_key.pem           the team's CA (identity and permissions CA)
# OUTDIR/governance.xml/.p7s          what is protected: team/*, game/*, nao/* (encrypted,
#                                     authenticated, discovery protected; no unauthenticated peers)
# OUTDIR/<NAME>.pem, <NAME>_key.pem   an identity per robot or laptop, signed by the CA
# OUTDIR/<NAME>_permissions.xml/.p7s  what <NAME> may publish/subscribe (every naostack topic)
# Domains 0..230 (Cyclone rejects a governance beyond its highest domain id, 230).
# Keys are ECDSA P-256. Run once per team; copy OUTDIR/<robot>* and the CA/governance to each robot.
set -euo pipefail
if [ $# -lt 3 ]; then
  echo "usage: $0 OUTDIR TEAM NAME [NAME...]" >&2
  exit 2
fi
out=$1 team=$2
shift 2
mkdir -p "$out"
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
for name in "$@"; do
  subject="/O=naostack/OU=$team/CN=$name"
  openssl ecparam -name prime256v1 -genkey -noout -out "${name}_key.pem" 2>/dev/null
  openssl req -new -key "${name}_key.pem" -subj "$subject" -out "$name.csr"
  openssl x509 -req -in "$name.csr" -CA ca.pem -CAkey ca_key.pem -CAcreateserial -days $days -sha256 -out "$name.pem" 2>/dev/null
  rm -f "$name.csr"
  cat > "${name}_permissions.xml" <<PERM
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="${name}">
      <subject_name>CN=${name},OU=${team},O=naostack</subject_name>
      <validity><not_before>${now}</not_before><not_after>${until}</not_after></validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>230</max></id_range></domains>
        <publish><topics><topic>*</topic></topics><partitions><partition>*</partition></partitions></publish>
        <subscribe><topics><topic>*</topic></topics><partitions><partition>*</partition></partitions></subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
PERM
  openssl smime -sign -in "${name}_permissions.xml" -text -out "${name}_permissions.p7s" -signer ca.pem -inkey ca_key.pem
done
echo "team $team: CA, governance and identities for $* in $out"
