#!/usr/bin/env bash
# make-pki.sh: create the DDS Security material (OMG DDS Security 1.1 builtin plugins:
# PKI-DH authentication, Access-Permissions access control, AES-GCM-GMAC crypto) for
# nextview's components. Needs only openssl (3.x) and coreutils. See README.md beside it.
#
#   bash deploy/security/make-pki.sh OUT_DIR [--days N] [--domains LO-HI] [--only NAME,NAME]
#                                    [--identity NAME:PUBLISH:SUBSCRIBE ...] [--force]
#
# Every run makes two new CAs (identity, permissions): material from two runs never trusts
# each other. Exit status: 0 done, 1 an openssl step failed, 2 bad command line or refused.
set -euo pipefail

prog=make-pki.sh

usage() {
    cat <<'EOF'
usage: bash deploy/security/make-pki.sh OUT_DIR [options]

Creates OUT_DIR/ca/{identity_ca,permissions_ca}.{cert,key}.pem, OUT_DIR/governance.{xml,p7s}
and OUT_DIR/identities/NAME/{cert.pem,key.pem,permissions.xml,permissions.p7s}.

options:
  --days N                    validity of CAs, certificates and permissions (default 3650)
  --domains LO-HI             DDS domain ids covered, LO-HI or one id (default 0-232)
  --only NAME,NAME            create only these default identities
                              (camera, recognizer, scene_model, planner, robot_sim, observer,
                              recorder, replay, loop)
  --identity NAME:PUB:SUB     one more identity; PUB and SUB are comma-separated DDS topic
                              names or fnmatch patterns (e.g. rt/camera/*), either may be
                              empty; rt/nextview/status is always added to PUB. Repeatable.
  --force                     replace the material in an OUT_DIR that already has a ca/
  -h, --help                  this text
EOF
}

die_usage() {
    echo "$prog: $*" >&2
    echo "$prog: run with --help for usage" >&2
    exit 2
}

die() {
    echo "$prog: $*" >&2
    exit 1
}

# ---------------------------------------------------------------------------------------
# Built-in identities. DDS topic names (ROS 2 name with the rt/ prefix), comma-separated.
# Every identity also publishes rt/nextview/status (added below).
# ---------------------------------------------------------------------------------------
STATUS_TOPIC=rt/nextview/status
DEFAULT_NAMES=(camera recognizer scene_model planner robot_sim foxglove_bridge observer recorder replay loop)
declare -A PUB SUB
# Every component reads rt/nextview/reset (a new episode).
PUB[camera]=rt/camera/left/image_raw,rt/camera/right/image_raw,rt/camera/left/camera_info,rt/camera/right/camera_info,rt/camera/pose,rt/sim/ground_truth,rt/nextview/move_result,rt/tf,rt/tf_static
SUB[camera]=rt/camera/goto,rt/nextview/move_result,rt/tf,rt/tf_static,rt/nextview/reset
PUB[recognizer]=rt/recognizer/measurement,rt/recognizer/points
SUB[recognizer]=rt/camera/left/image_raw,rt/camera/right/image_raw,rt/camera/left/camera_info,rt/camera/right/camera_info,rt/camera/pose,rt/tf,rt/tf_static,rt/nextview/reset
PUB[scene_model]=rt/scene_model/objects,rt/scene_model/octomap,rt/scene_model/markers,rt/scene_model/octomap_markers,rt/tf
SUB[scene_model]=rt/recognizer/measurement,rt/recognizer/points,rt/camera/pose,rt/nextview/reset
PUB[planner]=rt/planner/plan,rt/camera/goto,rt/nextview/goal_pose,rt/planner/viewpoint_markers
SUB[planner]=rt/scene_model/objects,rt/scene_model/octomap,rt/camera/pose,rt/nextview/move_result,rt/nextview/reset
# The simulated robot (a real robot's adapter needs the same).
PUB[robot_sim]=rt/tf,rt/tf_static,rt/nextview/move_result
SUB[robot_sim]=rt/nextview/goal_pose,rt/nextview/reset
# The live view reads every topic; it publishes goal poses only for clients allowed to.
PUB[foxglove_bridge]=rt/nextview/goal_pose
SUB[foxglove_bridge]='*'
# The demo/episode observer and the tools; in the one-process demo it also carries the
# recorder in the same participant, which "*" covers.
PUB[observer]=rt/camera/goto,rt/nextview/reset
SUB[observer]='*'
PUB[recorder]=
SUB[recorder]='*'
# `nextview replay` publishes whatever the recording holds.
PUB[replay]='*'
SUB[replay]=
# Every loop component composed in one process (`nextview demo` without --processes, `nextview
# eval`): one participant, so one identity that may do what all of them do.
PUB[loop]='*'
SUB[loop]='*'

# ---------------------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------------------
out_dir=
days=3650
domains=0-232
only=
only_given=0
force=0
extra_specs=()

need_value() { # FLAG REMAINING_ARGC
    [[ $2 -ge 2 ]] || die_usage "$1 needs a value"
}

while [[ $# -gt 0 ]]; do
    case $1 in
        -h|--help) usage; exit 0 ;;
        --days) need_value "$1" $#; days=$2; shift 2 ;;
        --days=*) days=${1#*=}; shift ;;
        --domains) need_value "$1" $#; domains=$2; shift 2 ;;
        --domains=*) domains=${1#*=}; shift ;;
        --only) need_value "$1" $#; only=$2; only_given=1; shift 2 ;;
        --only=*) only=${1#*=}; only_given=1; shift ;;
        --identity) need_value "$1" $#; extra_specs+=("$2"); shift 2 ;;
        --identity=*) extra_specs+=("${1#*=}"); shift ;;
        --force) force=1; shift ;;
        --) shift
            for a in "$@"; do
                [[ -z $out_dir ]] || die_usage "more than one OUT_DIR given ('$out_dir', '$a')"
                out_dir=$a
            done
            break ;;
        -*) die_usage "unknown option '$1'" ;;
        *)  [[ -z $out_dir ]] || die_usage "more than one OUT_DIR given ('$out_dir', '$1')"
            out_dir=$1; shift ;;
    esac
done

[[ -n $out_dir ]] || die_usage "OUT_DIR is missing"

if ! [[ $days =~ ^[0-9]{1,5}$ ]] || (( 10#$days < 1 || 10#$days > 36500 )); then
    die_usage "--days: '$days' is not a whole number of days in [1, 36500]"
fi
days=$((10#$days))

if [[ $domains =~ ^([0-9]{1,3})-([0-9]{1,3})$ ]]; then
    dom_lo=$((10#${BASH_REMATCH[1]})); dom_hi=$((10#${BASH_REMATCH[2]}))
elif [[ $domains =~ ^[0-9]{1,3}$ ]]; then
    dom_lo=$((10#$domains)); dom_hi=$dom_lo
else
    die_usage "--domains: '$domains' is not LO-HI or one domain id"
fi
(( dom_lo <= dom_hi && dom_hi <= 232 )) \
    || die_usage "--domains: '$domains' must satisfy 0 <= LO <= HI <= 232"

name_ok() { [[ $1 =~ ^[A-Za-z0-9_][A-Za-z0-9_.-]{0,63}$ ]]; }

# Topic lists: comma-separated; empty items are dropped. Characters are those of DDS topic
# names plus fnmatch's * ? [ ] !, which keeps the XML free of anything that needs escaping.
topic_re='^[]A-Za-z0-9_/*?!.[-]+$'
check_topics() { # WHAT LIST
    local t
    local -a items
    IFS=, read -r -a items <<<"$2"
    for t in "${items[@]}"; do
        [[ -z $t ]] && continue
        [[ $t =~ $topic_re ]] \
            || die_usage "$1: topic '$t' has characters other than letters, digits and _ / . - * ? [ ] !"
    done
}

selected=()
if [[ $only_given -eq 1 ]]; then
    IFS=, read -r -a only_list <<<"$only"
    for n in "${only_list[@]}"; do
        [[ -z $n ]] && continue
        [[ -n ${PUB[$n]+set} ]] \
            || die_usage "--only: '$n' is not a default identity (${DEFAULT_NAMES[*]})"
        [[ " ${selected[*]} " == *" $n "* ]] || selected+=("$n")
    done
    [[ ${#selected[@]} -gt 0 ]] || die_usage "--only: empty list"
else
    selected=("${DEFAULT_NAMES[@]}")
fi

for spec in "${extra_specs[@]}"; do
    [[ $spec =~ ^([^:]*):([^:]*):([^:]*)$ ]] \
        || die_usage "--identity: '$spec' is not NAME:PUBLISH:SUBSCRIBE (exactly two ':')"
    n=${BASH_REMATCH[1]}; p=${BASH_REMATCH[2]}; s=${BASH_REMATCH[3]}
    name_ok "$n" || die_usage "--identity: name '$n' must be 1-64 of letters, digits, _ . - (not starting with . or -)"
    [[ " ${selected[*]} " != *" $n "* ]] \
        || die_usage "--identity: '$n' is already in the list (to redefine a default identity, leave it out with --only)"
    check_topics "--identity $n" "$p"
    check_topics "--identity $n" "$s"
    PUB[$n]=$p; SUB[$n]=$s
    selected+=("$n")
done

if [[ -e $out_dir && ! -d $out_dir ]]; then
    die_usage "OUT_DIR '$out_dir' exists and is not a directory"
fi
if [[ -e $out_dir/ca && $force -eq 0 ]]; then
    die_usage "'$out_dir' already contains ca/ (existing DDS Security material); pass --force to replace it"
fi

command -v openssl >/dev/null 2>&1 || die "openssl is not on PATH"

# ---------------------------------------------------------------------------------------
# Helpers
# ---------------------------------------------------------------------------------------
umask 077
mkdir -p -- "$out_dir"
stage=$(mktemp -d "$out_dir/.make-pki.XXXXXX")
cleanup() { rm -rf -- "$stage"; }
trap cleanup EXIT
trap 'echo "$prog: failed at line $LINENO: $BASH_COMMAND" >&2' ERR

ossl() { # openssl with its chatter on stderr only when it fails
    local log
    log=$(openssl "$@" 2>&1) || { printf '%s\n' "$log" >&2; die "openssl $1 failed"; }
}

cnf=$stage/openssl.cnf
cat >"$cnf" <<'EOF'
[ req ]
distinguished_name = req_dn
prompt = no
[ req_dn ]
[ v3_ca ]
basicConstraints = critical, CA:TRUE
# digitalSignature: the permissions CA signs governance/permissions S/MIME documents itself
# (OpenSSL's smime_sign purpose check wants it on a signer whose key usage is restricted).
keyUsage = critical, digitalSignature, keyCertSign, cRLSign
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid:always
[ v3_identity ]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid, issuer
EOF

new_key() { # FILE
    ossl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 \
        -pkeyopt ec_param_enc:named_curve -out "$1"
    chmod 0600 "$1"
}

serial() { echo "0x$(openssl rand -hex 16)"; }

# Subject as Fast DDS sees it: X509_NAME_print_ex(XN_FLAG_RFC2253 & ~ASN1_STRFLGS_ESC_MSB),
# i.e. RFC 2253 order (last RDN first). Fast DDS 2.9 compares it with <subject_name>
# attribute by attribute, in order.
subject_rfc2253() { # CERT
    local s
    s=$(openssl x509 -in "$1" -noout -subject -nameopt RFC2253)
    echo "${s#subject=}"
}

# X.509 time ("Jan  2 03:04:05 2036 GMT") -> xs:dateTime in UTC
x509_date() { # CERT -startdate|-enddate [OFFSET_SECONDS]
    local d
    d=$(openssl x509 -in "$1" -noout "$2")
    d=${d#*=}
    date -u -d "@$(( $(date -u -d "$d" +%s) + ${3:-0} ))" +%Y-%m-%dT%H:%M:%SZ
}

domains_xml() { # INDENT
    if (( dom_lo == dom_hi )); then
        printf '%s<id>%d</id>\n' "$1" "$dom_lo"
    else
        printf '%s<id_range>\n%s    <min>%d</min>\n%s    <max>%d</max>\n%s</id_range>\n' \
            "$1" "$1" "$dom_lo" "$1" "$dom_hi" "$1"
    fi
}

uniq_list() { # LIST -> the non-empty items, each once, in order, comma-separated
    local t
    local -a items uniq=()
    IFS=, read -r -a items <<<"$1"
    for t in "${items[@]}"; do
        [[ -z $t ]] && continue
        [[ " ${uniq[*]} " == *" $t "* ]] || uniq+=("$t")
    done
    local IFS=,
    echo "${uniq[*]}"
}

count_topics() { # LIST
    local -a items=()
    [[ -z $1 ]] || IFS=, read -r -a items <<<"$1"
    echo "${#items[@]}"
}

topics_xml() { # KIND(publish|subscribe) UNIQUE_LIST
    local t
    local -a uniq=()
    [[ -z $2 ]] || IFS=, read -r -a uniq <<<"$2"
    # An empty <topics> is rejected by Fast DDS ("Expected at least one topic"), and the
    # schema allows no <publish>/<subscribe> at all: leave the block out.
    [[ ${#uniq[@]} -gt 0 ]] || return 0
    printf '                <%s>\n                    <topics>\n' "$1"
    for t in "${uniq[@]}"; do
        printf '                        <topic>%s</topic>\n' "$t"
    done
    printf '                    </topics>\n                </%s>\n' "$1"
}

smime_sign() { # IN OUT
    ossl smime -sign -in "$1" -text -out "$2" -md sha256 \
        -signer "$stage/ca/permissions_ca.cert.pem" -inkey "$stage/ca/permissions_ca.key.pem"
}

# ---------------------------------------------------------------------------------------
# CAs
# ---------------------------------------------------------------------------------------
# A tag per run, in the CA names, so two generations are told apart at a glance.
run_tag="$(date -u +%Y%m%d)-$(openssl rand -hex 4)"
mkdir -p "$stage/ca" "$stage/identities"
chmod 0700 "$stage/ca"
chmod 0755 "$stage/identities"

make_ca() { # BASENAME COMMON_NAME
    new_key "$stage/ca/$1.key.pem"
    ossl req -new -x509 -config "$cnf" -extensions v3_ca -sha256 -days "$days" \
        -set_serial "$(serial)" -key "$stage/ca/$1.key.pem" \
        -subj "/O=nextview/CN=$2" -out "$stage/ca/$1.cert.pem"
    chmod 0644 "$stage/ca/$1.cert.pem"
}
make_ca identity_ca "nextview Identity CA $run_tag"
make_ca permissions_ca "nextview Permissions CA $run_tag"

# ---------------------------------------------------------------------------------------
# Governance (element order matters: Fast DDS reads the elements strictly in schema order)
# ---------------------------------------------------------------------------------------
{
    cat <<'EOF'
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
    <domain_access_rules>
        <domain_rule>
            <domains>
EOF
    domains_xml "                "
    cat <<'EOF'
            </domains>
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
EOF
} >"$stage/governance.xml"
smime_sign "$stage/governance.xml" "$stage/governance.p7s"
chmod 0644 "$stage/governance.xml" "$stage/governance.p7s"

# ---------------------------------------------------------------------------------------
# Identities
# ---------------------------------------------------------------------------------------
for n in "${selected[@]}"; do
    d=$stage/identities/$n
    mkdir -p "$d"
    chmod 0755 "$d"
    new_key "$d/key.pem"
    # /O=.../CN=... gives the RFC 2253 string "CN=NAME,O=nextview" (RFC 2253 lists the
    # last RDN first), which is what goes into <subject_name>.
    ossl req -new -config "$cnf" -key "$d/key.pem" -subj "/O=nextview/CN=$n" -out "$stage/req.pem"
    ossl x509 -req -in "$stage/req.pem" -sha256 -days "$days" -set_serial "$(serial)" \
        -CA "$stage/ca/identity_ca.cert.pem" -CAkey "$stage/ca/identity_ca.key.pem" \
        -extfile "$cnf" -extensions v3_identity -out "$d/cert.pem"
    rm -f "$stage/req.pem"
    chmod 0644 "$d/cert.pem"

    subject=$(subject_rfc2253 "$d/cert.pem")
    [[ $subject == "CN=$n,O=nextview" ]] || die "unexpected subject '$subject' in $n/cert.pem"
    # not_before is back-dated one day: Fast DDS 2.9 reads these times with std::mktime,
    # i.e. as local time, so a host west of UTC would otherwise see a fresh file as not
    # yet valid for hours. not_after is the certificate's notAfter.
    not_before=$(x509_date "$d/cert.pem" -startdate -86400)
    not_after=$(x509_date "$d/cert.pem" -enddate)

    PUB[$n]=$(uniq_list "$STATUS_TOPIC,${PUB[$n]}")
    SUB[$n]=$(uniq_list "${SUB[$n]}")
    pub=${PUB[$n]}
    sub=${SUB[$n]}
    {
        cat <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
    <permissions>
        <grant name="$n">
            <subject_name>$subject</subject_name>
            <validity>
                <not_before>$not_before</not_before>
                <not_after>$not_after</not_after>
            </validity>
            <allow_rule>
                <domains>
EOF
        domains_xml "                    "
        echo "                </domains>"
        topics_xml publish "$pub"
        topics_xml subscribe "$sub"
        cat <<'EOF'
            </allow_rule>
            <default>DENY</default>
        </grant>
    </permissions>
</dds>
EOF
    } >"$d/permissions.xml"
    smime_sign "$d/permissions.xml" "$d/permissions.p7s"
    chmod 0644 "$d/permissions.xml" "$d/permissions.p7s"
done

# ---------------------------------------------------------------------------------------
# Self-check, then move into place (old material is only touched once all of this worked)
# ---------------------------------------------------------------------------------------
ossl smime -verify -in "$stage/governance.p7s" -CAfile "$stage/ca/permissions_ca.cert.pem" -out /dev/null
for n in "${selected[@]}"; do
    ossl verify -CAfile "$stage/ca/identity_ca.cert.pem" "$stage/identities/$n/cert.pem"
    ossl smime -verify -in "$stage/identities/$n/permissions.p7s" \
        -CAfile "$stage/ca/permissions_ca.cert.pem" -out /dev/null
done
rm -f "$cnf"

if [[ $force -eq 1 ]]; then
    rm -rf -- "$out_dir/ca" "$out_dir/identities" "$out_dir/governance.xml" "$out_dir/governance.p7s"
fi
mv -- "$stage/ca" "$stage/identities" "$stage/governance.xml" "$stage/governance.p7s" "$out_dir/"

# ---------------------------------------------------------------------------------------
# Report
# ---------------------------------------------------------------------------------------
echo "DDS Security material in $out_dir (valid $days days, domains $dom_lo-$dom_hi, CA tag $run_tag):"
echo "  ca/identity_ca.{cert,key}.pem  ca/permissions_ca.{cert,key}.pem  (keep the .key.pem files off the robots)"
echo "  governance.xml  governance.p7s"
for n in "${selected[@]}"; do
    printf '  identities/%-12s cert.pem key.pem permissions.xml permissions.p7s  subject=CN=%s,O=nextview  publish=%d subscribe=%d\n' \
        "$n/" "$n" "$(count_topics "${PUB[$n]}")" "$(count_topics "${SUB[$n]}")"
done
