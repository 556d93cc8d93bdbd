#pragma once
/// @file
/// A buffer of timed transforms between named frames, for looking up where a frame was at a
/// given time (a camera's pose at an image's stamp). ROS 1's tf2::BufferCore does the work
/// underneath; its types stay inside the implementation, so users see Eigen and std only.
///
/// Frames form a tree: each transform names a parent and a child, and a child has one parent
/// at a time. Stamps are nanoseconds since the epoch (convert::ToNanoseconds of a header
/// stamp), the same clock for every transform and query.

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

namespace nextview::transform {

/// Timed transforms between named frames, interpolated by stamp along frame chains.
///
/// The first buffer made routes tf2's console messages (console_bridge, process-wide) to the
/// "tf2" logger, at debug level for ignored data, instead of stderr.
///
/// Thread safety: every member may be called from any thread at once (tf2 locks internally).
/// A lookup with a tolerance makes several tf2 queries, so a concurrent Add() may let it see
/// newer data part way; each result is still one the buffer's data gives.
class TransformBuffer {
 public:
  /// Keeps dynamic transforms for `cache_s` seconds behind the newest stamp of each frame.
  /// @throws std::invalid_argument when cache_s is not a positive finite number.
  explicit TransformBuffer(double cache_s = 10.0);
  ~TransformBuffer();
  TransformBuffer(const TransformBuffer&) = delete;
  TransformBuffer& operator=(const TransformBuffer&) = delete;

  /// Adds X_parent_child (maps child-frame points into the parent frame) at stamp_ns; a static
  /// transform holds at every time and its stamp is not used. A frame that first came as
  /// dynamic stays dynamic (tf2 keeps one kind of history per frame). The rotation is
  /// re-orthonormalised before it is stored.
  /// @return false when tf2 ignored the transform as no new data: a dynamic one whose stamp
  ///         that frame already holds, or older than its newest stamp minus cache_s.
  /// @throws estimation::InvalidInput (kind kInvalidArgument or kNonFinite) with `field` in its
  ///         message, for an empty frame name, parent equal to child, a non-positive or
  ///         unrepresentable stamp of a dynamic transform (tf2 reads stamp 0 as "latest"), a
  ///         non-finite number, or a linear part that is not a rotation within 1e-3.
  bool Add(const std::string& parent, const std::string& child, std::int64_t stamp_ns,
           const Eigen::Isometry3d& X_parent_child, bool is_static, const std::string& field);

  /// X_target_source (maps source-frame points into the target frame) at stamp_ns,
  /// interpolated along the chain (translation linearly, rotation by slerp). A stamp outside
  /// the chain's data by at most tolerance_ns gets the transform at the nearest data's time.
  /// @return nullopt with *why set (when why is given) for an unknown frame, frames in
  ///         different trees, a stamp outside the data by more than tolerance_ns (tf2's
  ///         message, naming the frames and the times), or a stamp <= 0.
  /// @throws std::invalid_argument for a negative tolerance_ns.
  std::optional<Eigen::Isometry3d> Lookup(const std::string& target, const std::string& source, std::int64_t stamp_ns,
                                          std::int64_t tolerance_ns, std::string* why) const;

  /// X_target_source at the newest time the chain's data have in common; *stamp_ns gets that
  /// time (0 when the chain is static only). nullopt with *why as for Lookup.
  std::optional<Eigen::Isometry3d> LookupLatest(const std::string& target, const std::string& source, std::string* why,
                                                std::int64_t* stamp_ns = nullptr) const;

  /// Forgets the dynamic transforms. Static ones stay: /tf_static is latched, so they would
  /// not be sent again.
  void Clear();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nextview::transform
