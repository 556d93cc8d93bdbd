#include "common/convert/marker_msgs.hpp"

namespace nextview::convert {

visualization_msgs::msg::Marker MakeMarker(const std::string& frame_id, const builtin_interfaces::msg::Time& stamp,
                                           const char* ns, std::int32_t id, std::int32_t type) {
  visualization_msgs::msg::Marker m;
  m.header().frame_id(frame_id);
  m.header().stamp(stamp);
  m.ns(ns);
  m.id(id);
  m.type(type);
  m.action(visualization_msgs::msg::Marker_Constants::ADD);
  m.pose().orientation().w(1.0);
  return m;
}

geometry_msgs::msg::Point ToPointMsg(const Eigen::Vector3d& p) {
  geometry_msgs::msg::Point point;
  point.x(p.x());
  point.y(p.y());
  point.z(p.z());
  return point;
}

visualization_msgs::msg::Marker DeleteAllMarkers(const std::string& frame_id,
                                                 const builtin_interfaces::msg::Time& stamp) {
  auto clear = MakeMarker(frame_id, stamp, "", 0, visualization_msgs::msg::Marker_Constants::SPHERE);
  clear.action(visualization_msgs::msg::Marker_Constants::DELETEALL);
  return clear;
}

}  // namespace nextview::convert
