#pragma once
/// @file
/// Component configuration: a plain struct with documented defaults that lists its fields
/// once, in a `Visit` member, and optionally checks cross-field rules in `Validate`:
///
///     struct EchoConfig {
///       int queue_depth{10};
///       template <class V> void Visit(V& v) {
///         v("queue_depth", queue_depth, "samples kept per topic", Range<int>{1, 1000});
///       }
///     };
///
/// That one list serves loading from YAML (with range checks and unknown-key errors),
/// `--set section.key=value` overrides, dumping the effective config and `--help` text.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace nextview::config {

/// Bad configuration: names the field (dotted path) and what is allowed.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string field, const std::string& message)
      : std::runtime_error(field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// Inclusive bounds of a numeric option.
template <class T>
struct Range {
  T min;
  T max;
};

/// Allowed values of a string option.
struct OneOf {
  std::vector<std::string> values;
};

namespace detail {
template <class T>
std::string ToText(const T& value) {
  std::ostringstream out;
  if constexpr (std::is_same_v<T, bool>) {
    out << (value ? "true" : "false");
  } else if constexpr (std::is_same_v<T, std::string>) {
    out << '"' << value << '"';
  } else if constexpr (std::is_same_v<T, std::vector<std::string>>) {
    out << '[';
    for (std::size_t i = 0; i < value.size(); ++i) out << (i ? ", " : "") << value[i];
    out << ']';
  } else {
    out << value;
  }
  return out.str();
}
template <class T>
constexpr const char* KindName() {
  if constexpr (std::is_same_v<T, bool>)
    return "a boolean (true/false)";
  else if constexpr (std::is_integral_v<T>)
    return "an integer";
  else if constexpr (std::is_floating_point_v<T>)
    return "a number";
  else if constexpr (std::is_same_v<T, std::string>)
    return "a string";
  else
    return "a list";
}
template <class T, class R>
void CheckRange(const std::string& path, const T& value, const Range<R>& range) {
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) throw ConfigError(path, ToText(value) + " is not a finite number");
  }
  if (value < static_cast<T>(range.min) || value > static_cast<T>(range.max)) {
    throw ConfigError(
        path, ToText(value) + " is outside the allowed range [" + ToText(range.min) + ", " + ToText(range.max) + "]");
  }
}
inline void CheckOneOf(const std::string& path, const std::string& value, const OneOf& choices) {
  for (const auto& allowed : choices.values)
    if (value == allowed) return;
  throw ConfigError(path, ToText(value) + " is not one of " + ToText(choices.values));
}
}  // namespace detail

/// Reads a config struct's fields from a YAML map; rejects unknown keys and bad values.
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string path) : node_(node), path_(std::move(path)) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) throw ConfigError(path_, "expected a map of options");
  }

  template <class T, class... Check>
  void operator()(const char* name, T& value, const char* /*doc*/, const Check&... check) {
    seen_.insert(name);
    const std::string path = path_ + "." + name;
    if (node_ && node_.IsMap() && node_[name]) {
      try {
        value = node_[name].template as<T>();
      } catch (const YAML::Exception&) {
        throw ConfigError(path,
                          "expected " + std::string(detail::KindName<T>()) + ", got '" + YAML::Dump(node_[name]) + "'");
      }
    }
    (ApplyCheck(path, value, check), ...);
  }

  /// Throws for any key in the map that no field claimed, listing the known ones.
  void RejectUnknownKeys() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& entry : node_) {
      const auto key = entry.first.as<std::string>();
      if (!seen_.count(key)) {
        std::string known;
        for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
        throw ConfigError(path_ + "." + key, "unknown option (known: " + known + ")");
      }
    }
  }

 private:
  template <class T, class R>
  static void ApplyCheck(const std::string& path, const T& value, const Range<R>& range) {
    detail::CheckRange(path, value, range);
  }
  static void ApplyCheck(const std::string& path, const std::string& value, const OneOf& one_of) {
    detail::CheckOneOf(path, value, one_of);
  }

  YAML::Node node_;
  std::string path_;
  std::set<std::string> seen_;
};

/// Writes a config struct's fields as a YAML map (the effective configuration).
class YamlWriter {
 public:
  template <class T, class... Check>
  void operator()(const char* name, T& value, const char* /*doc*/, const Check&...) {
    node[name] = value;
  }
  YAML::Node node{YAML::NodeType::Map};
};

/// Lists a config struct's options: path, default, allowed values and documentation.
class Describer {
 public:
  explicit Describer(std::string path) : path_(std::move(path)) {}
  template <class T, class... Check>
  void operator()(const char* name, T& value, const char* doc, const Check&... check) {
    out_ << "  " << path_ << "." << name << " = " << detail::ToText(value);
    (Describe(check), ...);
    out_ << "\n      " << doc << "\n";
  }
  std::string str() const { return out_.str(); }

 private:
  template <class R>
  void Describe(const Range<R>& range) {
    out_ << "  [" << detail::ToText(range.min) << ", " << detail::ToText(range.max) << "]";
  }
  void Describe(const OneOf& one_of) { out_ << "  one of " << detail::ToText(one_of.values); }
  std::string path_;
  std::ostringstream out_;
};

/// Visits a nested config struct's fields with `prefix` before each name, so one struct (say
/// sim::StereoCameraConfig) serves whole inside another: `Prefixed<V> cam{v, "camera_"};
/// camera.Visit(cam);`.
template <class V>
struct Prefixed {
  V& v;
  const char* prefix;
  template <class T, class... Check>
  void operator()(const char* name, T& value, const char* doc, const Check&... check) {
    const std::string full = std::string(prefix) + name;
    v(full.c_str(), value, doc, check...);
  }
};

template <class C, class = void>
struct HasValidate : std::false_type {};
template <class C>
struct HasValidate<C, std::void_t<decltype(std::declval<const C&>().Validate())>> : std::true_type {};

/// Loads `C` from the map at `root[section]` (absent: all defaults), range-checked, unknown
/// keys rejected, then `C::Validate()` if it has one.
/// @throws ConfigError naming the field.
template <class C>
C Load(const YAML::Node& root, const std::string& section) {
  C config;
  const YAML::Node node = (root && root.IsMap()) ? root[section] : YAML::Node();
  YamlReader reader(node, section);
  config.Visit(reader);
  reader.RejectUnknownKeys();
  if constexpr (HasValidate<C>::value) config.Validate();
  return config;
}

/// The effective values of `config` as YAML.
template <class C>
YAML::Node Dump(C config) {
  YamlWriter writer;
  config.Visit(writer);
  return writer.node;
}

/// Help text for every option of `C` under `section`, with defaults.
template <class C>
std::string Describe(const std::string& section) {
  C config;
  Describer describer(section);
  config.Visit(describer);
  return describer.str();
}

/// Reads a YAML config file. @throws ConfigError when it is missing or malformed.
YAML::Node LoadFile(const std::string& path);

/// Applies `section.key=value` (value parsed as YAML) to `root`, creating maps on the way.
/// @throws ConfigError when the text has no '=' or no dotted key.
void ApplyOverride(YAML::Node& root, const std::string& assignment);

}  // namespace nextview::config
