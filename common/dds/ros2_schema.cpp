#include "common/dds/ros2_schema.hpp"

#include "nextview_idl/msg_definitions.hpp"

#include <set>
#include <sstream>
#include <vector>

namespace nextview::dds {
namespace {

const std::set<std::string>& Primitives() {
  static const std::set<std::string> primitives = {"bool",   "byte",  "char",   "float32", "float64",
                                                   "int8",   "uint8", "int16",  "uint16",  "int32",
                                                   "uint32", "int64", "uint64", "string",  "wstring"};
  return primitives;
}

/// The complex types the fields of `text` (a .msg of package `package`) refer to, in order.
std::vector<std::string> Dependencies(const std::string& text, const std::string& package) {
  std::vector<std::string> out;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::string type, name;
    if (!(words >> type >> name) || name.find('=') != std::string::npos) continue;  // blank or constant
    type = type.substr(0, type.find('['));
    type = type.substr(0, type.find("<="));  // bounded strings: string<=10
    if (Primitives().count(type)) continue;
    const auto slash = type.find('/');
    out.push_back(slash == std::string::npos ? package + "/msg/" + type
                                             : type.substr(0, slash) + "/msg/" + type.substr(slash + 1));
  }
  return out;
}

void Collect(const std::string& type, std::vector<std::string>& order, std::set<std::string>& seen) {
  const auto& definitions = idl::MessageDefinitions();
  const auto it = definitions.find(type);
  if (it == definitions.end()) return;
  for (const auto& dependency : Dependencies(it->second, type.substr(0, type.find('/')))) {
    if (seen.insert(dependency).second) {
      order.push_back(dependency);
      Collect(dependency, order, seen);
    }
  }
}

}  // namespace

std::optional<std::string> Ros2MessageDefinition(const std::string& ros_type) {
  const auto& definitions = idl::MessageDefinitions();
  const auto root = definitions.find(ros_type);
  if (root == definitions.end()) return std::nullopt;
  std::vector<std::string> order;
  std::set<std::string> seen{ros_type};
  Collect(ros_type, order, seen);
  std::string text = root->second;
  for (const auto& dependency : order) {
    const auto it = definitions.find(dependency);
    if (it == definitions.end()) continue;
    // "MSG: pkg/Name", the form the fields refer to (std_msgs/Header), as ROS 2 tools read it.
    const std::string short_name =
        dependency.substr(0, dependency.find('/')) + dependency.substr(dependency.rfind('/'));
    text += "\n" + std::string(80, '=') + "\nMSG: " + short_name + "\n" + it->second;
  }
  return text;
}

std::string DdsTypeName(const std::string& ros_type) {
  // pkg/msg/Name -> pkg::msg::dds_::Name_
  const auto last = ros_type.rfind('/');
  std::string head = ros_type.substr(0, last);
  std::string out;
  for (const char c : head) out += (c == '/') ? std::string("::") : std::string(1, c);
  return out + "::dds_::" + ros_type.substr(last + 1) + "_";
}

}  // namespace nextview::dds
