#include "components/scene_model/marker_msgs.hpp"

#include <algorithm>
#include <cstdio>

#include "common/convert/marker_msgs.hpp"
#include "common/convert/msg_convert.hpp"
#include "common/sim/database.hpp"

namespace nextview::scene_model {
namespace {

using visualization_msgs::msg::Marker;
namespace marker = visualization_msgs::msg::Marker_Constants;

const std::vector<std::string>& ClassNames() {
  static const std::vector<std::string> names = sim::CatalogueClassNames();
  return names;
}

std::string ClassName(estimation::ClassId id) {
  return id >= 1 && id <= ClassNames().size() ? ClassNames()[id - 1] : "class " + std::to_string(id);
}

std_msgs::msg::ColorRGBA ToColour(const Rgb& rgb, double alpha) {
  std_msgs::msg::ColorRGBA c;
  c.r(static_cast<float>(rgb.r));
  c.g(static_cast<float>(rgb.g));
  c.b(static_cast<float>(rgb.b));
  c.a(static_cast<float>(alpha));
  return c;
}

/// A colour per instance (golden-ratio hues), so one object's components read as one.
std_msgs::msg::ColorRGBA InstanceColour(estimation::InstanceId id, double alpha) {
  return ToColour(GoldenRatioColour(id), alpha);
}

void SetEllipsoid(Marker& m, const Ellipsoid& e) {
  m.pose().position().x(e.center.x());
  m.pose().position().y(e.center.y());
  m.pose().position().z(e.center.z());
  m.pose().orientation().w(e.orientation.w());
  m.pose().orientation().x(e.orientation.x());
  m.pose().orientation().y(e.orientation.y());
  m.pose().orientation().z(e.orientation.z());
  m.scale().x(e.diameters_m.x());
  m.scale().y(e.diameters_m.y());
  m.scale().z(e.diameters_m.z());
}

void AddComponentMarkers(const std::vector<ComponentGlyph>& components, const std::string& frame_id,
                         const builtin_interfaces::msg::Time& stamp, visualization_msgs::msg::MarkerArray& array) {
  std::int32_t id = 0;
  for (const auto& g : components) {
    ++id;
    // Transparency by weight, never fully invisible.
    const double alpha = 0.15 + 0.75 * std::clamp(g.weight, 0.0, 1.0);
    auto translation = convert::MakeMarker(frame_id, stamp, "translation_97", id, marker::SPHERE);
    SetEllipsoid(translation, g.translation);
    translation.color(InstanceColour(g.instance_id, alpha));
    array.markers().push_back(translation);
    auto axis = convert::MakeMarker(frame_id, stamp, "rotation_axis", id, marker::ARROW);
    axis.points().push_back(convert::ToPointMsg(g.axis_start_m));
    axis.points().push_back(convert::ToPointMsg(g.axis_end_m));
    axis.scale().x(0.003);  // shaft diameter
    axis.scale().y(0.006);  // head diameter
    axis.scale().z(0.01);   // head length
    axis.color(InstanceColour(g.instance_id, alpha));
    array.markers().push_back(axis);
    auto rotation = convert::MakeMarker(frame_id, stamp, "rotation_97", id, marker::SPHERE);
    SetEllipsoid(rotation, g.rotation);
    rotation.color(InstanceColour(g.instance_id, 0.5 * alpha));
    array.markers().push_back(rotation);
  }
}

void AddLabelMarkers(const std::vector<ObjectLabel>& labels, const std::string& frame_id,
                     const builtin_interfaces::msg::Time& stamp, visualization_msgs::msg::MarkerArray& array) {
  for (const auto& label : labels) {
    auto text = convert::MakeMarker(frame_id, stamp, "label", static_cast<std::int32_t>(label.instance_id),
                                    marker::TEXT_VIEW_FACING);
    text.pose().position().x(label.position_m.x());
    text.pose().position().y(label.position_m.y());
    text.pose().position().z(label.position_m.z() + 0.08);
    text.scale().z(0.025);  // text height
    text.color(InstanceColour(label.instance_id, 1.0));
    char line[160];
    std::snprintf(line, sizeof line, "#%u %s %.2f", static_cast<unsigned>(label.instance_id),
                  ClassName(label.class_id).c_str(), label.probability);
    text.text(line);
    array.markers().push_back(text);
  }
}

std::int32_t MarkerType(ClassGeometry::Kind kind) {
  switch (kind) {
    case ClassGeometry::Kind::kBox:
      return marker::CUBE;
    case ClassGeometry::Kind::kCylinder:
      return marker::CYLINDER;
    case ClassGeometry::Kind::kRevolved:
      return marker::TRIANGLE_LIST;
  }
  return marker::CUBE;
}

void AddShapeMarkers(const std::vector<ShapeGlyph>& shapes, const std::string& frame_id,
                     const builtin_interfaces::msg::Time& stamp, visualization_msgs::msg::MarkerArray& array) {
  for (const auto& s : shapes) {
    auto m =
        convert::MakeMarker(frame_id, stamp, "shape", static_cast<std::int32_t>(s.instance_id), MarkerType(s.kind));
    m.pose() = convert::ToPoseMsg(s.X_world_object);
    m.scale().x(s.scale_m.x());
    m.scale().y(s.scale_m.y());
    m.scale().z(s.scale_m.z());
    m.color(ToColour(ClassColour(s.class_id), ShapeAlpha(s.probability)));
    m.points().reserve(s.triangles_object_m.size());
    for (const auto& p : s.triangles_object_m) m.points().push_back(convert::ToPointMsg(p));
    array.markers().push_back(std::move(m));
  }
}

Marker CubeList(const std::string& frame_id, const builtin_interfaces::msg::Time& stamp, const char* ns,
                std::int32_t id, double voxel_m, const std::vector<Eigen::Vector3d>& centres,
                const std_msgs::msg::ColorRGBA& colour) {
  auto m = convert::MakeMarker(frame_id, stamp, ns, id, marker::CUBE_LIST);
  m.scale().x(voxel_m);
  m.scale().y(voxel_m);
  m.scale().z(voxel_m);
  m.color(colour);
  m.points().reserve(centres.size());
  for (const auto& p : centres) m.points().push_back(convert::ToPointMsg(p));
  return m;
}

}  // namespace

visualization_msgs::msg::MarkerArray MakeMarkerArray(const estimation::Scene& scene,
                                                     const ClassGeometryLookup& geometry, const std::string& frame_id,
                                                     const builtin_interfaces::msg::Time& stamp) {
  visualization_msgs::msg::MarkerArray array;
  array.markers().push_back(convert::DeleteAllMarkers(frame_id, stamp));
  const SceneGlyphs glyphs = MakeGlyphs(scene);
  AddComponentMarkers(glyphs.components, frame_id, stamp, array);
  AddLabelMarkers(glyphs.labels, frame_id, stamp, array);
  AddShapeMarkers(MakeShapeGlyphs(scene, geometry), frame_id, stamp, array);
  return array;
}

tf2_msgs::msg::TFMessage MakeObjectTf(const estimation::Scene& scene, const std::string& frame_id,
                                      const builtin_interfaces::msg::Time& stamp) {
  tf2_msgs::msg::TFMessage message;
  for (const auto& frame : MakeObjectFrames(scene))
    message.transforms().push_back(
        convert::ToTransformStampedMsg(frame.X_world_object, frame_id, ObjectFrameName(frame.instance_id), stamp));
  return message;
}

visualization_msgs::msg::MarkerArray MakeOctomapMarkerArray(const VoxelMarkers& voxels, const std::string& frame_id,
                                                            const builtin_interfaces::msg::Time& stamp) {
  visualization_msgs::msg::MarkerArray array;
  array.markers().push_back(convert::DeleteAllMarkers(frame_id, stamp));
  array.markers().push_back(CubeList(frame_id, stamp, "occupied", 0, voxels.voxel_m, voxels.occupied_centres_world_m,
                                     ToColour({0.25, 0.45, 0.9}, 0.9)));
  array.markers().push_back(CubeList(frame_id, stamp, "unknown", 1, voxels.voxel_m, voxels.unknown_centres_world_m,
                                     ToColour({0.6, 0.6, 0.6}, 0.15)));
  return array;
}

}  // namespace nextview::scene_model
