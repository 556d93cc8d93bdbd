#include "components/planner/unknown_space.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include "components/planner/poses.hpp"

namespace nextview::planner {

namespace {

/// The near plane of a view's frustum (m along its optical axis): nothing closer to the lens
/// is in its sight.
constexpr double kSightNearPlaneM = 0.05;
/// A sight line whose direction along an axis is under this (m) runs parallel to that axis's
/// sides of the workspace box.
constexpr double kParallelToSideM = 1e-12;

/// The samples of the exploration grid: cell centres from the workspace box's min + g/2
/// below its max, x outermost, z innermost (TakenView::saw_through's order).
struct ExplorationGrid {
  int nx{0}, ny{0}, nz{0};
  std::vector<Eigen::Vector3d> samples;
};

ExplorationGrid MakeExplorationGrid(const PlannerConfig& c) {
  const double g = c.exploration_grid_m;
  // Summed up as before, so the samples stay bit for bit where earlier figures had them.
  const auto centres = [g](double from, double below) {
    std::vector<double> out;
    for (double v = from + g / 2; v < below; v += g) out.push_back(v);
    return out;
  };
  const Eigen::Vector3d& lo = c.workspace_min_world_m;
  const Eigen::Vector3d& hi = c.workspace_max_world_m;
  const auto xs = centres(lo.x(), hi.x());
  const auto ys = centres(lo.y(), hi.y());
  const auto zs = centres(lo.z(), hi.z());
  ExplorationGrid grid;
  grid.nx = static_cast<int>(xs.size());
  grid.ny = static_cast<int>(ys.size());
  grid.nz = static_cast<int>(zs.size());
  grid.samples.reserve(xs.size() * ys.size() * zs.size());
  for (double x : xs)
    for (double y : ys)
      for (double z : zs) grid.samples.emplace_back(x, y, z);
  return grid;
}

/// Whether nothing straight below p down to the table top (at table_z_m) was seen free,
/// tested every `step` (true when step is 0).
bool NothingFreeBelow(const Eigen::Vector3d& p, double step, double table_z_m, const OccupancyMap& occupancy) {
  if (step <= 0.0) return true;
  for (double z = p.z() - step; z > table_z_m; z -= step)
    if (occupancy.Free({p.x(), p.y(), z})) return false;
  return true;
}

/// Per exploration grid cell: 1 where it holds unexplained occupied space, and how many do.
struct UnexplainedMask {
  std::vector<std::uint8_t> mask;
  std::size_t cells{0};
};

/// Per exploration grid cell: 1 where it holds at least unexplained_min_cells occupied map
/// cells that no component of any object explains (outside every component's bounding
/// sphere by more than unexplained_margin_m), that stand on something (NothingFreeBelow) and
/// that are neither the table's top nor at its edges. All 0 when
/// exploration_unexplained_weight is 0.
UnexplainedMask UnexplainedCells(const PlannerConfig& c, const Belief& belief, const OccupancyMap& occupancy,
                                 const ExplorationGrid& grid) {
  const int nx = grid.nx, ny = grid.ny, nz = grid.nz;
  UnexplainedMask out{std::vector<std::uint8_t>(static_cast<std::size_t>(nx) * ny * nz, 0), 0};
  std::vector<std::uint8_t>& counts = out.mask;
  if (c.exploration_unexplained_weight <= 0.0) return out;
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
  const Eigen::Vector3d& box_lo = c.workspace_min_world_m;
  const Eigen::Vector3d& box_hi = c.workspace_max_world_m;
  const Eigen::Vector3d lo(box_lo.x() + edge, box_lo.y() + edge, box_lo.z() + c.unexplained_min_height_m);
  const Eigen::Vector3d hi(box_hi.x() - edge, box_hi.y() - edge, box_hi.z());
  if ((hi - lo).minCoeff() <= 0.0) return out;
  for (const Eigen::Vector3d& p : occupancy.OccupiedCells(lo, hi)) {
    if (!p.allFinite() || (p.array() < lo.array()).any() || (p.array() > hi.array()).any()) continue;
    if (!NothingFreeBelow(p, c.unexplained_support_step_m, box_lo.z(), occupancy)) continue;
    const bool own = std::any_of(explained.begin(), explained.end(),
                                 [&](const Sphere& s) { return (p - s.centre).squaredNorm() < s.radius * s.radius; });
    if (own) continue;
    const long i = std::lround(std::floor((p.x() - box_lo.x()) / g));
    const long j = std::lround(std::floor((p.y() - box_lo.y()) / g));
    const long k = std::lround(std::floor((p.z() - box_lo.z()) / g));
    if (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny || k >= nz) continue;
    auto& count = counts[(static_cast<std::size_t>(i) * ny + static_cast<std::size_t>(j)) * nz + k];
    if (count < std::numeric_limits<std::uint8_t>::max()) ++count;
  }
  for (auto& count : counts) {
    count = count >= c.unexplained_min_cells ? 1 : 0;
    out.cells += count;
  }
  return out;
}

/// A grid sample that a view may reveal something at: unknown space that can hide an object,
/// or unexplained occupied space.
struct OpenSample {
  std::size_t grid_index;
  bool unknown;
};
struct GridSamples {
  std::vector<OpenSample> open;  ///< ascending grid index
  std::size_t unknown_samples{0};
};

GridSamples ClassifySamples(const PlannerConfig& c, const ExplorationGrid& grid,
                            const std::vector<std::uint8_t>& unexplained, const OccupancyMap& occupancy) {
  GridSamples out;
  for (std::size_t k = 0; k < grid.samples.size(); ++k) {
    const Eigen::Vector3d& p = grid.samples[k];
    const bool unknown = occupancy.Unknown(p);
    if (!unknown && !unexplained[k]) continue;
    if (unknown) ++out.unknown_samples;
    // With free space below it, no undiscovered object can stand there.
    if (unknown && !unexplained[k] &&
        !NothingFreeBelow(p, c.exploration_support_step_m, c.workspace_min_world_m.z(), occupancy))
      continue;
    out.open.push_back({k, unknown});
  }
  return out;
}

/// The views taken that this grid's marks are for, and which of them is the view just taken
/// (added when it is new).
struct TakenViews {
  std::vector<TakenView> views;
  std::optional<std::size_t> here;
};

TakenViews TakenViewsForPlan(const PlanInput& input, std::size_t samples) {
  TakenViews out;
  // Marks from a grid of another shape (the configuration changed) say nothing here.
  for (const auto& view : input.views_taken)
    if (view.saw_through.size() == samples && IsFinite(view.X_world_camera)) out.views.push_back(view);
  if (input.view_taken_here && IsFinite(input.X_world_camera)) {
    for (std::size_t v = 0; v < out.views.size(); ++v)
      if (SamePose(out.views[v].X_world_camera, input.X_world_camera)) out.here = v;
    if (!out.here) {
      out.views.push_back({input.X_world_camera, std::vector<std::uint8_t>(samples, 0)});
      out.here = out.views.size() - 1;
    }
  }
  return out;
}

/// Marks in `here` (the view just taken, from input.X_world_camera) the open samples it had on
/// an open sight line (kSawThrough) and those in its frustum behind occupied space
/// (kHiddenFromIt).
void MarkWhatTheViewSaw(const SightModel& sight, const ExplorationGrid& grid, const GridSamples& samples,
                        const PlanInput& input, TakenView& here) {
  const Eigen::Isometry3d X_camera_world = input.X_world_camera.inverse();
  const Eigen::Vector3d eye = input.X_world_camera.translation();
  for (const OpenSample& s : samples.open) {
    // Every sample on an open sight line counts here, however deep behind unknown space:
    // had stereo found a surface behind it, the ray to that surface would have carved it.
    // Space hidden from this view behind occupied space is not revealed by it again either:
    // were the occupied cells stereo's junk that another view carves, this view would see
    // the same junk again (without the mark it bounced between two views that unblocked
    // each other's sight lines). It says nothing to other views about the space.
    if (here.saw_through[s.grid_index] == TakenView::kSawThrough) continue;
    const Sight in = sight.Of(X_camera_world, eye, grid.samples[s.grid_index], input.occupancy, /*with_front=*/false);
    if (in.open)
      here.saw_through[s.grid_index] = TakenView::kSawThrough;
    else if (in.in_view)
      here.saw_through[s.grid_index] = TakenView::kHiddenFromIt;
  }
}

/// The open samples with the share each is still expected to be revealed with: unknown space
/// and unexplained occupied space (that many cells), at exploration_unrevealed_factor per
/// view taken that saw through it.
std::vector<RevealableSample> Revealable(const PlannerConfig& c, const ExplorationGrid& grid,
                                         const GridSamples& samples, const std::vector<std::uint8_t>& unexplained,
                                         const std::vector<TakenView>& taken_views) {
  std::vector<RevealableSample> revealable;
  for (const OpenSample& s : samples.open) {
    const std::size_t k = s.grid_index;
    int views = 0;
    for (const auto& view : taken_views) views += view.saw_through[k] == TakenView::kSawThrough;
    const double cell = unexplained[k] ? std::max(s.unknown ? 1.0 : 0.0, c.exploration_unexplained_weight) : 1.0;
    const double weight = cell * std::pow(c.exploration_unrevealed_factor, views);
    if (weight > 0.0) revealable.push_back({grid.samples[k], weight, k, unexplained[k] != 0});
  }
  return revealable;
}

/// Distance along eye -> p at which the segment enters the workspace box (0 when the eye
/// is inside; slab method).
double EnterWorkspace(const PlannerConfig& c, const Eigen::Vector3d& eye, const Eigen::Vector3d& p) {
  const Eigen::Vector3d& lo = c.workspace_min_world_m;
  const Eigen::Vector3d& hi = c.workspace_max_world_m;
  const Eigen::Vector3d d = p - eye;
  const double length = d.norm();
  double t_enter = 0.0;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < kParallelToSideM) continue;
    const double t0 = (lo[k] - eye[k]) / d[k], t1 = (hi[k] - eye[k]) / d[k];
    t_enter = std::max(t_enter, std::min(t0, t1));
  }
  return std::clamp(t_enter, 0.0, 1.0) * length;
}

/// SightModel::Of for one camera at `eye` that has p at q (its optical frame).
Sight MonoSightOf(const SightModel& sight, const Eigen::Vector3d& q, const Eigen::Vector3d& eye,
                  const Eigen::Vector3d& p, const OccupancyMap* occupancy, bool with_front) {
  const PlannerConfig& config = sight.config;
  const sim::CameraIntrinsics& intrinsics = sight.intrinsics;
  if (q.z() <= kSightNearPlaneM || q.norm() > config.max_range_m) return {};
  const Eigen::Vector2d uv = intrinsics.Project(q);
  if (uv.x() < 0 || uv.y() < 0 || uv.x() > intrinsics.width - 1 || uv.y() > intrinsics.height - 1) return {};
  // Stop one grid cell short, so that the sample's own cell does not block its view.
  const double margin = config.exploration_grid_m;
  const double length = (p - eye).norm();
  if (!occupancy || length <= margin) return {true, true, true};
  const Eigen::Vector3d short_of_p = eye + (p - eye) * ((length - margin) / length);
  const double reveal_depth = config.exploration_reveal_depth_m;
  if (!with_front || reveal_depth <= 0.0) {
    const bool open = !occupancy->SegmentOccupied(eye, short_of_p);
    return {true, open, open && with_front};
  }
  // From where the sight line enters the workspace (space outside it, around the cameras,
  // is taken as free even where no view has covered it yet).
  const double enter = EnterWorkspace(config, eye, p);
  if (enter >= length - margin) return {true, true, true};
  const Eigen::Vector3d from = eye + (p - eye) * (enter / length);
  const auto line = occupancy->FirstNonFree(from, short_of_p);
  if (line.occupied) return {true, false, false};
  return {true, true, (length - margin - enter) - line.free_m <= reveal_depth};  // not deep behind unknown space
}

}  // namespace

bool ExplorationOn(const PlannerConfig& config, const OccupancyMap* occupancy) {
  return occupancy != nullptr && (config.exploration_weight > 0.0 || config.explore_until_m3 > 0.0);
}

Sight SightModel::Of(const Eigen::Isometry3d& X_camera_world, const Eigen::Vector3d& p_world_eye,
                     const Eigen::Vector3d& p_world, const OccupancyMap* occupancy, bool with_front) const {
  const Eigen::Vector3d q = X_camera_world * p_world;
  const Sight left = MonoSightOf(*this, q, p_world_eye, p_world, occupancy, with_front);
  if (!config.exploration_stereo_sight || !left.in_view) return left;
  const Eigen::Vector3d baseline(config.camera.baseline_m, 0.0, 0.0);
  const Eigen::Vector3d right_eye = p_world_eye + X_camera_world.linear().transpose() * baseline;
  const Sight right = MonoSightOf(*this, q - baseline, right_eye, p_world, occupancy, /*with_front=*/false);
  return {right.in_view, left.open && right.open, left.front && right.open};
}

UnknownSpace PrepareUnknownSpace(const SightModel& sight, const Belief& belief, const PlanInput& input) {
  UnknownSpace space;
  const PlannerConfig& c = sight.config;
  if (!ExplorationOn(c, input.occupancy)) return space;
  const double g = c.exploration_grid_m;
  space.cell_m3 = g * g * g;
  const ExplorationGrid grid = MakeExplorationGrid(c);
  const UnexplainedMask unexplained = UnexplainedCells(c, belief, *input.occupancy, grid);
  space.unexplained_cells = unexplained.cells;
  const GridSamples samples = ClassifySamples(c, grid, unexplained.mask, *input.occupancy);
  space.unknown_samples = samples.unknown_samples;
  // Unknown space that a view had on an open sight line and did not reveal is where stereo
  // found no surface to carve up to (texture-poor, or in the right camera's shadow). The
  // same view again would not reveal it, and each such view makes it less likely that
  // another one does (exploration_unrevealed_factor): so space no view can reveal stops
  // earning reward and holding up the termination. Remembered, because a surface found
  // later can block the sight line afterwards. Unexplained occupied space likewise: a view
  // that had it in sight and still recognised nothing there says the next one may not.
  TakenViews taken = TakenViewsForPlan(input, grid.samples.size());
  if (taken.here) MarkWhatTheViewSaw(sight, grid, samples, input, taken.views[*taken.here]);
  space.revealable = Revealable(c, grid, samples, unexplained.mask, taken.views);
  space.taken_views = std::move(taken.views);
  return space;
}

double UnknownVolumeInView(const SightModel& sight, const UnknownSpace& space, const Eigen::Isometry3d& X_world_camera,
                           const OccupancyMap* occupancy, TourSight* in_sight) {
  const Eigen::Isometry3d X_camera_world = X_world_camera.inverse();
  const Eigen::Vector3d eye = X_world_camera.translation();
  const TakenView* before = nullptr;  // this very view, taken already
  for (const auto& view : space.taken_views)
    if (SamePose(view.X_world_camera, X_world_camera)) before = &view;
  double seen = 0.0;
  for (std::size_t k = 0; k < space.revealable.size(); ++k) {
    const auto& s = space.revealable[k];
    if (before && before->saw_through[s.grid_index]) continue;
    const Sight in = sight.Of(X_camera_world, eye, s.p_world, occupancy, /*with_front=*/true);
    if (in.front) seen += s.weight;
    if (in_sight && in.front) in_sight->front.push_back(static_cast<std::uint32_t>(k));
    if (in_sight && in.open) in_sight->open.push_back(static_cast<std::uint32_t>(k));
  }
  return seen * space.cell_m3;
}

}  // namespace nextview::planner
