#include "common/dds/topic_names.hpp"

#include <cctype>
#include <stdexcept>

namespace nextview::dds {

std::string ToDdsTopicName(std::string_view ros_topic) {
  const std::string original(ros_topic);
  if (!ros_topic.empty() && ros_topic.front() == '/') ros_topic.remove_prefix(1);
  if (ros_topic.empty()) throw std::invalid_argument("topic name '" + original + "' is empty");
  if (ros_topic.back() == '/') throw std::invalid_argument("topic name '" + original + "' ends with '/'");
  if (ros_topic.find("//") != std::string_view::npos)
    throw std::invalid_argument("topic name '" + original + "' contains '//'");
  for (const char c : ros_topic) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/';
    if (!ok) throw std::invalid_argument("topic name '" + original + "' contains '" + std::string(1, c) + "'");
  }
  if (std::isdigit(static_cast<unsigned char>(ros_topic.front())))
    throw std::invalid_argument("topic name '" + original + "' starts with a digit");
  return "rt/" + std::string(ros_topic);
}

std::string ToRosTopicName(std::string_view dds_topic) {
  std::string out(dds_topic);
  // Replace "rt" by nothing, keeping the '/': "rt/camera/pose" -> "/camera/pose".
  if (out.rfind("rt/", 0) == 0) out.erase(0, 2);
  return out;
}

std::string ToRosTypeName(std::string_view dds_type) {
  // pkg::msg::dds_::Name_  ->  pkg/msg/Name
  const auto dds = dds_type.find("::dds_::");
  if (dds == std::string_view::npos || dds_type.empty() || dds_type.back() != '_') return std::string(dds_type);
  std::string head(dds_type.substr(0, dds));
  std::string name(dds_type.substr(dds + 8, dds_type.size() - dds - 9));
  std::string out;
  for (std::size_t i = 0; i < head.size(); ++i) {
    if (head.compare(i, 2, "::") == 0) {
      out += '/';
      ++i;
    } else {
      out += head[i];
    }
  }
  return out + "/" + name;
}

}  // namespace nextview::dds
