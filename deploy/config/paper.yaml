# paper: the planner of the paper (Eidenberger & Scharinger 2010), no exploration of occluded space
#
# These are the planner's defaults, written out: `nextview run` and `nextview launch` without
# a profile plan the same way. `nextview demo --profile paper` and `nextview eval --profile
# paper` (or `--no-explore`) run the loop as the paper does; on the random scenes every
# strategy then stops after the first view, whose detections (millimetres, a degree) already
# meet the entropy threshold (checked on 16 scenes). It is the lowest layer of the
# configuration: --config FILE and each --set go on top of it.
planner:
  # No reward for unknown space in view (Eq. 12 as the paper).
  exploration_weight: 0
  # Terminate once every object's Eq. 13 bound is under the threshold (or at the step limit).
  explore_until_m3: 0
  # Unused without exploration.
  exploration_reveal_depth_m: 0
  # Entropy reduced below the satisfaction threshold counts as value (Eq. 12 as the paper).
  value_below_threshold: true
  # greedy always takes the best one-step reward.
  exploration_tour: false
  tour_deep_share: 0
  tour_hedge: false
