# The perception loop on three machines: the camera on the robot's sensor computer, the
# recognizer and the scene model on the perception computer (which also runs the Fast DDS
# discovery server, so nothing depends on multicast), the planner on the planning computer.
#
#   sensor$      nextview launch three-hosts.yaml --host sensor
#   perception$  nextview launch three-hosts.yaml --host perception
#   planning$    nextview launch three-hosts.yaml --host planning
#   any$         nextview demo --attach --set dds.discovery_servers=10.77.0.2:11811
#
# The addresses are the ones tests/deploy/netns_loop_test.sh gives its network-namespace
# hosts; put your machines' addresses here. Every component gets dds.discovery_servers from
# discovery_server below; `--set` on the command line overrides anything for this host.

discovery_server:
  host: perception
  address: 10.77.0.2
  port: 11811
  id: 0

config:                      # every component on every host; sections as in `nextview run --list`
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
