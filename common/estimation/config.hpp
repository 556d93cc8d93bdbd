#pragma once
/// @file
/// Configuration of the estimation core: one plain struct, documented defaults, one
/// Validate(). Loaded from YAML by the server / planner (key prefix "estimation.").

namespace nextview::estimation {

struct EstimationConfig {
  // --- Mixture reduction (after every Bayes update) ---
  /// Most components one object hypothesis keeps, all classes together. [1, 64]
  int max_components{5};
  /// Components whose weight is below this are pruned first (then renormalised). [0, 0.1]
  double prune_weight{1e-4};
  /// Same-class pairs whose Runnalls KL upper bound is below this are merged even when the
  /// hypothesis is under max_components (0 disables). [0, 1]
  double merge_cost_threshold{1e-3};

  // --- Bayes update (open-world terms; see update.hpp) ---
  /// Prior mass (relative to the hypothesis' mass 1) of each class the hypothesis has never
  /// held, spread uniformly over the workspace; lets a cross-class association add a class,
  /// and makes a new instance the fusion of a detection with a uniform prior. [0, 1]
  double unseen_class_prior{0.01};
  /// Probability that a detection omits the object's true class from its list (its pose
  /// then tells nothing): keeps such classes alive at a low weight instead of zero. [0, 1]
  double class_confusion_probability{0.01};
  /// Probability that a same-class pose (the detection's, or the hypothesis' so far) is
  /// wrong: a flipped or misregistered fit (update.hpp). 0: Eq. 7 alone. [0, 0.5]
  double pose_outlier_probability{0.01};
  /// Volume of the translational workspace, for the uniform pose density
  /// 1 / (V * 4/3 pi^4) (the rotation-vector ball of radius pi). (0, 1000]
  double workspace_volume_m3{1.0};

  // --- Data association (paper V.A) ---
  /// Validation gate: a detection and a hypothesis of the same class are associable when
  /// their squared Mahalanobis distance is below the chi^2 (6 dof) quantile. [0.5, 0.999999]
  double gate_probability{0.999};
  /// Pose samples per (detection, hypothesis) pair in the geometric check; 0 turns the
  /// geometric check off (e.g. for planner "what if" updates). [0, 4096]
  int geometry_samples{32};
  /// A pairing is physically implausible when the sampled shapes intersect at least this
  /// often. (0, 1]
  double intersection_probability_gate{0.5};
  /// Each shape is shrunk by this much before the intersection test, so that touching or
  /// stacked objects do not count as intersecting. [0, 0.1]
  double intersection_tolerance_m{0.005};

  // --- Transition update (Eq. 14, paper V.C) ---
  /// Standard deviation of the world-x and world-y shift per move. [0, 1]
  double motion_sigma_xy_m{0.0168};
  /// Standard deviation of the rotation about world z per move. [0, pi]
  double motion_sigma_yaw_rad{0.019};

  // --- Entropy (Eq. 13) ---
  /// An object is satisfied when its entropy upper bound is below this (nats, D = 6).
  /// -12 is about a single Gaussian with 1 cm and 0.1 rad standard deviation per axis.
  /// [-100, 100]
  double entropy_threshold{-12.0};

  /// @throws std::invalid_argument naming the field and its range, e.g.
  ///   "estimation.max_components: 0 is outside [1, 64]".
  void Validate() const;

  /// chi^2 (6 dof) quantile of gate_probability.
  [[nodiscard]] double GateMahalanobisSquared() const;
  /// Uniform pose density over the workspace, 1 / (m^3 rad^3).
  [[nodiscard]] double UniformPoseDensity() const;
};

/// Quantile of the chi^2 distribution with 6 degrees of freedom. @pre 0 < p < 1.
double ChiSquare6Quantile(double p);
/// CDF of the chi^2 distribution with 6 degrees of freedom (closed form for even dof).
double ChiSquare6Cdf(double x);

}  // namespace nextview::estimation
