#!/usr/bin/env bash
# The perception loop across three hosts: network namespaces made here, joined by
# veth links to a bridge in a fourth ("the switch"), addresses only inside them. The camera
# runs on `sensor`, recognizer + scene model + the Fast DDS discovery server on `perception`,
# the planner on `planning` (secure: no discovery server) — each host's part started by `nextview launch
# deploy/launch/three-hosts.yaml --host NAME` — and `nextview demo --attach` on `planning`
# drives the loop and scores it. After the first step the sensor's link is cut for 5 s and
# restored: the run must still terminate with every object satisfied and no measurement lost.
#   netns_loop_test.sh NEXTVIEW_BINARY plain|secure
# secure: deploy/launch/three-hosts-secure.yaml, DDS Security material from
# deploy/security/make-pki.sh for every participant, simple (multicast) discovery.
# Exit 77 (skipped) where network namespaces cannot be made (not root, no iproute2).
set -euo pipefail
nextview=$(realpath "$1")
mode=${2:-plain}
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
launch_file=$source_dir/deploy/launch/three-hosts.yaml
[ "$mode" = secure ] && launch_file=$source_dir/deploy/launch/three-hosts-secure.yaml
domain=206

if [ "$(id -u)" -ne 0 ] || ! command -v ip >/dev/null; then
  echo "SKIPPED: needs root and iproute2 to make network namespaces"; exit 77
fi
tag=nv$$
ns_sw=${tag}sw
# `ip netns add` can half-succeed (in a chroot whose / is no mount point it prints that
# `mount --make-rslave /` failed): probe by using the namespace.
if ! ip netns add "$ns_sw" 2>"/tmp/$tag.probe" || ! ip netns exec "$ns_sw" ip link set lo up 2>>"/tmp/$tag.probe" ||
   grep -q "failed" "/tmp/$tag.probe"; then
  echo "SKIPPED: cannot make network namespaces here: $(tr '\n' ' ' <"/tmp/$tag.probe")"
  ip netns del "$ns_sw" 2>/dev/null || true
  # The half-made /run/netns bind mount would outlive us (and block removing a chroot).
  if [ -z "$(ls -A /run/netns 2>/dev/null)" ]; then umount /run/netns 2>/dev/null || true; fi
  rm -f "/tmp/$tag.probe"
  exit 77
fi
rm -f "/tmp/$tag.probe"

work=$(mktemp -d /tmp/nextview-netns-XXXXXX)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  for h in sensor perception planning; do ip netns del "${tag}$h" 2>/dev/null || true; done
  ip netns del "$ns_sw" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

# The switch: one bridge; each host: one veth to it, 10.77.0.N/24.
ip -n "$ns_sw" link add br0 type bridge
ip -n "$ns_sw" link set br0 up
ip -n "$ns_sw" link set lo up
n=0
for h in sensor perception planning; do
  n=$((n + 1))
  ns=${tag}$h
  ip netns add "$ns"
  ip link add "eth-$tag$n" netns "$ns" type veth peer name "sw-$h" netns "$ns_sw"
  ip -n "$ns" link set "eth-$tag$n" name eth0
  ip -n "$ns" addr add "10.77.0.$n/24" dev eth0
  ip -n "$ns" link set eth0 up
  ip -n "$ns" link set lo up
  ip -n "$ns" route add 224.0.0.0/4 dev eth0  # simple discovery's multicast (secure mode)
  ip -n "$ns_sw" link set "sw-$h" master br0
  ip -n "$ns_sw" link set "sw-$h" up
done
echo "hosts: sensor 10.77.0.1, perception 10.77.0.2, planning 10.77.0.3 (namespaces ${tag}*)"

# UDP only: the namespaces share a kernel and /dev/shm, and shared memory would bypass the
# links that stand for the network between machines.
sets=(--set dds.domain_id=$domain --set dds.participant_profile=nextview_udp)
if [ "$mode" = secure ]; then
  bash "$source_dir/deploy/security/make-pki.sh" "$work/pki" >"$work/pki.log"
  sets+=(--set "dds.security_dir=$work/pki")
fi

for h in perception sensor planning; do
  ip netns exec "${tag}$h" "$nextview" launch "$launch_file" --host "$h" --config-dir "$work/$h" "${sets[@]}" \
    >"$work/$h.log" 2>&1 &
  pids+=($!)
done

# The observer on the planning host; the demo prints "step N at viewpoint ..." per step.
observer_sets=("${sets[@]}")
[ "$mode" = plain ] && observer_sets+=(--set dds.discovery_servers=10.77.0.2:11811)
ip netns exec "${tag}planning" "$nextview" demo --attach --attach-timeout-s 240 --no-record --out "$work/demo" \
  "${observer_sets[@]}" >"$work/demo.log" 2>&1 &
demo=$!

# Cut the sensor's link for 5 s once the first step is in.
for _ in $(seq 1 3000); do
  grep -q "^step 1 at viewpoint" "$work/demo.log" 2>/dev/null && break
  kill -0 $demo 2>/dev/null || break
  sleep 0.1
done
if grep -q "^step 1 at viewpoint" "$work/demo.log"; then
  ip -n "$ns_sw" link set sw-sensor down
  echo "link to sensor cut at $(date +%T)"
  sleep 5
  ip -n "$ns_sw" link set sw-sensor up
  echo "link to sensor restored at $(date +%T)"
fi

status=0
wait $demo || status=$?
echo "---- nextview demo --attach (planning host), exit $status"
cat "$work/demo.log"
if [ $status -ne 0 ]; then
  for h in sensor perception planning; do echo "---- launch --host $h"; tail -n 40 "$work/$h.log"; done
  echo "FAILED: the loop across three hosts did not terminate cleanly ($mode)"; exit 1
fi
grep -q "terminated, every object satisfied" "$work/demo.log" || { echo "FAILED: not terminated by the criterion"; exit 1; }
grep -q " 0 lost" "$work/demo.log" || { echo "FAILED: a measurement was lost"; exit 1; }
# Every host's launcher is still running its part (nothing died during the cut).
for i in 0 1 2; do
  kill -0 "${pids[$i]}" 2>/dev/null || { echo "FAILED: a launcher exited during the run"; cat "$work"/*.log; exit 1; }
done
echo "PASSED: three-host loop ($mode) terminated, link cut for 5 s survived, no measurement lost"
