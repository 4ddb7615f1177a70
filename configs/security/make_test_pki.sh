#!/bin/bash
# Creates a test PKI for DDS Security (docs/SECURITY.md) with openssl, in OUT_DIR:
#   identity_ca.pem, permissions_ca.pem         the two CAs (self-signed, EC P-256)
#   <host>.pem, <host>_key.pem                  identity certificates of HOSTS (default: arm
#                                               perception planner), plus `outsider`: valid
#                                               certificate, permitted to read only
#   governance.p7s, permissions.p7s             governance and permissions, signed by the
#                                               permissions CA (the .xml beside them)
#   rogue/                                      an intruder with its own CA: identity_ca.pem,
#                                               intruder.pem, intruder_key.pem, permissions_ca.pem,
#                                               governance.p7s, permissions.p7s
# Permissions: every host may read and write every sm/ topic except the driver's command topic
# sm/controller/command, which only COMMAND_HOST (default: arm, where the controller runs) may
# write. Test keys only: never use them for a real arm.
#   make_test_pki.sh OUT_DIR [HOSTS...]     (env COMMAND_HOST, DOMAIN_MAX)
set -euo pipefail
out=$1
shift
hosts=("$@")
[ $# -eq 0 ] && hosts=(arm perception planner)
command_host=${COMMAND_HOST:-arm}
domain_max=${DOMAIN_MAX:-230}
mkdir -p "$out/rogue"
cd "$out"

subject() { echo "/C=DE/O=selfmotion test/CN=$1"; }
permissions_subject() { echo "CN=$1,O=selfmotion test,C=DE"; }

make_ca() {  # make_ca FILE_STEM CN
  openssl ecparam -name prime256v1 -genkey -noout -out "$1_key.pem"
  openssl req -x509 -new -key "$1_key.pem" -sha256 -days 3650 -subj "$(subject "$2")" -out "$1.pem" 2>/dev/null
}

make_identity() {  # make_identity CA_STEM NAME
  openssl ecparam -name prime256v1 -genkey -noout -out "$2_key.pem"
  openssl req -new -key "$2_key.pem" -subj "$(subject "$2")" -out "$2.csr" 2>/dev/null
  openssl x509 -req -in "$2.csr" -CA "$1.pem" -CAkey "$1_key.pem" -CAcreateserial -sha256 -days 3650 \
    -out "$2.pem" 2>/dev/null
  rm -f "$2.csr"
}

sign() {  # sign CA_STEM FILE.xml -> FILE.p7s (S/MIME, clear-signed, as DDS Security expects)
  openssl smime -sign -in "$2" -text -out "${2%.xml}.p7s" -signer "$1.pem" -inkey "$1_key.pem"
}

domains="<domains><id_range><min>0</min><max>$domain_max</max></id_range></domains>"

write_governance() {
  cat >"$1" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      $domains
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
          <metadata_protection_kind>SIGN</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
}

validity="<validity><not_before>2020-01-01T00:00:00</not_before><not_after>2040-01-01T00:00:00</not_after></validity>"
all_topics="<publish><topics><topic>*</topic></topics></publish><subscribe><topics><topic>*</topic></topics></subscribe>"

grant() {  # grant NAME KIND: writer (all topics), host (all but the command topic), reader (read only)
  local rules
  case $2 in
    writer) rules="<allow_rule>$domains$all_topics</allow_rule>" ;;
    host) rules="<deny_rule>$domains<publish><topics><topic>sm/controller/command</topic></topics></publish></deny_rule>
      <allow_rule>$domains$all_topics</allow_rule>" ;;
    reader) rules="<allow_rule>$domains<subscribe><topics><topic>*</topic></topics></subscribe></allow_rule>" ;;
  esac
  cat <<XML
    <grant name="$1">
      <subject_name>$(permissions_subject "$1")</subject_name>
      $validity
      $rules
      <default>DENY</default>
    </grant>
XML
}

write_permissions() {  # write_permissions FILE GRANTS...
  local f=$1
  shift
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
    echo '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">'
    echo '  <permissions>'
    printf '%s\n' "$@"
    echo '  </permissions>'
    echo '</dds>'
  } >"$f"
}

make_ca identity_ca "selfmotion test identity CA"
make_ca permissions_ca "selfmotion test permissions CA"
grants=()
for h in "${hosts[@]}" outsider; do
  make_identity identity_ca "$h"
  if [ "$h" = outsider ]; then grants+=("$(grant "$h" reader)")
  elif [ "$h" = "$command_host" ]; then grants+=("$(grant "$h" writer)")
  else grants+=("$(grant "$h" host)"); fi
done
write_governance governance.xml
write_permissions permissions.xml "${grants[@]}"
sign permissions_ca governance.xml
sign permissions_ca permissions.xml

# The intruder: a consistent security set of its own, not trusted by the graph's hosts.
cd rogue
make_ca identity_ca "rogue identity CA"
make_ca permissions_ca "rogue permissions CA"
make_identity identity_ca intruder
write_governance governance.xml
write_permissions permissions.xml "$(grant intruder writer)"
sign permissions_ca governance.xml
sign permissions_ca permissions.xml
cd ..
rm -f ./*.srl rogue/*.srl
echo "test PKI in $(pwd): hosts ${hosts[*]}, outsider (read only), rogue/intruder; $command_host writes sm/controller/command"
