#!/bin/sh
# Writes an SROS2-layout keystore (DDS Security: PKI-DH authentication, signed governance and
# permissions, AES-GCM-GMAC) with openssl only.
#
#   launch_scripts/make_keystore.sh DIR
#
# Layout (the one `ros2 security create_keystore` / `create_enclave` write, and that rcl reads
# through ROS_SECURITY_KEYSTORE + the enclave name):
#   DIR/public/{identity_ca,permissions_ca}.cert.pem   DIR/private/{identity_ca,permissions_ca}.key.pem
#   DIR/enclaves/governance.xml, governance.p7s
#   DIR/enclaves/<enclave>/{identity_ca.cert.pem, permissions_ca.cert.pem, cert.pem, key.pem,
#                           governance.p7s, permissions.xml, permissions.p7s}
# Enclaves (docs/security.md has the policy of each):
#   /metro_ride          the node: subscribes /train/*, /clock, /ride/measured/imu and the
#                        bogie IMUs /ride/measured/bogie_{front,rear}/imu; publishes
#                        /ride/*, /diagnostics, /rosout, /parameter_events; its parameter services
#   /peers/telemetry     publishes /train/speed and /train/load, reads /ride/*
#   /peers/monitor       reads /ride/comfort only (not /train/load)
#   /peers/no_speed      publishes /train/load but not /train/speed, reads /ride/*
#   /peers/foreign       like telemetry, but its identity certificate comes from another CA
#                        (DIR/foreign_ca/), which the node does not trust
# The fleet link (Zenoh over mutual TLS, docs/fleet.md "Security"), from a fleet CA of its own:
#   DIR/fleet/ca.cert.pem                the fleet CA (its key: DIR/private/fleet_ca.key.pem)
#   DIR/fleet/centre/{cert,key}.pem      CN metro-fleet-centre, the control centre's router; its
#                                        subjectAltName is METRO_RIDE_FLEET_CENTRE_NAMES
#   DIR/fleet/console/{cert,key}.pem     CN metro-fleet-console: reads the fleet, never publishes
#   DIR/fleet/cars/<line>/<car_id>/{cert,key}.pem   CN metro/<line>/<car_id>, one per car of
#                                        METRO_RIDE_FLEET_CARS
#   DIR/fleet/roster.yaml                those cars: what `metro_ride fleet --keystore DIR` admits
#   DIR/foreign_fleet/fleet/...          a keystore with a certificate of the same name for each
#                                        car, issued by a CA the centre does not trust (it trusts
#                                        the real fleet CA, so only the centre's check refuses it)
# Keys are unencrypted PKCS#8 EC P-256 (what RustDDS reads; SROS2 uses the same curve). Files
# are signed as S/MIME (multipart/signed, detached, text), as SROS2 signs them.
# Variables: METRO_RIDE_DDS_DOMAINS (domain ids the policy covers, default 0-232: every id
# ROS 2 allows), METRO_RIDE_KEYSTORE_DAYS (certificate validity, default 3650),
# METRO_RIDE_DATA_PROTECTION (the governance's data_protection_kind: ENCRYPT, SROS2's default,
# SIGN or NONE), METRO_RIDE_FLEET_CARS (the cars, "<line>/<car_id> ...", default
# "green/car01 green/car02"), METRO_RIDE_FLEET_CENTRE_NAMES (the centre certificate's
# subjectAltName, default "DNS:localhost,IP:127.0.0.1,IP:::1": every name or address cars use
# in their tls/ endpoints).
set -eu

die() {
    echo "make_keystore.sh: error: $*" >&2
    exit 2
}

[ $# -eq 1 ] || die "usage: make_keystore.sh DIR"
command -v openssl >/dev/null 2>&1 || die "openssl not found"
ks=$1
[ ! -e "$ks/enclaves" ] || die "$ks/enclaves exists already: remove DIR or choose another"
days=${METRO_RIDE_KEYSTORE_DAYS:-3650}
domains=${METRO_RIDE_DDS_DOMAINS:-0-232}
dom_min=${domains%-*}
dom_max=${domains#*-}
data_protection=${METRO_RIDE_DATA_PROTECTION:-ENCRYPT}
case "$data_protection" in
    ENCRYPT | SIGN | NONE) ;;
    *) die "METRO_RIDE_DATA_PROTECTION=$data_protection: expected ENCRYPT, SIGN or NONE" ;;
esac
fleet_cars=${METRO_RIDE_FLEET_CARS:-green/car01 green/car02}
centre_names=${METRO_RIDE_FLEET_CENTRE_NAMES:-DNS:localhost,IP:127.0.0.1,IP:::1}
for car in $fleet_cars; do
    printf '%s\n' "$car" | grep -Eqx '[A-Za-z0-9_-]{1,64}/[A-Za-z0-9_-]{1,64}' ||
        die "METRO_RIDE_FLEET_CARS: \"$car\" is not <line>/<car_id> (1-64 of A-Z a-z 0-9 _ - each)"
done
mkdir -p "$ks/public" "$ks/private" "$ks/enclaves" "$ks/foreign_ca"
umask 077

# new_key FILE: an unencrypted PKCS#8 EC P-256 private key.
new_key() {
    openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null
}

# new_ca NAME KEY CERT: a self-signed CA.
new_ca() {
    new_key "$2"
    openssl req -new -x509 -sha256 -days "$days" -key "$2" -out "$3" -subj "/CN=$1" \
        -addext "basicConstraints=critical,CA:TRUE" 2>/dev/null
}

# sign_smime CA_CERT CA_KEY IN OUT: S/MIME detached signature, as SROS2 writes governance.p7s.
sign_smime() {
    openssl smime -sign -text -in "$3" -out "$4" -signer "$1" -inkey "$2" -md sha256
}

new_ca "metro_ride identity CA" "$ks/private/identity_ca.key.pem" "$ks/public/identity_ca.cert.pem"
new_ca "metro_ride permissions CA" "$ks/private/permissions_ca.key.pem" "$ks/public/permissions_ca.cert.pem"
new_ca "foreign identity CA" "$ks/foreign_ca/identity_ca.key.pem" "$ks/foreign_ca/identity_ca.cert.pem"

# The governance (SROS2's default rules): every topic with access control, discovery,
# liveliness, metadata and data encrypted, RTPS messages signed, no unauthenticated participant.
cat >"$ks/enclaves/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id_range><min>$dom_min</min><max>$dom_max</max></id_range>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>$data_protection</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign_smime "$ks/public/permissions_ca.cert.pem" "$ks/private/permissions_ca.key.pem" \
    "$ks/enclaves/governance.xml" "$ks/enclaves/governance.p7s"

# rule PUBLISH_TOPICS SUBSCRIBE_TOPICS: one allow rule (topic lists space-separated).
rule() {
    {
        echo "        <allow_rule>"
        echo "          <domains><id_range><min>$dom_min</min><max>$dom_max</max></id_range></domains>"
        if [ -n "$1" ]; then
            printf '          <publish><topics>'
            for t in $1; do printf '<topic>%s</topic>' "$t"; done
            printf '</topics></publish>\n'
        fi
        if [ -n "$2" ]; then
            printf '          <subscribe><topics>'
            for t in $2; do printf '<topic>%s</topic>' "$t"; done
            printf '</topics></subscribe>\n'
        fi
        echo "        </allow_rule>"
    }
}

# enclave NAME ID_CA_KEY ID_CA_CERT PUBLISH SUBSCRIBE: the enclave directory, its identity
# certificate (CN = the enclave name, as SROS2 does) and its signed permissions.
enclave() {
    name=$1
    dir=$ks/enclaves${name}
    mkdir -p "$dir"
    new_key "$dir/key.pem"
    # -subj separates RDNs with '/': the enclave name's slashes are escaped.
    subj="/CN=$(printf '%s' "$name" | sed 's|/|\\/|g')"
    openssl req -new -sha256 -key "$dir/key.pem" -subj "$subj" -out "$dir/req.csr" 2>/dev/null
    printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature,keyAgreement\n' >"$dir/ext.cnf"
    openssl x509 -req -sha256 -days "$days" -in "$dir/req.csr" -CA "$3" -CAkey "$2" \
        -set_serial "0x$(openssl rand -hex 8)" -extfile "$dir/ext.cnf" -out "$dir/cert.pem" 2>/dev/null
    rm -f "$dir/req.csr" "$dir/ext.cnf"
    cp "$3" "$dir/identity_ca.cert.pem"
    cp "$ks/public/permissions_ca.cert.pem" "$dir/permissions_ca.cert.pem"
    cp "$ks/enclaves/governance.p7s" "$dir/governance.p7s"
    not_before=$(date -u +%Y-%m-%dT%H:%M:%S)
    not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
    {
        echo '<?xml version="1.0" encoding="UTF-8"?>'
        echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">'
        echo '  <permissions>'
        echo "    <grant name=\"$name\">"
        echo "      <subject_name>CN=$name</subject_name>"
        echo "      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>"
        rule "$4" "$5"
        echo '      <default>DENY</default>'
        echo '    </grant>'
        echo '  </permissions>'
        echo '</dds>'
    } >"$dir/permissions.xml"
    sign_smime "$ks/public/permissions_ca.cert.pem" "$ks/private/permissions_ca.key.pem" \
        "$dir/permissions.xml" "$dir/permissions.p7s"
}

id_key=$ks/private/identity_ca.key.pem
id_cert=$ks/public/identity_ca.cert.pem
# DDS topic names: rt/ topics, rq/…Request and rr/…Reply services. ros_discovery_info is the
# graph topic every ROS 2 participant (ros2-client too) publishes and reads; a ros2-client
# Context also creates rt/rosout and rt/parameter_events, refused without a grant.
graph="ros_discovery_info rt/parameter_events"
peer_graph="$graph rt/rosout"
node_services_in="rq/metro_ride/*Request"
# The node's optional bogie IMU inputs (docs/tyres.md); it subscribes to them whether or not a
# bogie IMU is fitted.
bogie_imus="rt/ride/measured/bogie_front/imu rt/ride/measured/bogie_rear/imu"
node_services_out="rr/metro_ride/*Reply"
enclave /metro_ride "$id_key" "$id_cert" \
    "rt/ride/* rt/diagnostics rt/rosout $node_services_out $graph" \
    "rt/train/* rt/clock rt/ride/measured/imu $bogie_imus $node_services_in $graph"
enclave /peers/telemetry "$id_key" "$id_cert" \
    "rt/train/speed rt/train/load $peer_graph" "rt/ride/* $graph"
enclave /peers/monitor "$id_key" "$id_cert" "$peer_graph" "rt/ride/comfort $graph"
enclave /peers/no_speed "$id_key" "$id_cert" "rt/train/load $peer_graph" "rt/ride/* $graph"
enclave /peers/foreign "$ks/foreign_ca/identity_ca.key.pem" "$ks/foreign_ca/identity_ca.cert.pem" \
    "rt/train/speed rt/train/load $peer_graph" "rt/ride/* $graph"
# fleet_cert DIR CN CA_KEY CA_CERT EXTENSIONS: DIR/{cert,key}.pem for the fleet link.
fleet_cert() {
    mkdir -p "$1"
    new_key "$1/key.pem"
    subj="/CN=$(printf '%s' "$2" | sed 's|/|\\/|g')"
    openssl req -new -sha256 -key "$1/key.pem" -subj "$subj" -out "$1/req.csr" 2>/dev/null
    printf 'basicConstraints=CA:FALSE\nkeyUsage=critical,digitalSignature\n%s\n' "$5" >"$1/ext.cnf"
    openssl x509 -req -sha256 -days "$days" -in "$1/req.csr" -CA "$4" -CAkey "$3" \
        -set_serial "0x$(openssl rand -hex 8)" -extfile "$1/ext.cnf" -out "$1/cert.pem" 2>/dev/null
    rm -f "$1/req.csr" "$1/ext.cnf"
}

fleet=$ks/fleet
fleet_key=$ks/private/fleet_ca.key.pem
mkdir -p "$fleet/cars" "$ks/foreign_fleet/fleet/cars"
new_ca "metro_ride fleet CA" "$fleet_key" "$fleet/ca.cert.pem"
fleet_cert "$fleet/centre" metro-fleet-centre "$fleet_key" "$fleet/ca.cert.pem" \
    "extendedKeyUsage=serverAuth,clientAuth
subjectAltName=$centre_names"
fleet_cert "$fleet/console" metro-fleet-console "$fleet_key" "$fleet/ca.cert.pem" \
    "extendedKeyUsage=clientAuth"
{
    echo "# The cars metro_ride fleet --keystore admits: each may publish under"
    echo "# metro/<line>/<car_id>/ only, with the certificate of CN metro/<line>/<car_id>."
    echo "cars:"
    for car in $fleet_cars; do
        fleet_cert "$fleet/cars/$car" "metro/$car" "$fleet_key" "$fleet/ca.cert.pem" \
            "extendedKeyUsage=clientAuth"
        echo "  - $car"
    done
} >"$fleet/roster.yaml"
foreign=$ks/foreign_fleet/fleet
new_ca "another fleet CA" "$ks/foreign_fleet/ca.key.pem" "$ks/foreign_fleet/ca.cert.pem"
for car in $fleet_cars; do
    fleet_cert "$foreign/cars/$car" "metro/$car" "$ks/foreign_fleet/ca.key.pem" \
        "$ks/foreign_fleet/ca.cert.pem" "extendedKeyUsage=clientAuth"
done
cp "$fleet/ca.cert.pem" "$foreign/ca.cert.pem"

echo "make_keystore.sh: keystore in $ks (enclaves: /metro_ride /peers/telemetry /peers/monitor /peers/no_speed /peers/foreign; fleet: centre, console, cars $fleet_cars)"
