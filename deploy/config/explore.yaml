# explore: the paper's planner that also explores occluded space (the default of nextview demo and nextview eval)
#
# Beyond the paper (its stated future work): the planner also rewards unknown space in view,
# where undiscovered objects may hide, and does not terminate while some viewpoint would still
# reveal more than a few litres of it. Select it with `--profile explore`; it is the lowest
# layer of the configuration (--config FILE and each --set go on top of it), and
# `nextview config --profile explore` prints what every component then gets. The measured
# figures behind these values: README "Evaluation" and "The loop", components/planner/README.md
# ("Exploration", "Exploration tour", "Both cameras").
planner:
  # Reward per m^3 of unknown space in a candidate's view: a litre in view is worth 2 of
  # movement cost (2 m of travel at cost_per_m 1).
  exploration_weight: 2000
  # Do not terminate while some candidate would still reveal more than 3 l of unknown
  # workspace. It looks at what is left to see, not at what the last move saw: "the last view
  # revealed less than 3 l" was met by any wasted move (random ended at 4.84 steps against
  # incremental's 9.08 on 80 scenes).
  explore_until_m3: 0.003
  # A view reveals unknown space only 4 cm deep behind the first unknown cell on a sight line
  # (one cell of the 4 cm exploration grid): stereo sees surfaces, not what lies behind them.
  exploration_reveal_depth_m: 0.04
  # Entropy reduced below the satisfaction threshold is worth nothing, so once every object is
  # satisfied the moves go after unknown space (with Eq. 12's value greedy kept re-measuring
  # satisfied objects between two neighbouring views and never explored on).
  value_below_threshold: false
  # greedy, once every object is satisfied: go by the cheapest tour over the views left to
  # take (the one-step reward jumped across the table and came back for what lay between:
  # 4.80 views at cost 9.41 on 80 scenes, with the tour 5.47 at 7.25).
  exploration_tour: true
  # The tour expects a view not yet taken to reveal half of its deeper unknown space later (it
  # comes to the front as what lies before it is revealed): 0 is optimistic (tours of one or
  # two views, then back across the table), 1 pessimistic (incremental's sweep).
  tour_deep_share: 0.5
  # Choose the first move by the tours' summed cost over deep shares 0, 0.5 and 1: what will
  # come to the front is uncertain (80 scenes: 5.64 views at cost 7.10, turning back after the
  # first move in 4 scenes; unhedged 5.21 views at 7.54, turning back in 36).
  tour_hedge: true
