# The three-host loop of three-hosts.yaml with DDS Security: every participant authenticates
# with its own certificate (deploy/security/make-pki.sh), may only publish and subscribe what
# its permissions allow, and discovery, liveliness, RTPS messages and data are encrypted.
#
#   each host$  nextview launch three-hosts-secure.yaml --host NAME
#   any$        nextview demo --attach --set dds.security_dir=/etc/nextview/security
#
# Simple discovery (multicast), no discovery server: Debian 12's Fast DDS 2.9 cannot secure
# discovery-server traffic (secure clients abort or never match; eProsima added it in 2.10),
# and `nextview launch` refuses the combination. Copy only each host's identities to it
# (identities/NAME/key.pem is that component's private key).

config:
  dds:
    security_dir: /etc/nextview/security
  camera:
    scene: kitchen-fig4
    capture_at_start: false  # the first view is commanded (nextview demo --attach, or the robot's task)
    rate_hz: 0  # one capture per command (no stream)
  recognizer:
    pair_timeout_s: 5        # a stereo pair crosses the network (and is decrypted): allow for repairs
  planner:
    strategy: greedy
    exploration_weight: 2000 # as `nextview demo`: explore occluded space until no view would reveal more
    explore_until_m3: 0.003
    exploration_reveal_depth_m: 0.04
    value_below_threshold: false
    exploration_tour: true
    tour_deep_share: 0.5

hosts:
  sensor:
    components: [camera]
  perception:
    components: [recognizer, scene_model]
  planning:
    components: [planner]
    config:
      planner: {workers: 2}
