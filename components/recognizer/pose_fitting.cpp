#include "components/recognizer/pose_fitting.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>

#include "common/estimation/pose.hpp"

namespace nextview::recognizer {
namespace {

/// Correspondences a rigid fit is sampled from, and fewest inliers a refinement fits.
constexpr std::size_t kSampleSize = 3;
/// Model points closer to the camera than this (m) are behind it or on it: never inliers.
constexpr double kNearPlane_m = 1e-3;
/// Refinement: Gauss-Newton iterations per round, the rounds of refine and re-collect, the
/// weight of the disparity residual (a difference of two positions: noise about sqrt 2 of
/// theirs), the damping of the normal equations and the step taken as converged.
constexpr int kGaussNewtonIterations = 6;
constexpr int kRefineRounds = 3;
constexpr double kDisparitySigmaPerPositionSigma = 1.4;
constexpr double kNormalEquationsDamping = 1e-9;
constexpr double kConvergedStep = 1e-9;
/// Guided sampling: two correspondences of one sample are at least this far apart in the
/// scene (m: closer ones fix no rotation), and their distance in the scene agrees with the
/// model's within kSampleDistanceTolerance_m plus the depth error of
/// kSampleDisparityTolerance_px at their depth; the object's diameter gets kSampleDiameterMargin_m.
constexpr double kMinSampleSeparation_m = 0.008;
constexpr double kSampleDistanceTolerance_m = 0.003;
constexpr double kSampleDisparityTolerance_px = 1.5;
constexpr double kSampleDiameterMargin_m = 0.01;
/// Draws of a third correspondence compatible with the second before the sample is given up.
constexpr int kThirdSampleTries = 8;
/// Spreads ransac_seed over the 64 bits before a class's id is added (2^64 / golden ratio).
constexpr std::uint64_t kSeedSpread = 0x9E3779B97F4A7C15ull;

Eigen::Matrix3d Skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return S;
}

/// Calls on_inlier with each correspondence X_camera_object explains, the first of each point.
template <class OnInlier>
void ForEachInlier(const FitContext& context, const Eigen::Isometry3d& X_camera_object,
                   const std::vector<Correspondence>& correspondences, OnInlier&& on_inlier) {
  std::vector<char> used(context.points.size(), 0);
  for (const auto& c : correspondences) {
    if (used[static_cast<std::size_t>(c.point)]) continue;
    if (IsInlier(context, X_camera_object, context.model[static_cast<std::size_t>(c.feature)],
                 context.points[static_cast<std::size_t>(c.point)])) {
      used[static_cast<std::size_t>(c.point)] = 1;
      on_inlier(c);
    }
  }
}

std::size_t CountInliers(const FitContext& context, const Eigen::Isometry3d& X_camera_object,
                         const std::vector<Correspondence>& correspondences) {
  std::size_t count = 0;
  ForEachInlier(context, X_camera_object, correspondences, [&](const Correspondence&) { ++count; });
  return count;
}

/// The Gauss-Newton normal equations (H, g) of `inliers` at X_camera_object, in the
/// coordinates of `basis` (left perturbation exp(dw) q + dt: (dt, dw)).
struct NormalEquations {
  Eigen::Matrix<double, 6, 6> H{Eigen::Matrix<double, 6, 6>::Zero()};
  Eigen::Matrix<double, 6, 1> g{Eigen::Matrix<double, 6, 1>::Zero()};
};
NormalEquations MakeNormalEquations(const FitContext& context, const Eigen::Isometry3d& X,
                                    const std::vector<Correspondence>& inliers,
                                    const Eigen::Matrix<double, 6, 6>& basis, bool in_basis) {
  const auto& K = context.stereo.intrinsics;
  const double fb = context.stereo.fx_baseline_px_m;
  const double sd = kDisparitySigmaPerPositionSigma;
  NormalEquations equations;
  for (const auto& c : inliers) {
    const auto& f = context.model[static_cast<std::size_t>(c.feature)];
    const auto& p = context.points[static_cast<std::size_t>(c.point)];
    const Eigen::Vector3d q = X * f.p_object_m.cast<double>();
    const double z = q.z();
    if (z <= kNearPlane_m) continue;
    Eigen::Matrix3d J_proj;  // d(u, v, d)/dq
    J_proj << K.fx / z, 0, -K.fx * q.x() / (z * z), 0, K.fy / z, -K.fy * q.y() / (z * z), 0, 0, -fb / (z * z);
    Eigen::Matrix<double, 3, 6> J_q;  // dq / d(dt, dw), left perturbation exp(dw) q + dt
    J_q.leftCols<3>() = Eigen::Matrix3d::Identity();
    J_q.rightCols<3>() = -Skew(q);
    Eigen::Matrix<double, 3, 6> J = J_proj * J_q;
    Eigen::Vector3d r(K.fx * q.x() / z + K.cx - p.u, K.fy * q.y() / z + K.cy - p.v, fb / z - p.d);
    J.row(2) /= sd;
    r(2) /= sd;
    if (!p.has_depth) {  // image position only
      J.row(2).setZero();
      r(2) = 0;
    }
    if (in_basis) J = J * basis;  // the free fit's basis is the identity
    equations.H += J.transpose() * J;
    equations.g += J.transpose() * r;
  }
  return equations;
}

/// Draws samples of three mutually compatible correspondences of one class (indices into
/// its correspondences): the 1st among those of triangulated points, the 2nd and 3rd among
/// the 1st's compatible ones (found once per correspondence, when first drawn).
class GuidedSampler {
 public:
  GuidedSampler(const FitContext& context, const std::vector<Correspondence>& correspondences,
                std::vector<std::size_t> with_depth, double diameter_m)
      : context_(context),
        correspondences_(correspondences),
        with_depth_(std::move(with_depth)),
        diameter_m_(diameter_m),
        pick_(0, with_depth_.size() - 1),
        neighbours_(correspondences.size()),
        neighbours_done_(correspondences.size(), 0) {}

  /// A sample, or nothing when this draw found no compatible 2nd and 3rd correspondence.
  std::optional<std::array<std::size_t, kSampleSize>> Draw(std::mt19937_64& rng) {
    const std::size_t ia = with_depth_[pick_(rng)];
    const auto& na = NeighboursOf(ia);
    if (na.size() < 2) return std::nullopt;
    std::uniform_int_distribution<std::size_t> pick_n(0, na.size() - 1);
    const std::size_t ib = static_cast<std::size_t>(na[pick_n(rng)]);
    std::size_t ic = ib;
    for (int tries = 0; tries < kThirdSampleTries && ic == ib; ++tries) {
      const std::size_t cand = static_cast<std::size_t>(na[pick_n(rng)]);
      if (cand != ib && Compatible(correspondences_[ib], correspondences_[cand])) ic = cand;
    }
    if (ic == ib) return std::nullopt;
    return std::array<std::size_t, kSampleSize>{ia, ib, ic};
  }

 private:
  /// As far apart in the scene as in the model (within the depth error), and within the object's size.
  [[nodiscard]] bool Compatible(const Correspondence& a, const Correspondence& b) const {
    if (a.point == b.point || a.feature == b.feature) return false;
    const auto& points = context_.points;
    if (!points[static_cast<std::size_t>(a.point)].has_depth || !points[static_cast<std::size_t>(b.point)].has_depth)
      return false;
    const Eigen::Vector3d& pa = points[static_cast<std::size_t>(a.point)].p_camera_m;
    const Eigen::Vector3d& pb = points[static_cast<std::size_t>(b.point)].p_camera_m;
    const double ds = (pa - pb).norm();
    if (ds < kMinSampleSeparation_m || ds > diameter_m_) return false;
    const double dm = (context_.model[static_cast<std::size_t>(a.feature)].p_object_m -
                       context_.model[static_cast<std::size_t>(b.feature)].p_object_m)
                          .cast<double>()
                          .norm();
    const double z = std::max(pa.z(), pb.z());
    return std::abs(dm - ds) <
           kSampleDistanceTolerance_m + kSampleDisparityTolerance_px * z * z / context_.stereo.fx_baseline_px_m;
  }

  const std::vector<int>& NeighboursOf(std::size_t ia) {
    if (!neighbours_done_[ia]) {
      neighbours_done_[ia] = 1;
      for (std::size_t j = 0; j < correspondences_.size(); ++j)
        if (Compatible(correspondences_[ia], correspondences_[j])) neighbours_[ia].push_back(static_cast<int>(j));
    }
    return neighbours_[ia];
  }

  const FitContext& context_;
  const std::vector<Correspondence>& correspondences_;
  std::vector<std::size_t> with_depth_;
  double diameter_m_;
  std::uniform_int_distribution<std::size_t> pick_;
  std::vector<std::vector<int>> neighbours_;
  std::vector<char> neighbours_done_;
};

/// The rigid fit of one sample's model points to its scene points.
Eigen::Isometry3d FitSample(const FitContext& context, const std::vector<Correspondence>& correspondences,
                            const std::array<std::size_t, kSampleSize>& sample) {
  std::vector<Eigen::Vector3d> from(kSampleSize), to(kSampleSize);
  for (std::size_t a = 0; a < kSampleSize; ++a) {
    const Correspondence& s = correspondences[sample[a]];
    from[a] = context.model[static_cast<std::size_t>(s.feature)].p_object_m.cast<double>();
    to[a] = context.points[static_cast<std::size_t>(s.point)].p_camera_m;
  }
  return FitRigid(from, to);
}

/// The object axis of X_camera_object nearest `up_camera`, pointing up, when within
/// `max_tilt_rad` of it.
std::optional<Eigen::Vector3d> NearlyUprightAxis(const Eigen::Isometry3d& X_camera_object,
                                                 const Eigen::Vector3d& up_camera, double max_tilt_rad) {
  Eigen::Vector3d axis = X_camera_object.linear().col(0);
  for (int k = 1; k < 3; ++k)
    if (std::abs(X_camera_object.linear().col(k).dot(up_camera)) > std::abs(axis.dot(up_camera)))
      axis = X_camera_object.linear().col(k);
  if (axis.dot(up_camera) < 0) axis = -axis;
  if (std::acos(std::min(1.0, axis.dot(up_camera))) > max_tilt_rad) return std::nullopt;
  return axis;
}

/// `fit` turned so that `axis` becomes `up_camera`, about its inliers' centre (the surface
/// that was fitted stays in place).
Eigen::Isometry3d TurnUpright(const FitContext& context, const Fit& fit, const Eigen::Vector3d& axis,
                              const Eigen::Vector3d& up_camera) {
  const Eigen::Isometry3d& X = fit.X_camera_object;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& c : fit.inliers)
    centre += X * context.model[static_cast<std::size_t>(c.feature)].p_object_m.cast<double>();
  centre /= static_cast<double>(fit.inliers.size());
  const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(axis, up_camera);
  Eigen::Isometry3d rested = Eigen::Isometry3d::Identity();
  rested.linear() = turn.toRotationMatrix() * X.linear();
  rested.translation() = turn * (X.translation() - centre) + centre;
  return rested;
}

/// Points of `correspondences`, each once.
std::size_t DistinctPoints(const std::vector<Correspondence>& correspondences) {
  std::set<int> distinct;
  for (const auto& c : correspondences) distinct.insert(c.point);
  return distinct.size();
}

}  // namespace

Eigen::Isometry3d FitRigid(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to) {
  const std::size_t n = from.size();
  Eigen::Vector3d mf = Eigen::Vector3d::Zero(), mt = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mf += from[i];
    mt += to[i];
  }
  mf /= static_cast<double>(n);
  mt /= static_cast<double>(n);
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < n; ++i) H += (from[i] - mf) * (to[i] - mt).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  if ((svd.matrixV() * svd.matrixU().transpose()).determinant() < 0) D(2, 2) = -1;
  const Eigen::Matrix3d R = svd.matrixV() * D * svd.matrixU().transpose();
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = mt - R * mf;
  return X;
}

bool IsInlier(const FitContext& context, const Eigen::Isometry3d& X_camera_object, const ModelPoint& feature,
              const StereoPoint& point) {
  const auto& K = context.stereo.intrinsics;
  const auto& config = context.config;
  const Eigen::Vector3d q = X_camera_object * feature.p_object_m.cast<double>();
  if (q.z() <= kNearPlane_m) return false;
  const Eigen::Vector3d n = X_camera_object.linear() * feature.n_object.cast<double>();
  if (n.dot(-q) <= 0) return false;  // the feature faces away: not what was seen
  const double u = K.fx * q.x() / q.z() + K.cx, v = K.fy * q.y() / q.z() + K.cy,
               d = context.stereo.fx_baseline_px_m / q.z();
  if (!point.has_depth) return std::abs(u - point.u) < config.inlier_px && std::abs(v - point.v) < config.inlier_px;
  return std::abs(u - point.u) < config.inlier_px && std::abs(v - point.v) < config.inlier_px &&
         std::abs(d - point.d) < config.inlier_disparity_px;
}

std::vector<Correspondence> CollectInliers(const FitContext& context, const Eigen::Isometry3d& X_camera_object,
                                           const std::vector<Correspondence>& correspondences) {
  std::vector<Correspondence> inliers;
  ForEachInlier(context, X_camera_object, correspondences, [&](const Correspondence& c) { inliers.push_back(c); });
  return inliers;
}

Eigen::Isometry3d RefinePose(const FitContext& context, Eigen::Isometry3d X, const std::vector<Correspondence>& inliers,
                             const Eigen::Vector3d* turn_about) {
  Eigen::Matrix<double, 6, 6> basis = Eigen::Matrix<double, 6, 6>::Identity();
  int dof = 6;
  if (turn_about) {
    basis.setZero();
    basis.topLeftCorner<3, 3>().setIdentity();
    basis.block<3, 1>(3, 3) = *turn_about;
    dof = 4;
  }
  for (int iteration = 0; iteration < kGaussNewtonIterations; ++iteration) {
    const NormalEquations e = MakeNormalEquations(context, X, inliers, basis, turn_about != nullptr);
    Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
    delta.head(dof) = -(e.H.topLeftCorner(dof, dof) + kNormalEquationsDamping * Eigen::MatrixXd::Identity(dof, dof))
                           .ldlt()
                           .solve(e.g.head(dof));
    delta = basis * delta;
    if (!delta.allFinite()) break;
    Eigen::Isometry3d D = Eigen::Isometry3d::Identity();
    D.linear() = estimation::RotationMatrixFromRotationVector(delta.tail<3>());
    D.translation() = delta.head<3>();
    X = D * X;
    if (delta.norm() < kConvergedStep) break;
  }
  return X;
}

Fit RefineFit(const FitContext& context, Fit fit, const std::vector<Correspondence>& correspondences,
              const Eigen::Vector3d* turn_about) {
  for (int round = 0; round < kRefineRounds && fit.inliers.size() >= kSampleSize; ++round) {
    fit.X_camera_object = RefinePose(context, fit.X_camera_object, fit.inliers, turn_about);
    fit.inliers = CollectInliers(context, fit.X_camera_object, correspondences);
  }
  return fit;
}

std::optional<Eigen::Isometry3d> RansacPose(const FitContext& context,
                                            const std::vector<Correspondence>& correspondences, double diameter_m,
                                            std::mt19937_64& rng) {
  std::vector<std::size_t> with_depth;  // RANSAC samples from triangulated points only
  for (std::size_t j = 0; j < correspondences.size(); ++j)
    if (context.points[static_cast<std::size_t>(correspondences[j].point)].has_depth) with_depth.push_back(j);
  if (with_depth.size() < kSampleSize) return std::nullopt;
  GuidedSampler sampler(context, correspondences, std::move(with_depth), diameter_m);
  std::size_t best_count = 0;
  Eigen::Isometry3d best_X = Eigen::Isometry3d::Identity();
  int last_improvement = 0;
  for (int it = 0; it < context.config.ransac_iterations; ++it) {
    const auto sample = sampler.Draw(rng);
    if (!sample) continue;
    const Eigen::Isometry3d X = FitSample(context, correspondences, *sample);
    const std::size_t count = CountInliers(context, X, correspondences);
    if (count > best_count) {
      best_count = count;
      best_X = X;
      last_improvement = it;
    }
    // Stop once more samples stop helping (guided samples find a present object fast).
    if (it - last_improvement > context.config.ransac_stall_iterations) break;
  }
  if (static_cast<int>(best_count) < context.config.min_inliers) return std::nullopt;
  return best_X;
}

Fit RestOnAFace(const FitContext& context, Fit fit, const std::vector<Correspondence>& correspondences,
                const Eigen::Vector3d& up_camera) {
  // A fit from few features can tilt (a jar's stripes, a bowl's rim: 0.3-0.8 rad, 15-30 mm
  // off, with a covariance that believes it); refitted upright, it keeps the fit when it
  // explains most of the same features.
  const auto axis = NearlyUprightAxis(fit.X_camera_object, up_camera, context.config.resting_max_tilt_rad);
  if (!axis) return fit;
  const Eigen::Isometry3d turned = TurnUpright(context, fit, *axis, up_camera);
  Fit rested =
      RefineFit(context, {turned, CollectInliers(context, turned, correspondences)}, correspondences, &up_camera);
  if (static_cast<int>(rested.inliers.size()) < context.config.min_inliers ||
      static_cast<double>(rested.inliers.size()) <
          context.config.resting_min_inlier_share * static_cast<double>(fit.inliers.size()))
    return fit;
  return rested;
}

std::vector<Candidate> FitClassInstances(const FitContext& context, int class_index, const sim::ObjectClass& cls,
                                         std::vector<Correspondence> correspondences, const Eigen::Vector3d& up_camera,
                                         std::mt19937_64& rng) {
  const auto& config = context.config;
  const double diameter_m = 2.0 * cls.shape.BoundingRadius() + kSampleDiameterMargin_m;
  std::vector<Candidate> candidates;
  for (int instance = 0; instance < config.max_instances_per_class; ++instance) {
    if (static_cast<int>(DistinctPoints(correspondences)) < config.min_inliers) break;
    const auto X = RansacPose(context, correspondences, diameter_m, rng);
    if (!X) break;
    Fit fit = RefineFit(context, {*X, CollectInliers(context, *X, correspondences)}, correspondences);
    if (static_cast<int>(fit.inliers.size()) < config.min_inliers) break;
    if (config.resting_max_tilt_rad > 0) fit = RestOnAFace(context, std::move(fit), correspondences, up_camera);
    std::set<int> taken;
    for (const auto& c : fit.inliers) taken.insert(c.point);
    candidates.push_back({class_index, fit.X_camera_object, fit.inliers});
    std::erase_if(correspondences, [&](const Correspondence& c) { return taken.count(c.point) > 0; });
  }
  return candidates;
}

std::mt19937_64 ClassRng(const RecognizerConfig& config, estimation::ClassId class_id) {
  return std::mt19937_64(config.ransac_seed * kSeedSpread + class_id);
}

std::vector<Candidate> FitCandidates(const sim::ObjectDatabase& db, const FeatureDatabase& database,
                                     const ClassCorrespondences& by_class, const std::vector<StereoPoint>& points,
                                     const RectifiedStereo& stereo, const Eigen::Isometry3d& X_world_camera,
                                     const RecognizerConfig& config) {
  const auto& classes = db.classes();
  const Eigen::Vector3d up_camera = X_world_camera.linear().transpose() * Eigen::Vector3d::UnitZ();
  std::vector<Candidate> candidates;
  for (std::size_t ci = 0; ci < classes.size(); ++ci) {
    if (static_cast<int>(by_class[ci].size()) < config.min_inliers) continue;
    const FitContext context{database.model[ci], points, stereo, config};
    std::mt19937_64 rng = ClassRng(config, classes[ci].id);
    for (auto& c : FitClassInstances(context, static_cast<int>(ci), classes[ci], by_class[ci], up_camera, rng))
      candidates.push_back(std::move(c));
  }
  return candidates;
}

}  // namespace nextview::recognizer
