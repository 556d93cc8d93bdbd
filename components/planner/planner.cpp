#include "components/planner/planner.hpp"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>

#include "common/estimation/entropy.hpp"
#include "common/estimation/errors.hpp"
#include "common/estimation/gaussian.hpp"
#include "common/estimation/pose.hpp"
#include "common/estimation/update.hpp"
#include "common/sim/rng.hpp"
#include "components/planner/poses.hpp"
#include "components/planner/worker_pool.hpp"

namespace nextview::planner {

using estimation::ClassId;
using estimation::Matrix6d;
using estimation::Vector6d;

// ---------------------------------------------------------------------------------------
// Per-plan state shared read-only by the workers

struct Planner::Impl {
  /// One component of an object hypothesis, as a possible truth.
  struct Component {
    double weight{0.0};
    ClassId class_id{0};
    const sim::ObjectClass* object_class{nullptr};
    Vector6d mean{Vector6d::Zero()};
    Eigen::Isometry3d X_world_object{Eigen::Isometry3d::Identity()};
    bool enumerated{false};
  };
  /// One object of a belief, with what predictions need precomputed.
  struct Object {
    estimation::ObjectHypothesis hypothesis;  ///< as believed now
    estimation::ObjectHypothesis moved;       ///< after one move's transition noise (Eq. 14)
    double entropy_now{0.0};
    double entropy_moved{0.0};
    bool satisfied{false};
    std::vector<Component> components;
    std::vector<ClassId> classes;  ///< distinct, ascending
    // As an occluder: the heaviest component's shape at its mean.
    const estimation::ObjectShape* shape{nullptr};
    Eigen::Isometry3d X_world_map{Eigen::Isometry3d::Identity()};
    double bounding_radius_m{0.0};
  };
  struct Belief {
    std::vector<Object> objects;
    double entropy_now{0.0};
    bool all_satisfied{false};
  };
  /// A candidate's outcomes per object and component (for lookahead).
  struct ComponentOutcome {
    double detection_probability{0.0};
    std::optional<estimation::ObjectHypothesis> posterior;
  };
  struct Evaluated {
    CandidateEvaluation evaluation;
    std::vector<std::vector<ComponentOutcome>> outcomes;  ///< [object][component]
  };

  Planner& planner;
  estimation::EstimationConfig update_config;  ///< the estimation config without geometric checks
  estimation::TransitionModel transition;
  estimation::ShapeLookup shapes;
  sim::CameraIntrinsics intrinsics;
  std::vector<std::uint32_t> unreachable_ids;
  /// Per (true class, other class): per feature of the true class, how much it tells the two
  /// apart (0..1). Filled before the workers start; read only while they run.
  std::map<std::pair<ClassId, ClassId>, std::vector<float>> discrimination;
  /// Unknown-space samples of the current plan.
  std::vector<Eigen::Vector3d> unknown_points;
  /// Unknown samples that a view may still reveal, with the expected share (PrepareUnknown).
  struct RevealableSample {
    Eigen::Vector3d p_world;
    double weight;
    std::size_t grid_index;
    bool unexplained;  ///< occupied space no object explains (not only unknown space)
  };
  std::vector<RevealableSample> revealable;
  /// The views taken, with what each saw through (PrepareUnknown).
  std::vector<TakenView> taken_views;
  double unknown_cell_m3{0.0};
  /// Grid cells of occupied space no object explains (PrepareUnknown).
  std::size_t unexplained_cells{0};

  explicit Impl(Planner& p) : planner(p) {
    update_config = p.estimation_;
    update_config.geometry_samples = 0;  // "what if" updates fuse each object with its own prediction
    transition = estimation::TransitionModel::FromConfig(p.estimation_);
    shapes = p.database_.Shapes();
    intrinsics = p.config_.camera.Intrinsics();
    unreachable_ids = p.config_.UnreachableIds();
  }

  const PlannerConfig& config() const { return planner.config_; }

  // ---- class discrimination tables --------------------------------------------------------

  std::vector<float> ComputeDiscrimination(const sim::ObjectClass& truth, const sim::ObjectClass& other) const {
    // A feature of `truth` is shared with `other` when `other` has a feature at nearly the same
    // place on the object with a nearly equal descriptor (look-alikes: the same grey print).
    constexpr double kPlaceToleranceM = 0.004;
    constexpr double kDescriptorToleranceSq = 150.0 * 150.0;  // SIFT norms are about 512
    const bool colours_differ = truth.colour != other.colour;
    const double shared_value = colours_differ ? config().colour_discrimination : 0.0;
    std::vector<float> d(truth.features.size(), 1.0f);
    for (std::size_t i = 0; i < truth.features.size(); ++i) {
      const auto& f = truth.features[i];
      for (const auto& g : other.features) {
        if ((f.p_object_m - g.p_object_m).squaredNorm() > kPlaceToleranceM * kPlaceToleranceM) continue;
        double dist_sq = 0;
        for (std::size_t b = 0; b < f.descriptor.size(); ++b) {
          const double diff = static_cast<double>(f.descriptor[b]) - static_cast<double>(g.descriptor[b]);
          dist_sq += diff * diff;
        }
        if (dist_sq < kDescriptorToleranceSq) {
          d[i] = static_cast<float>(shared_value);
          break;
        }
      }
    }
    return d;
  }

  void EnsureDiscrimination(const Belief& belief) {
    for (const auto& object : belief.objects) {
      for (ClassId a : object.classes) {
        for (ClassId b : object.classes) {
          if (a == b || discrimination.count({a, b})) continue;
          const auto* ca = planner.database_.Find(a);
          const auto* cb = planner.database_.Find(b);
          discrimination[{a, b}] = ComputeDiscrimination(*ca, *cb);
        }
      }
    }
  }

  // ---- beliefs ---------------------------------------------------------------------------

  /// The objects of `scene` that can be planned over; invalid ones are reported in `skipped`.
  Belief MakeBelief(const estimation::Scene& scene, std::vector<std::string>* skipped) const {
    Belief belief;
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      const auto& h = scene.objects[i];
      try {
        estimation::Validate(h.belief);
        for (const auto& c : h.belief.components) {
          if (!planner.database_.Find(c.class_id))
            throw estimation::InvalidInput(estimation::InvalidInputKind::kUnknownClass,
                                           "class " + std::to_string(c.class_id) + " is not in the object database");
        }
        belief.objects.push_back(MakeObject(h));
      } catch (const std::exception& e) {
        if (skipped)
          skipped->push_back("object " + std::to_string(i) + " (instance " + std::to_string(h.instance_id) +
                             "): " + e.what());
      }
    }
    FinishBelief(belief);
    return belief;
  }

  void FinishBelief(Belief& belief) const {
    belief.entropy_now = 0;
    belief.all_satisfied = !belief.objects.empty();
    for (const auto& o : belief.objects) {
      belief.entropy_now += o.entropy_now;
      belief.all_satisfied = belief.all_satisfied && o.satisfied;
    }
  }

  /// An object's entropy as the value counts it: below the satisfaction threshold nothing
  /// is left to gain unless PlannerConfig::value_below_threshold.
  double Counted(double entropy) const {
    return config().value_below_threshold ? entropy : std::max(entropy, planner.estimation_.entropy_threshold);
  }

  /// @throws for a hypothesis the estimation core rejects.
  Object MakeObject(const estimation::ObjectHypothesis& h) const {
    Object o;
    o.hypothesis = h;
    o.moved = h;
    o.moved.belief = estimation::TransitionUpdate(h.belief, transition);
    o.entropy_now = Counted(estimation::EntropyUpperBound(h.belief));
    o.entropy_moved = Counted(estimation::EntropyUpperBound(o.moved.belief));
    o.satisfied = estimation::IsSatisfied(h, planner.estimation_);
    std::size_t heaviest = 0;
    for (std::size_t k = 0; k < h.belief.components.size(); ++k) {
      const auto& c = h.belief.components[k];
      Component comp;
      comp.weight = c.weight;
      comp.class_id = c.class_id;
      comp.object_class = planner.database_.Find(c.class_id);
      comp.mean = c.gaussian.mean;
      comp.X_world_object = estimation::IsometryFromPose(c.gaussian.mean);
      comp.enumerated = c.weight >= config().min_outcome_weight;
      o.components.push_back(comp);
      if (std::find(o.classes.begin(), o.classes.end(), c.class_id) == o.classes.end()) o.classes.push_back(c.class_id);
      if (c.weight > h.belief.components[heaviest].weight) heaviest = k;
    }
    std::sort(o.classes.begin(), o.classes.end());
    const auto& map = o.components[heaviest];
    o.shape = &map.object_class->shape;
    o.X_world_map = map.X_world_object;
    o.bounding_radius_m = o.shape->BoundingRadius();
    return o;
  }

  /// The belief after observing from a candidate with a given outcome per object.
  Belief NextBelief(const Belief& belief, const Evaluated& evaluated, std::mt19937_64* rng) const {
    Belief next;
    for (std::size_t i = 0; i < belief.objects.size(); ++i) {
      const Object& o = belief.objects[i];
      const auto& outcomes = evaluated.outcomes[i];
      const estimation::ObjectHypothesis* result = &o.moved;
      if (!rng) {
        // Most likely outcome: the heaviest component is the truth; seen when likely.
        std::size_t best = 0;
        for (std::size_t k = 1; k < o.components.size(); ++k)
          if (o.components[k].weight > o.components[best].weight) best = k;
        if (outcomes[best].posterior && outcomes[best].detection_probability >= 0.5)
          result = &*outcomes[best].posterior;
      } else {
        std::vector<double> weights;
        for (const auto& c : o.components) weights.push_back(c.weight);
        std::discrete_distribution<std::size_t> pick(weights.begin(), weights.end());
        const std::size_t k = pick(*rng);
        std::uniform_real_distribution<double> u(0.0, 1.0);
        if (outcomes[k].posterior && u(*rng) < outcomes[k].detection_probability) result = &*outcomes[k].posterior;
      }
      next.objects.push_back(MakeObject(*result));
    }
    FinishBelief(next);
    return next;
  }

  // ---- unknown space ---------------------------------------------------------------------

  /// The unknown samples of the exploration grid, each with the share it is expected to be
  /// revealed with; returns the views taken (PlanInput::views_taken, and the view just taken).
  std::vector<TakenView> PrepareUnknown(const Belief& belief, const OccupancyMap* occupancy, const PlanInput& input) {
    unknown_points.clear();
    revealable.clear();
    taken_views.clear();
    unexplained_cells = 0;
    const auto& c = config();
    if (!occupancy || (c.exploration_weight <= 0.0 && c.explore_until_m3 <= 0.0)) return taken_views;
    const double g = c.exploration_grid_m;
    unknown_cell_m3 = g * g * g;
    // Cell centres from -half + g/2 below half, x outermost, z innermost (summed up as
    // before, so the samples stay bit for bit where earlier figures had them).
    const auto centres = [g](double from, double below) {
      std::vector<double> out;
      for (double v = from + g / 2; v < below; v += g) out.push_back(v);
      return out;
    };
    const auto xs = centres(-c.workspace_half_x_m, c.workspace_half_x_m);
    const auto ys = centres(-c.workspace_half_y_m, c.workspace_half_y_m);
    const auto zs = centres(0.0, c.workspace_height_m);
    const int nx = static_cast<int>(xs.size()), ny = static_cast<int>(ys.size()), nz = static_cast<int>(zs.size());
    std::vector<Eigen::Vector3d> samples;
    samples.reserve(xs.size() * ys.size() * zs.size());
    for (double x : xs)
      for (double y : ys)
        for (double z : zs) samples.emplace_back(x, y, z);
    const std::vector<std::uint8_t> unexplained = UnexplainedCells(belief, occupancy, nx, ny, nz);
    // Marks from a grid of another shape (the configuration changed) say nothing here.
    for (const auto& view : input.views_taken)
      if (view.saw_through.size() == samples.size() && IsFinite(view.X_world_camera)) taken_views.push_back(view);
    // Unknown space that a view had on an open sight line and did not reveal is where stereo
    // found no surface to carve up to (texture-poor, or in the right camera's shadow). The
    // same view again would not reveal it, and each such view makes it less likely that
    // another one does (exploration_unrevealed_factor): so space no view can reveal stops
    // earning reward and holding up the termination. Remembered, because a surface found
    // later can block the sight line afterwards. Unexplained occupied space likewise: a view
    // that had it in sight and still recognised nothing there says the next one may not.
    TakenView* here = nullptr;
    if (input.view_taken_here && IsFinite(input.X_world_camera)) {
      for (auto& view : taken_views)
        if (SamePose(view.X_world_camera, input.X_world_camera)) here = &view;
      if (!here) {
        taken_views.push_back({input.X_world_camera, std::vector<std::uint8_t>(samples.size(), 0)});
        here = &taken_views.back();
      }
    }
    const Eigen::Isometry3d X_camera_world = input.X_world_camera.inverse();
    const Eigen::Vector3d eye = input.X_world_camera.translation();
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const Eigen::Vector3d& p = samples[k];
      const bool unknown = occupancy->Unknown(p);
      if (!unknown && !unexplained[k]) continue;
      if (unknown) unknown_points.push_back(p);
      // With free space below it, no undiscovered object can stand there.
      if (unknown && !unexplained[k] && !NothingFreeBelow(p, c.exploration_support_step_m, occupancy)) continue;
      // Every sample on an open sight line counts here, however deep behind unknown space:
      // had stereo found a surface behind it, the ray to that surface would have carved it.
      // Space hidden from this view behind occupied space is not revealed by it again either:
      // were the occupied cells stereo's junk that another view carves, this view would see
      // the same junk again (without the mark it bounced between two views that unblocked
      // each other's sight lines). It says nothing to other views about the space.
      if (here && here->saw_through[k] != TakenView::kSawThrough) {
        const Sight sight = SightOf(X_camera_world, eye, p, occupancy, /*with_front=*/false);
        if (sight.open)
          here->saw_through[k] = TakenView::kSawThrough;
        else if (sight.in_view)
          here->saw_through[k] = TakenView::kHiddenFromIt;
      }
      int views = 0;
      for (const auto& view : taken_views) views += view.saw_through[k] == TakenView::kSawThrough;
      const double cell = unexplained[k] ? std::max(unknown ? 1.0 : 0.0, c.exploration_unexplained_weight) : 1.0;
      const double weight = cell * std::pow(c.exploration_unrevealed_factor, views);
      if (weight > 0.0) revealable.push_back({p, weight, k, unexplained[k] != 0});
    }
    return taken_views;
  }

  /// Per exploration grid cell (PrepareUnknown's order): 1 where it holds at least
  /// unexplained_min_cells occupied map cells that no component of any object explains
  /// (outside every component's bounding sphere by more than unexplained_margin_m), that
  /// stand on something (NothingFreeBelow) and that are neither the table's top nor at its edges.
  /// All 0 when exploration_unexplained_weight is 0.
  std::vector<std::uint8_t> UnexplainedCells(const Belief& belief, const OccupancyMap* occupancy, int nx, int ny,
                                             int nz) {
    const auto& c = config();
    std::vector<std::uint8_t> counts(static_cast<std::size_t>(nx) * ny * nz, 0);
    if (c.exploration_unexplained_weight <= 0.0) return counts;
    struct Sphere {
      Eigen::Vector3d centre;
      double radius;
    };
    std::vector<Sphere> explained;
    for (const auto& object : belief.objects)
      for (const auto& comp : object.components)
        if (comp.object_class)
          explained.push_back(
              {comp.X_world_object.translation(), comp.object_class->shape.BoundingRadius() + c.unexplained_margin_m});
    const double g = c.exploration_grid_m;
    const double edge = c.unexplained_edge_margin_m;
    const Eigen::Vector3d lo(-c.workspace_half_x_m + edge, -c.workspace_half_y_m + edge, c.unexplained_min_height_m);
    const Eigen::Vector3d hi(c.workspace_half_x_m - edge, c.workspace_half_y_m - edge, c.workspace_height_m);
    if ((hi - lo).minCoeff() <= 0.0) return counts;
    for (const Eigen::Vector3d& p : occupancy->OccupiedCells(lo, hi)) {
      if (!p.allFinite() || (p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
      if (!NothingFreeBelow(p, c.unexplained_support_step_m, occupancy)) continue;
      const bool own = std::any_of(explained.begin(), explained.end(),
                                   [&](const Sphere& s) { return (p - s.centre).squaredNorm() < s.radius * s.radius; });
      if (own) continue;
      const long i = std::lround(std::floor((p.x() + c.workspace_half_x_m) / g));
      const long j = std::lround(std::floor((p.y() + c.workspace_half_y_m) / g));
      const long k = std::lround(std::floor(p.z() / g));
      if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) continue;
      auto& count = counts[(static_cast<std::size_t>(i) * ny + static_cast<std::size_t>(j)) * nz + k];
      if (count < 255) ++count;
    }
    for (auto& count : counts) {
      count = count >= c.unexplained_min_cells ? 1 : 0;
      unexplained_cells += count;
    }
    return counts;
  }

  /// Whether nothing straight below p down to the table top was seen free, tested every
  /// `step` (true when step is 0).
  static bool NothingFreeBelow(const Eigen::Vector3d& p, double step, const OccupancyMap* occupancy) {
    if (step <= 0.0) return true;
    for (double z = p.z() - step; z > 0.0; z -= step)
      if (occupancy->Free({p.x(), p.y(), z})) return false;
    return true;
  }

  /// Distance along eye -> p at which the segment enters the workspace box (0 when the eye
  /// is inside; slab method).
  double EnterWorkspace(const Eigen::Vector3d& eye, const Eigen::Vector3d& p) const {
    const auto& c = config();
    const Eigen::Vector3d lo(-c.workspace_half_x_m, -c.workspace_half_y_m, 0.0);
    const Eigen::Vector3d hi(c.workspace_half_x_m, c.workspace_half_y_m, c.workspace_height_m);
    const Eigen::Vector3d d = p - eye;
    const double length = d.norm();
    double t_enter = 0.0;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(d[k]) < 1e-12) continue;
      const double t0 = (lo[k] - eye[k]) / d[k], t1 = (hi[k] - eye[k]) / d[k];
      t_enter = std::max(t_enter, std::min(t0, t1));
    }
    return std::clamp(t_enter, 0.0, 1.0) * length;
  }

  double UnknownWorkspaceVolume() const { return static_cast<double>(unknown_points.size()) * unknown_cell_m3; }

  /// Whether a view (X_camera_world, eye in world) has the unknown sample p in sight: in its
  /// frustum and range, and its sight line not blocked by occupied space (the inside of an
  /// object, surrounded by its occupied surface, is in no view's sight). With `front_only`,
  /// not deeper than exploration_reveal_depth_m behind unknown space either (what a view is
  /// expected to reveal: stereo sees surfaces).
  bool InSight(const Eigen::Isometry3d& X_camera_world, const Eigen::Vector3d& eye, const Eigen::Vector3d& p,
               const OccupancyMap* occupancy, bool front_only) const {
    const Sight sight = SightOf(X_camera_world, eye, p, occupancy, front_only);
    return front_only ? sight.front : sight.open;
  }

  /// in_view: in the frustum and range; open: that, on a sight line not blocked by occupied
  /// space; front: open and at most exploration_reveal_depth_m behind unknown space (what a
  /// view is expected to reveal). Without `with_front`, front is not to be read (one test fewer).
  /// With exploration_stereo_sight, of both cameras of the pair (X_camera_world and eye are
  /// the left one's): stereo measures only what both see, the right camera's shadow and the
  /// strip of the left image outside the right one's stay unknown (the depth behind unknown
  /// space is the left camera's, along whose rays the scene model carves).
  struct Sight {
    bool in_view{false};
    bool open{false};
    bool front{false};
  };
  Sight SightOf(const Eigen::Isometry3d& X_camera_world, const Eigen::Vector3d& eye, const Eigen::Vector3d& p,
                const OccupancyMap* occupancy, bool with_front) const {
    const Eigen::Vector3d q = X_camera_world * p;
    const Sight left = MonoSightOf(q, eye, p, occupancy, with_front);
    if (!config().exploration_stereo_sight || !left.in_view) return left;
    const Eigen::Vector3d baseline(config().camera.baseline_m, 0.0, 0.0);
    const Eigen::Vector3d right_eye = eye + X_camera_world.linear().transpose() * baseline;
    const Sight right = MonoSightOf(q - baseline, right_eye, p, occupancy, /*with_front=*/false);
    return {right.in_view, left.open && right.open, left.front && right.open};
  }
  /// SightOf for one camera at `eye` that has p at q (its optical frame).
  Sight MonoSightOf(const Eigen::Vector3d& q, const Eigen::Vector3d& eye, const Eigen::Vector3d& p,
                    const OccupancyMap* occupancy, bool with_front) const {
    if (q.z() <= 0.05 || q.norm() > config().max_range_m) return {};
    const Eigen::Vector2d uv = intrinsics.Project(q);
    if (uv.x() < 0 || uv.y() < 0 || uv.x() > intrinsics.width - 1 || uv.y() > intrinsics.height - 1) return {};
    // Stop one grid cell short, so that the sample's own cell does not block its view.
    const double margin = config().exploration_grid_m;
    const double length = (p - eye).norm();
    if (!occupancy || length <= margin) return {true, true, true};
    const Eigen::Vector3d short_of_p = eye + (p - eye) * ((length - margin) / length);
    const double reveal_depth = config().exploration_reveal_depth_m;
    if (!with_front || reveal_depth <= 0.0) {
      const bool open = !occupancy->SegmentOccupied(eye, short_of_p);
      return {true, open, open && with_front};
    }
    // From where the sight line enters the workspace (space outside it, around the cameras,
    // is taken as free even where no view has covered it yet).
    const double enter = EnterWorkspace(eye, p);
    if (enter >= length - margin) return {true, true, true};
    const Eigen::Vector3d from = eye + (p - eye) * (enter / length);
    const auto line = occupancy->FirstNonFree(from, short_of_p);
    if (line.occupied) return {true, false, false};
    return {true, true, (length - margin - enter) - line.free_m <= reveal_depth};  // not deep behind unknown space
  }

  /// Unknown workspace volume the candidate is expected to reveal: the revealable unknown
  /// samples (PrepareUnknown) in its sight, each with its weight.
  /// `sight`, when given, receives the revealable samples (indices into `revealable`) in the
  /// view's front (counted) and on its open sight lines (for the exploration tour).
  double UnknownVolumeInView(const Eigen::Isometry3d& X_world_camera, const OccupancyMap* occupancy,
                             TourSight* sight = nullptr) const {
    const Eigen::Isometry3d X_camera_world = X_world_camera.inverse();
    const Eigen::Vector3d eye = X_world_camera.translation();
    const TakenView* before = nullptr;  // this very view, taken already
    for (const auto& view : taken_views)
      if (SamePose(view.X_world_camera, X_world_camera)) before = &view;
    double seen = 0.0;
    for (std::size_t k = 0; k < revealable.size(); ++k) {
      const auto& s = revealable[k];
      if (before && before->saw_through[s.grid_index]) continue;
      const Sight in = SightOf(X_camera_world, eye, s.p_world, occupancy, /*with_front=*/true);
      if (in.front) seen += s.weight;
      if (sight && in.front) sight->front.push_back(static_cast<std::uint32_t>(k));
      if (sight && in.open) sight->open.push_back(static_cast<std::uint32_t>(k));
    }
    return seen * unknown_cell_m3;
  }

  /// PlannerConfig::exploration_tour: the tour over the evaluated candidates `ok` (at most
  /// tour_max_candidates of them, the most revealing), as indices into the candidates.
  std::vector<std::size_t> Tour(const PlanInput& input, const Eigen::Isometry3d& X_world_from,
                                const std::vector<std::size_t>& ok, const std::vector<double>& unknown_m3,
                                const std::vector<TourSight>& in_sight) const {
    std::vector<std::size_t> chosen = ok;
    // The most revealing first (ties: candidate order), then cut to the limit.
    std::stable_sort(chosen.begin(), chosen.end(),
                     [&](std::size_t a, std::size_t b) { return unknown_m3[a] > unknown_m3[b]; });
    chosen.resize(std::min(chosen.size(), static_cast<std::size_t>(config().tour_max_candidates)));
    std::sort(chosen.begin(), chosen.end());
    std::vector<double> from(chosen.size());
    std::vector<std::vector<double>> between(chosen.size(), std::vector<double>(chosen.size(), 0.0));
    std::vector<TourSight> sight(chosen.size());
    for (std::size_t a = 0; a < chosen.size(); ++a) {
      const auto& X_a = input.candidates[chosen[a]].X_world_camera;
      from[a] = MovementCost(config(), X_world_from, X_a);
      for (std::size_t b = 0; b < chosen.size(); ++b)
        between[a][b] = MovementCost(config(), X_a, input.candidates[chosen[b]].X_world_camera);
      sight[a] = in_sight[chosen[a]];
    }
    std::vector<double> sample_m3(revealable.size());
    for (std::size_t k = 0; k < revealable.size(); ++k) sample_m3[k] = revealable[k].weight * unknown_cell_m3;
    TourModel model;
    model.until_m3 = config().explore_until_m3;
    model.unrevealed_factor = config().exploration_unrevealed_factor;
    model.front_left_share = config().tour_front_left_share;
    model.left_cost_per_m3 = config().tour_left_cost_per_m3;
    if (config().tour_unexplained_left_cost_per_m3 > 0.0) {
      model.sample_left_cost_per_m3.resize(revealable.size());
      for (std::size_t k = 0; k < revealable.size(); ++k)
        model.sample_left_cost_per_m3[k] =
            revealable[k].unexplained ? config().tour_unexplained_left_cost_per_m3 : config().tour_left_cost_per_m3;
    }
    const double share = config().tour_deep_share;
    model.deep_shares =
        config().tour_hedge ? std::vector<double>{0.0, share, std::min(1.0, 2.0 * share)} : std::vector<double>{share};
    model.tie_margin = config().tour_tie_margin;
    if (model.tie_margin > 0.0)
      for (std::size_t a = 0; a < chosen.size(); ++a) model.first_move_preference.push_back(unknown_m3[chosen[a]]);
    std::vector<std::size_t> order = CheapestExplorationTour(from, between, sight, sample_m3, model);
    for (auto& i : order) i = chosen[i];
    return order;
  }

  // ---- predicted observation ---------------------------------------------------------------

  struct FeaturePrediction {
    double visible{0.0};
    double unoccluded{0.0};
    /// Per class of the object (Object::classes order): summed discrimination of the
    /// unoccluded features against that class (0 for the true class).
    std::vector<double> discriminating;
  };

  FeaturePrediction PredictFeatures(const Belief& belief, std::size_t object_index, const Component& comp,
                                    const perception::ViewGeometry& view, const OccupancyMap* occupancy) const {
    const Object& object = belief.objects[object_index];
    FeaturePrediction out;
    out.discriminating.assign(object.classes.size(), 0.0);
    const sim::ObjectClass& cls = *comp.object_class;
    const auto visible = perception::VisibleFeatureIndices(cls, comp.X_world_object, view);
    out.visible = static_cast<double>(visible.size());
    if (visible.empty()) return out;

    const Eigen::Vector3d eye = view.X_world_camera.translation();
    const Eigen::Vector3d centre = comp.X_world_object.translation();
    const double radius = cls.shape.BoundingRadius();
    // Only hypotheses near the sight line to this object can hide any of its features.
    std::vector<const Object*> occluders;
    for (std::size_t j = 0; j < belief.objects.size(); ++j) {
      if (j == object_index) continue;
      const Object& other = belief.objects[j];
      if (SegmentPointDistance(eye, centre, other.X_world_map.translation()) < other.bounding_radius_m + radius)
        occluders.push_back(&other);
    }
    std::vector<const std::vector<float>*> tables(object.classes.size(), nullptr);
    for (std::size_t c = 0; c < object.classes.size(); ++c) {
      if (object.classes[c] == comp.class_id) continue;
      tables[c] = &discrimination.at({comp.class_id, object.classes[c]});
    }

    const std::size_t rays = static_cast<std::size_t>(config().occlusion_rays);
    const std::size_t stride = (visible.size() + rays - 1) / rays;
    std::size_t sampled = 0;
    double unoccluded = 0;
    std::vector<double> discriminating(object.classes.size(), 0.0);
    for (std::size_t s = 0; s < visible.size(); s += stride) {
      ++sampled;
      const std::uint32_t f = visible[s];
      const Eigen::Vector3d p = comp.X_world_object * cls.features[f].p_object_m.cast<double>();
      bool hidden = false;
      for (const Object* other : occluders) {
        if (perception::RayHitsShape(eye, p, *other->shape, other->X_world_map, config().occlusion_shrink_m)) {
          hidden = true;
          break;
        }
      }
      if (!hidden && occupancy) {
        const Eigen::Vector3d d = p - eye;
        const double length = d.norm();
        const double end = length - config().occupancy_end_margin_m;
        if (end > 0 && occupancy->SegmentOccupied(eye, eye + d * (end / length))) hidden = true;
      }
      if (hidden) continue;
      unoccluded += 1;
      for (std::size_t c = 0; c < tables.size(); ++c)
        if (tables[c]) discriminating[c] += (*tables[c])[f];
    }
    const double scale = static_cast<double>(visible.size()) / static_cast<double>(sampled);
    out.unoccluded = unoccluded * scale;
    for (std::size_t c = 0; c < discriminating.size(); ++c) out.discriminating[c] = discriminating[c] * scale;
    return out;
  }

  /// The predicted detection of `comp` (as the truth) from the view, or nullopt when it
  /// would not be detected at all.
  std::optional<estimation::Detection> PredictDetection(const Object& object, const Component& comp,
                                                        const FeaturePrediction& features,
                                                        const Eigen::Isometry3d& X_world_camera,
                                                        double* detection_probability) const {
    const auto& model = planner.model_;
    *detection_probability = 0.0;
    const double matched = model.ExpectedMatchedFeatures(features.unoccluded);
    if (matched < model.min_matched_features) return std::nullopt;
    *detection_probability = model.DetectionProbability(features.unoccluded);
    if (*detection_probability <= 1e-9) return std::nullopt;

    Matrix6d R = model.CovarianceWorld(X_world_camera, comp.mean.head<3>(), comp.mean.tail<3>(), matched);
    R = 0.5 * (R + R.transpose());
    // Class likelihoods: the recognizer's evidence for the true class over another grows with
    // the matched features that tell them apart (see README, "Predicted class likelihood").
    const double match_share = features.unoccluded > 0 ? matched / features.unoccluded : 0.0;
    std::vector<double> likelihood(object.classes.size());
    double total = 0;
    for (std::size_t c = 0; c < object.classes.size(); ++c) {
      const double evidence = config().class_evidence_per_feature * match_share * features.discriminating[c];
      likelihood[c] = std::exp(-evidence);
      total += likelihood[c];
    }
    const double floor = config().class_likelihood_floor;
    const double n = static_cast<double>(object.classes.size());
    estimation::Detection detection;
    for (std::size_t c = 0; c < object.classes.size(); ++c) {
      estimation::MixtureComponent m;
      m.weight = (1.0 - floor * n) * likelihood[c] / total + floor;
      if (n == 1) m.weight = 1.0;
      m.class_id = object.classes[c];
      m.gaussian.mean = comp.mean;
      m.gaussian.covariance = R;
      detection.likelihood.components.push_back(m);
    }
    return detection;
  }

  // ---- one candidate -----------------------------------------------------------------------

  /// Scores one (already reachable) candidate on `belief`. @throws on a numerical failure
  /// (the caller reports the candidate failed).
  perception::ViewGeometry ViewFrom(const Candidate& candidate) const {
    return perception::MakeViewGeometry(intrinsics, candidate.X_world_camera, config());
  }

  /// Object `i`'s predicted observation from `view` (the candidate moves the camera or not).
  /// `outcomes`, when given, receives each component's outcome (look-ahead).
  /// @throws std::runtime_error when the expected entropy is not finite.
  ObjectPrediction PredictObject(const Belief& belief, std::size_t i, const perception::ViewGeometry& view, bool moves,
                                 const OccupancyMap* occupancy, std::vector<ComponentOutcome>* outcomes) const {
    const Object& object = belief.objects[i];
    const estimation::ObjectHypothesis& prior = moves ? object.moved : object.hypothesis;
    const double prior_entropy = moves ? object.entropy_moved : object.entropy_now;
    ObjectPrediction p;
    p.instance_id = object.hypothesis.instance_id;
    p.prior_entropy = prior_entropy;
    double expected = 0;
    double mass = 0;
    if (outcomes) outcomes->resize(object.components.size());
    for (std::size_t k = 0; k < object.components.size(); ++k) {
      const Component& comp = object.components[k];
      if (!comp.enumerated) continue;
      const FeaturePrediction features = PredictFeatures(belief, i, comp, view, occupancy);
      double pd = 0;
      const auto detection = PredictDetection(object, comp, features, view.X_world_camera, &pd);
      double h_detected = prior_entropy;
      if (detection) {
        auto posterior = estimation::UpdateHypothesis(prior, *detection, update_config, shapes);
        h_detected = Counted(estimation::EntropyUpperBound(posterior.belief));
        if (outcomes) (*outcomes)[k].posterior = std::move(posterior);
      }
      if (outcomes) (*outcomes)[k].detection_probability = pd;
      expected += comp.weight * (pd * h_detected + (1.0 - pd) * prior_entropy);
      mass += comp.weight;
      p.visible_features += comp.weight * features.visible;
      p.unoccluded_features += comp.weight * features.unoccluded;
      p.detection_probability += comp.weight * pd;
    }
    expected += (1.0 - mass) * prior_entropy;  // components not enumerated: not observed
    p.expected_entropy = expected;
    if (!std::isfinite(expected))
      throw std::runtime_error("object " + std::to_string(p.instance_id) + ": expected entropy is not finite");
    return p;
  }

  /// The row of Table II from the objects' predictions (summed in object order: the same sum
  /// however the predictions were computed) and the unknown volume in view.
  CandidateEvaluation Row(const Belief& belief, const Candidate& candidate, const Eigen::Isometry3d& X_world_from,
                          std::vector<ObjectPrediction> objects, double unknown_volume_m3) const {
    CandidateEvaluation e;
    e.viewpoint_id = candidate.viewpoint_id;
    e.cost = MovementCost(config(), X_world_from, candidate.X_world_camera);
    double expected_total = 0;
    for (const auto& p : objects) expected_total += p.expected_entropy;
    e.objects = std::move(objects);
    e.expected_entropy = expected_total;
    e.value = belief.entropy_now - expected_total;
    e.unknown_volume_m3 = unknown_volume_m3;
    const double exploration = config().exploration_weight * e.unknown_volume_m3;
    e.reward = -config().alpha * expected_total - e.cost + exploration;
    e.lookahead_value = config().alpha * e.value - e.cost + exploration;
    return e;
  }

  Evaluated Evaluate(const Belief& belief, const Candidate& candidate, const Eigen::Isometry3d& X_world_from,
                     const OccupancyMap* occupancy, bool keep_outcomes) const {
    Evaluated out;
    const bool moves = !SamePose(X_world_from, candidate.X_world_camera);
    const perception::ViewGeometry view = ViewFrom(candidate);
    std::vector<ObjectPrediction> objects;
    if (keep_outcomes) out.outcomes.resize(belief.objects.size());
    for (std::size_t i = 0; i < belief.objects.size(); ++i)
      objects.push_back(PredictObject(belief, i, view, moves, occupancy, keep_outcomes ? &out.outcomes[i] : nullptr));
    out.evaluation = Row(belief, candidate, X_world_from, std::move(objects),
                         UnknownVolumeInView(candidate.X_world_camera, occupancy));
    return out;
  }

  /// Why a candidate cannot be evaluated from `from_id`/`X_world_from`, or empty.
  std::string Unavailable(const Candidate& candidate, std::uint32_t from_id, const Eigen::Isometry3d& X_world_from,
                          const PlanInput& input) const {
    if (!IsFinite(candidate.X_world_camera)) return "candidate pose is not finite";
    if (std::find(unreachable_ids.begin(), unreachable_ids.end(), candidate.viewpoint_id) != unreachable_ids.end())
      return "listed in planner.unreachable_viewpoints";
    if (input.reachable && !input.reachable(candidate)) return "not reachable";
    const bool here = (from_id != 0 && candidate.viewpoint_id == from_id) ||
                      (from_id == 0 && SamePose(candidate.X_world_camera, X_world_from));
    if (here && !config().allow_stay) return "the current viewpoint (planner.allow_stay is false)";
    return {};
  }

  /// Eq. 10 in the value form: the best discounted value of `horizon` more moves from `belief`.
  double BestValue(const Belief& belief, std::uint32_t from_id, const Eigen::Isometry3d& X_world_from,
                   const PlanInput& input, int horizon, std::mt19937_64& rng) const {
    if (horizon <= 0 || belief.all_satisfied) return 0.0;
    double best = -std::numeric_limits<double>::infinity();
    for (const auto& candidate : input.candidates) {
      if (!Unavailable(candidate, from_id, X_world_from, input).empty()) continue;
      try {
        best = std::max(best, Q(belief, candidate, X_world_from, input, horizon, rng, nullptr));
      } catch (const std::exception&) {
        // A candidate that fails here is simply not an option further down the tree.
      }
    }
    // Not moving on is always possible (worth 0): a later move only adds when it pays.
    return std::isfinite(best) ? std::max(best, 0.0) : 0.0;
  }

  double Q(const Belief& belief, const Candidate& candidate, const Eigen::Isometry3d& X_world_from,
           const PlanInput& input, int horizon, std::mt19937_64& rng, CandidateEvaluation* first) const {
    Evaluated evaluated = Evaluate(belief, candidate, X_world_from, input.occupancy, horizon > 1);
    double q = evaluated.evaluation.lookahead_value;
    if (horizon > 1) {
      const int samples = config().outcome_samples;
      double future = 0;
      for (int s = 0; s < samples; ++s) {
        const Belief next = NextBelief(belief, evaluated, samples > 1 ? &rng : nullptr);
        future += BestValue(next, candidate.viewpoint_id, candidate.X_world_camera, input, horizon - 1, rng);
      }
      q += config().discount * future / samples;
    }
    if (first) {
      evaluated.evaluation.lookahead_value = q;
      *first = std::move(evaluated.evaluation);
    }
    return q;
  }
};

// ---------------------------------------------------------------------------------------
// Planner

Planner::Planner(PlannerConfig config, estimation::EstimationConfig estimation, perception::MeasurementModel model,
                 const sim::ObjectDatabase& database)
    : config_(std::move(config)),
      estimation_(estimation),
      model_(std::move(model)),
      database_(database),
      strategy_(ParseStrategy(config_.strategy)) {
  config_.Validate();
  estimation_.Validate();
  model_.Validate();
  pool_ = std::make_unique<WorkerPool>(config_.workers);
  impl_ = std::make_unique<Impl>(*this);
}

Planner::~Planner() = default;

Plan Planner::MakePlan(const PlanInput& input) {
  const auto started = std::chrono::steady_clock::now();
  Plan plan;
  plan.strategy = config_.strategy;
  Impl& impl = *impl_;

  const Impl::Belief belief = impl.MakeBelief(*input.belief, &plan.skipped_objects);
  plan.current_entropy = belief.entropy_now;
  impl.EnsureDiscrimination(belief);
  plan.views_taken = impl.PrepareUnknown(belief, input.occupancy, input);
  plan.unexplained_cells = impl.unexplained_cells;

  // Where the camera stands: the given id, else the candidate at the camera's pose.
  std::uint32_t current_id = input.current_viewpoint_id;
  const Eigen::Isometry3d X_world_from =
      IsFinite(input.X_world_camera) ? input.X_world_camera : Eigen::Isometry3d::Identity();
  if (current_id == 0) {
    for (const auto& c : input.candidates)
      if (IsFinite(c.X_world_camera) && SamePose(c.X_world_camera, X_world_from)) current_id = c.viewpoint_id;
  }

  const std::size_t n = input.candidates.size();
  plan.candidates.resize(n);
  std::vector<std::string> unavailable(n);
  for (std::size_t i = 0; i < n; ++i) {
    plan.candidates[i].viewpoint_id = input.candidates[i].viewpoint_id;
    unavailable[i] = impl.Unavailable(input.candidates[i], current_id, X_world_from, input);
    if (!unavailable[i].empty()) {
      plan.candidates[i].status = CandidateStatus::kUnreachable;
      plan.candidates[i].reason = unavailable[i];
    }
  }
  const auto fail = [&](std::size_t i, const std::string& reason) {
    plan.candidates[i] = CandidateEvaluation{};
    plan.candidates[i].viewpoint_id = input.candidates[i].viewpoint_id;
    plan.candidates[i].status = CandidateStatus::kFailed;
    plan.candidates[i].reason = reason;
  };
  std::vector<double> unknown_m3;   // per candidate (not lookahead)
  std::vector<TourSight> in_sight;  // per candidate, with exploration_tour
  if (strategy_ == Strategy::kLookahead) {
    // A look-ahead tree per candidate: work enough to share by candidates.
    pool_->ParallelFor(n, [&](std::size_t i) {
      if (!unavailable[i].empty()) return;
      const Candidate& candidate = input.candidates[i];
      try {
        std::mt19937_64 rng(sim::CombineSeeds(sim::CombineSeeds(config_.seed, static_cast<std::uint64_t>(input.step)),
                                              candidate.viewpoint_id));
        impl.Q(belief, candidate, X_world_from, input, config_.lookahead_horizon, rng, &plan.candidates[i]);
        plan.candidates[i].status = CandidateStatus::kOk;
      } catch (const std::exception& e) {
        fail(i, e.what());
      }
    });
  } else {
    // One work item per (candidate, object), and one per candidate for the unknown space in
    // view: a few candidates of many objects still share out evenly (by candidate alone, 7
    // candidates split 4 / 3 between two workers). Rows are summed in object order, so the
    // plan is the same for any worker count.
    const std::size_t m = belief.objects.size() + 1;
    std::vector<ObjectPrediction> predictions(n * m);
    unknown_m3.assign(n, 0.0);
    in_sight.assign(n, {});
    std::vector<std::string> errors(n * m);
    pool_->ParallelFor(n * m, [&](std::size_t item) {
      const std::size_t i = item / m, j = item % m;
      if (!unavailable[i].empty()) return;
      const Candidate& candidate = input.candidates[i];
      try {
        if (j + 1 == m) {
          unknown_m3[i] = impl.UnknownVolumeInView(candidate.X_world_camera, input.occupancy,
                                                   config_.exploration_tour ? &in_sight[i] : nullptr);
        } else {
          const bool moves = !SamePose(X_world_from, candidate.X_world_camera);
          predictions[item] = impl.PredictObject(belief, j, impl.ViewFrom(candidate), moves, input.occupancy, nullptr);
        }
      } catch (const std::exception& e) {
        errors[item] = e.what();
      }
    });
    for (std::size_t i = 0; i < n; ++i) {
      if (!unavailable[i].empty()) continue;
      const auto first_error = std::find_if(errors.begin() + static_cast<std::ptrdiff_t>(i * m),
                                            errors.begin() + static_cast<std::ptrdiff_t>((i + 1) * m),
                                            [](const std::string& e) { return !e.empty(); });
      if (first_error != errors.begin() + static_cast<std::ptrdiff_t>((i + 1) * m)) {
        fail(i, *first_error);
        continue;
      }
      std::vector<ObjectPrediction> objects(predictions.begin() + static_cast<std::ptrdiff_t>(i * m),
                                            predictions.begin() + static_cast<std::ptrdiff_t>(i * m + m - 1));
      plan.candidates[i] = impl.Row(belief, input.candidates[i], X_world_from, std::move(objects), unknown_m3[i]);
      plan.candidates[i].status = CandidateStatus::kOk;
    }
  }

  // Termination (paper V.D): every object satisfied, or the step limit. Beyond the paper
  // (explore_until_m3 > 0): not while some candidate would still reveal more unknown
  // workspace than that, where undiscovered objects may hide. Decided on what is left to
  // see, not on what the last move saw, so a wasted move (back to a view already taken) does
  // not end the search. Without a map nothing is known about unknown space: exploration
  // cannot be finished.
  const bool exploring =
      input.occupancy != nullptr && (config_.exploration_weight > 0.0 || config_.explore_until_m3 > 0.0);
  plan.unknown_workspace_m3 = exploring ? impl.UnknownWorkspaceVolume() : -1.0;
  plan.revealable_m3 = exploring ? 0.0 : -1.0;
  for (const auto& c : plan.candidates)
    if (exploring && c.status == CandidateStatus::kOk)
      plan.revealable_m3 = std::max(plan.revealable_m3, c.unknown_volume_m3);
  const bool explored = config_.explore_until_m3 <= 0.0 || (exploring && plan.revealable_m3 < config_.explore_until_m3);
  if (belief.all_satisfied && plan.skipped_objects.empty() && explored) {
    plan.terminate = true;
    plan.reason = config_.explore_until_m3 > 0.0 ? "every object is satisfied and the workspace explored"
                                                 : "every object is satisfied";
  } else if (input.step >= config_.max_steps) {
    plan.terminate = true;
    plan.reason = "step limit reached (" + std::to_string(config_.max_steps) + " moves)";
  }

  std::vector<std::size_t> ok;
  for (std::size_t i = 0; i < n; ++i)
    if (plan.candidates[i].status == CandidateStatus::kOk) ok.push_back(i);
  if (!plan.terminate) {
    std::optional<std::size_t> chosen;
    if (!ok.empty() && strategy_ == Strategy::kGreedy && config_.exploration_tour && exploring &&
        belief.all_satisfied && plan.skipped_objects.empty() && config_.explore_until_m3 > 0.0) {
      // Only unknown space is left: covering it is a tour, and one-step choices jump across
      // the table to the most revealing view, then back for what lies between.
      const auto order = impl.Tour(input, X_world_from, ok, unknown_m3, in_sight);
      if (!order.empty()) chosen = order.front();
      for (std::size_t i : order) plan.tour.push_back(plan.candidates[i].viewpoint_id);
    }
    if (ok.empty()) {
      plan.reason = "no candidate could be evaluated";
    } else if (chosen) {
      // the exploration tour's first view
    } else if (strategy_ == Strategy::kGreedy || strategy_ == Strategy::kLookahead) {
      // First best in candidate order, so ties do not depend on timing.
      chosen = ok.front();
      for (std::size_t i : ok) {
        const auto& c = plan.candidates[i];
        const auto& b = plan.candidates[*chosen];
        const bool better =
            strategy_ == Strategy::kGreedy ? c.reward > b.reward : c.lookahead_value > b.lookahead_value;
        if (better) chosen = i;
      }
    } else if (strategy_ == Strategy::kRandom) {
      std::mt19937_64 rng(sim::CombineSeeds(config_.seed, static_cast<std::uint64_t>(input.step)));
      std::uniform_int_distribution<std::size_t> pick(0, ok.size() - 1);
      chosen = ok[pick(rng)];
    } else {
      // incremental: the next viewpoint around the table in the configured direction, on the
      // camera's ring (same height within 5 cm) when there is one.
      const double from_azimuth = Azimuth(X_world_from);
      double best_step = std::numeric_limits<double>::infinity();
      bool best_same_ring = false;
      for (std::size_t i : ok) {
        const auto& X = input.candidates[i].X_world_camera;
        double step = (Azimuth(X) - from_azimuth) * config_.incremental_direction;
        while (step <= 1e-6) step += estimation::kTwoPi;
        const bool same_ring = std::abs(X.translation().z() - X_world_from.translation().z()) < 0.05;
        if ((same_ring && !best_same_ring) || (same_ring == best_same_ring && step < best_step - 1e-9)) {
          chosen = i;
          best_step = step;
          best_same_ring = same_ring;
        }
      }
    }
    if (chosen) plan.chosen_viewpoint_id = plan.candidates[*chosen].viewpoint_id;
  }
  plan.planning_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started).count();
  return plan;
}

}  // namespace nextview::planner
