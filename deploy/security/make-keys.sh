#!/usr/bin/env bash
# Makes what DDS-Security needs for one vehicle: a CA, one certificate and key per process, the
# governance document and one permissions document per process, both signed by the CA (S/MIME, as
# the DDS-Security specification and Fast DDS's builtin Access-Permissions plugin expect).
#
# Usage: make-keys.sh OUTDIR [--profile hardware|simulation] [--protection encrypt|sign|none]
#                     [--extra NAME:PUB,PUB:SUB,SUB]... [--days N] [--ca-dir DIR] [--owner USER]
#                     [--vehicle NAME]
#   --profile     hardware (default): only flight-motors and flight-recorder may read
#                 flight/actuator_command. simulation: flight-sim may read it too (it stands in for
#                 the ESCs when no CAN bus is used).
#   --protection  what the governance asks for the payload of every flight/ topic: encrypt
#                 (default; AES-GCM), sign (GMAC only: authentic and unaltered, readable on the wire),
#                 none (access control without payload protection). Discovery is always protected.
#   --extra       another identity with the topics it may publish and subscribe (patterns allowed,
#                 "-" for none), e.g. for a test or a benchmark: --extra 'probe:-:flight/*'.
#   --days        validity of the certificates and permissions (default 3650).
#   --ca-dir      where the CA's private key goes (default OUTDIR-ca-private, beside OUTDIR). It
#                 is needed only to add identities later and does not belong on the vehicle.
#   --owner       user that owns the private keys (the units run as `flight`; default: whoever
#                 runs this script).
#   --vehicle     the vehicle namespace (FLIGHT_VEHICLE=NAME): every grant is for NAME/flight/...
#                 instead of flight/..., so that one vehicle's processes may use their own topics
#                 and no other vehicle's. One OUTDIR per vehicle; give them one CA with the same
#                 --ca-dir (and OUTDIR's ca.pem copied beside), so that the vehicles of a fleet
#                 authenticate each other. --extra patterns are taken as written.
# Then run the processes with FLIGHT_DDS_SECURITY=OUTDIR (each finds OUTDIR/<its name>/).
set -euo pipefail
[ $# -ge 1 ] || { sed -n 2,23p "$0"; exit 2; }
out=$1; shift
profile=hardware protection=encrypt days=3650 ca_dir="" owner="" extras=() vehicle=""
while [ $# -gt 0 ]; do
  case $1 in
    --profile) profile=$2; shift 2 ;;
    --protection) protection=$2; shift 2 ;;
    --extra) extras+=("$2"); shift 2 ;;
    --days) days=$2; shift 2 ;;
    --ca-dir) ca_dir=$2; shift 2 ;;
    --owner) owner=$2; shift 2 ;;
    --vehicle) vehicle=$2; shift 2 ;;
    *) echo "make-keys: unknown option $1" >&2; exit 2 ;;
  esac
done
case $profile in hardware|simulation) ;; *) echo "make-keys: --profile is hardware or simulation" >&2; exit 2 ;; esac
case $protection in encrypt) kind=ENCRYPT ;; sign) kind=SIGN ;; none) kind=NONE ;;
  *) echo "make-keys: --protection is encrypt, sign or none" >&2; exit 2 ;; esac
command -v openssl > /dev/null || { echo "make-keys: openssl missing (apt-get install openssl)" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)
ca_dir=${ca_dir:-$out-ca-private}
mkdir -p "$ca_dir"
chmod 0700 "$ca_dir"
umask 077

# Who may publish and subscribe what: "name|published topics|subscribed topics". Every process
# gets exactly the topics it uses (the grep of each main's topic:: uses), so that a compromised
# or buggy process cannot drive another's input.
# A vehicle namespace prefixes every topic (lib/dds/include/flight/dds/topics.hpp).
if [ -n "$vehicle" ]; then
  [[ $vehicle =~ ^[A-Za-z0-9_][A-Za-z0-9_-]{0,31}$ ]] || { echo "make-keys: --vehicle is 1-32 of letters, digits, _ and -" >&2; exit 2; }
  T=$vehicle/flight
else
  T=flight
fi
grants=(
  "flightd|$T/actuator_command $T/setpoint $T/controller_status $T/control_reply|$T/state_estimate $T/control_request $T/ground_setpoint $T/plant_truth $T/controller_status"
  "flight-estimator|$T/state_estimate|$T/imu_sample $T/mocap_pose $T/motor_feedback"
  "flight-mocap|$T/mocap_pose|$T/plant_truth"
  "flight-motors|$T/motor_feedback|$T/actuator_command"
  "flight-recorder||$T/*"
  "flightctl|$T/control_request|$T/control_reply $T/controller_status"
  "flight-ground|$T/ground_setpoint|$T/plant_truth"
  "flight-sitl||$T/controller_status $T/motor_feedback $T/plant_truth $T/setpoint $T/state_estimate $T/ground_setpoint"
)
if [ "$profile" = simulation ]; then
  grants+=("flight-sim|$T/imu_sample $T/plant_truth $T/motor_feedback|$T/actuator_command")
else
  grants+=("flight-sim|$T/imu_sample $T/plant_truth $T/motor_feedback|")
fi
for e in "${extras[@]}"; do
  IFS=: read -r n pub sub <<< "$e"
  [ -n "$n" ] && [ -n "${sub+x}" ] || { echo "make-keys: --extra wants NAME:PUB,...:SUB,... (got '$e')" >&2; exit 2; }
  [ "$pub" = - ] && pub=""
  [ "$sub" = - ] && sub=""
  grants+=("$n|${pub//,/ }|${sub//,/ }")
done

org="flightd vehicle"
if [ ! -s "$ca_dir/ca.key" ]; then
  openssl req -x509 -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -sha256 \
    -keyout "$ca_dir/ca.key" -out "$out/ca.pem" -days "$days" -subj "/O=$org/CN=flightd CA" 2> /dev/null
else
  [ -s "$out/ca.pem" ] || { echo "make-keys: $ca_dir/ca.key exists but $out/ca.pem does not" >&2; exit 2; }
fi
chmod 0644 "$out/ca.pem"

not_before=$(date -u +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)
sign() { openssl smime -sign -in "$1" -text -out "$2" -signer "$out/ca.pem" -inkey "$ca_dir/ca.key" 2> /dev/null; chmod 0644 "$2"; }
topics_xml() {
  local t
  for t in $1; do printf '            <topic>%s</topic>\n' "$t"; done
}

cat > "$out/governance.xml" <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<!-- Made by make-keys.sh (protection: $protection). Strangers cannot join (allow_unauthenticated
     _participants false); every flight/ topic is access-controlled both ways. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>false</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$kind</metadata_protection_kind>
          <data_protection_kind>$kind</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF
sign "$out/governance.xml" "$out/governance.p7s"
chmod 0644 "$out/governance.xml"

for g in "${grants[@]}"; do
  IFS='|' read -r name pub sub <<< "$g"
  d="$out/$name"
  mkdir -p "$d"
  chmod 0755 "$d"
  if [ ! -s "$d/cert.pem" ]; then
    openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -sha256 \
      -keyout "$d/key.pem" -out "$d/req.csr" -subj "/O=$org/CN=$name" 2> /dev/null
    openssl x509 -req -in "$d/req.csr" -CA "$out/ca.pem" -CAkey "$ca_dir/ca.key" -CAcreateserial \
      -CAserial "$ca_dir/ca.srl" -sha256 -days "$days" -out "$d/cert.pem" 2> /dev/null
    rm -f "$d/req.csr"
    chmod 0644 "$d/cert.pem"
    chmod 0600 "$d/key.pem"
  fi
  [ -z "$owner" ] || chown "$owner" "$d/key.pem"
  {
    cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$name">
      <subject_name>CN=$name,O=$org</subject_name>
      <validity><not_before>$not_before</not_before><not_after>$not_after</not_after></validity>
EOF
    if [ -n "$pub" ] || [ -n "$sub" ]; then
      echo "      <allow_rule>"
      echo "        <domains><id_range><min>0</min><max>232</max></id_range></domains>"
      [ -z "$pub" ] || printf '        <publish>\n          <topics>\n%s\n          </topics>\n        </publish>\n' "$(topics_xml "$pub")"
      [ -z "$sub" ] || printf '        <subscribe>\n          <topics>\n%s\n          </topics>\n        </subscribe>\n' "$(topics_xml "$sub")"
      echo "      </allow_rule>"
    fi
    cat <<EOF
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
EOF
  } > "$d/permissions.xml"
  sign "$d/permissions.xml" "$d/permissions.p7s"
  chmod 0644 "$d/permissions.xml"
done
echo "make-keys: $out: CA, governance ($protection, profile $profile) and ${#grants[@]} identities; CA key in $ca_dir"
