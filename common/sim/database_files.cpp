#include "common/sim/database_files.hpp"

#include <yaml-cpp/yaml.h>

#include <bit>
#include <cstring>
#include <fstream>

#include "common/sim/hash.hpp"

namespace nextview::sim::files {
namespace {

static_assert(std::endian::native == std::endian::little, "the features file format is little-endian");

constexpr int kFormatVersion = 1;
constexpr char kFeaturesMagic[8] = {'N', 'V', 'F', 'E', 'A', 'T', '0', '1'};
constexpr std::size_t kFeatureRecordBytes = 180;

const char* KindName(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kCylinder:
      return "cylinder";
    case ShapeKind::kBottle:
      return "bottle";
  }
  return "?";
}

std::string SymmetryName(const estimation::Symmetry& s) {
  switch (s.kind) {
    case estimation::Symmetry::Kind::kNone:
      return "none";
    case estimation::Symmetry::Kind::kContinuousZ:
      return "continuous_z";
    case estimation::Symmetry::Kind::kDiscreteZ:
      return "discrete_z:" + std::to_string(s.order);
  }
  return "?";
}

class ManifestReader {
 public:
  explicit ManifestReader(std::filesystem::path path) : path_(std::move(path)) {}
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& message) const {
    throw DatabaseError(path_.string() + ":" + std::to_string(node.Mark().line + 1) + ": " + message);
  }
  template <class T>
  T Get(const YAML::Node& map, const char* key) const {
    const YAML::Node value = map[key];
    if (!value) Fail(map, std::string("missing '") + key + "'");
    try {
      return value.as<T>();
    } catch (const YAML::Exception&) {
      Fail(value, std::string("bad value for '") + key + "'");
    }
  }
  std::uint64_t Hex(const YAML::Node& map, const char* key) const {
    const std::string text = Get<std::string>(map, key);
    try {
      std::size_t used = 0;
      const std::uint64_t v = std::stoull(text, &used, 16);
      if (used == text.size()) return v;
    } catch (const std::exception&) {
    }
    Fail(map[key], std::string("'") + key + "' is not a hex hash");
  }

  Manifest Read() const {
    YAML::Node root;
    try {
      root = YAML::LoadFile(path_.string());
    } catch (const YAML::BadFile&) {
      throw DatabaseError(path_.string() + ": cannot be read (no database here?)");
    } catch (const YAML::Exception& e) {
      throw DatabaseError(path_.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
    }
    if (!root.IsMap() || Get<std::string>(root, "format") != "nextview-object-database")
      Fail(root, "not a nextview object database");
    if (Get<int>(root, "version") != kFormatVersion) Fail(root["version"], "unsupported format version");
    Manifest m;
    m.seed = Get<std::uint64_t>(root, "seed");
    m.build_key = Hex(root, "build_key");
    m.content_hash = Hex(root, "content_hash");
    const double px_per_m = Get<double>(root, "px_per_m");
    const YAML::Node classes = root["classes"];
    if (!classes || !classes.IsSequence()) Fail(root, "missing 'classes' list");
    for (const YAML::Node& n : classes) {
      ObjectClass c;
      c.id = Get<ClassId>(n, "id");
      c.name = Get<std::string>(n, "name");
      c.family = Get<std::string>(n, "family");
      c.colour = Get<std::string>(n, "colour");
      c.px_per_m = px_per_m;
      const std::string shape = Get<std::string>(n, "shape");
      const std::string symmetry_text = Get<std::string>(n, "symmetry");
      estimation::Symmetry symmetry;
      if (symmetry_text == "continuous_z")
        symmetry = estimation::Symmetry::ContinuousZ();
      else if (symmetry_text.rfind("discrete_z:", 0) == 0)
        symmetry = estimation::Symmetry::DiscreteZ(std::stoi(symmetry_text.substr(11)));
      else if (symmetry_text != "none")
        Fail(n["symmetry"], "unknown symmetry '" + symmetry_text + "'");
      if (shape == "box") {
        const auto s = Get<std::vector<double>>(n, "size_m");
        if (s.size() != 3 || *std::min_element(s.begin(), s.end()) <= 0)
          Fail(n["size_m"], "size_m needs 3 positive sizes");
        c.kind = ShapeKind::kBox;
        c.shape = estimation::ObjectShape::Box(Eigen::Vector3d(s[0], s[1], s[2]) / 2, symmetry);
      } else if (shape == "cylinder" || shape == "bottle") {
        c.kind = shape == "cylinder" ? ShapeKind::kCylinder : ShapeKind::kBottle;
        const auto profile = Get<std::vector<std::vector<double>>>(n, "profile_m");
        double r_max = 0;
        for (const auto& p : profile) {
          if (p.size() != 2 || p[0] < 0) Fail(n["profile_m"], "profile_m needs [radius, z] pairs");
          c.profile_m.emplace_back(p[0], p[1]);
          r_max = std::max(r_max, p[0]);
        }
        if (c.profile_m.size() < 2 || r_max <= 0) Fail(n["profile_m"], "profile_m needs at least 2 points");
        c.shape = estimation::ObjectShape::Cylinder(r_max, c.profile_m.back().y() - c.profile_m.front().y(), symmetry);
      } else {
        Fail(n["shape"], "unknown shape '" + shape + "' (box, cylinder, bottle)");
      }
      c.texture_file = Get<std::string>(n, "texture");
      const auto size = Get<std::vector<int>>(n, "texture_size_px");
      if (size.size() != 2) Fail(n["texture_size_px"], "texture_size_px needs [width, height]");
      c.texture_width_px = size[0];
      c.texture_height_px = size[1];
      for (const YAML::Node& f : n["faces"]) {
        const auto r = Get<std::vector<int>>(f, "rect_px");
        if (r.size() != 4) Fail(f, "rect_px needs [x, y, width, height]");
        c.faces.push_back({Get<std::string>(f, "name"), r[0], r[1], r[2], r[3]});
      }
      c.features_file = Get<std::string>(n, "features");
      m.files.push_back({Hex(n, "texture_hash"), Hex(n, "features_hash")});
      m.classes.push_back(std::move(c));
    }
    return m;
  }

 private:
  std::filesystem::path path_;
};

}  // namespace

// ---- features file ---------------------------------------------------------------------

void WriteFeatures(const std::filesystem::path& path, const std::vector<Feature>& features) {
  std::vector<char> bytes(16 + features.size() * kFeatureRecordBytes, 0);
  std::memcpy(bytes.data(), kFeaturesMagic, 8);
  const auto count = static_cast<std::uint32_t>(features.size());
  const std::uint32_t descriptor_size = 128;
  std::memcpy(bytes.data() + 8, &count, 4);
  std::memcpy(bytes.data() + 12, &descriptor_size, 4);
  char* out = bytes.data() + 16;
  for (const Feature& f : features) {
    const float floats[13] = {f.u_px,
                              f.v_px,
                              f.p_object_m.x(),
                              f.p_object_m.y(),
                              f.p_object_m.z(),
                              f.n_object.x(),
                              f.n_object.y(),
                              f.n_object.z(),
                              f.size_px,
                              f.angle_deg,
                              f.response,
                              0,
                              0};
    std::memcpy(out, &f.face, 2);  // then 2 reserved bytes
    std::memcpy(out + 4, floats, 11 * 4);
    std::memcpy(out + 48, &f.octave, 4);
    std::memcpy(out + 52, f.descriptor.data(), 128);
    out += kFeatureRecordBytes;
  }
  std::ofstream file(path, std::ios::binary);
  file.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!file) throw DatabaseError(path.string() + ": cannot write");
}

std::vector<Feature> ReadFeatures(const std::filesystem::path& path, std::size_t face_count) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw DatabaseError(path.string() + ": cannot read");
  std::vector<char> bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  std::uint32_t count = 0, descriptor_size = 0;
  if (bytes.size() < 16 || std::memcmp(bytes.data(), kFeaturesMagic, 8) != 0)
    throw DatabaseError(path.string() + ": not a features file (bad magic)");
  std::memcpy(&count, bytes.data() + 8, 4);
  std::memcpy(&descriptor_size, bytes.data() + 12, 4);
  if (descriptor_size != 128 || bytes.size() != 16 + count * kFeatureRecordBytes)
    throw DatabaseError(path.string() + ": truncated or inconsistent features file");
  std::vector<Feature> features(count);
  const char* in = bytes.data() + 16;
  for (Feature& f : features) {
    float floats[11];
    std::memcpy(&f.face, in, 2);
    std::memcpy(floats, in + 4, sizeof floats);
    std::memcpy(&f.octave, in + 48, 4);
    std::memcpy(f.descriptor.data(), in + 52, 128);
    if (f.face >= face_count) throw DatabaseError(path.string() + ": feature on an unknown face");
    f.u_px = floats[0];
    f.v_px = floats[1];
    f.p_object_m = {floats[2], floats[3], floats[4]};
    f.n_object = {floats[5], floats[6], floats[7]};
    f.size_px = floats[8];
    f.angle_deg = floats[9];
    f.response = floats[10];
    in += kFeatureRecordBytes;
  }
  return features;
}

// ---- database.yaml ---------------------------------------------------------------------

std::string EmitManifest(const Manifest& m, double px_per_m) {
  YAML::Emitter out;
  out.SetDoublePrecision(9);
  out << YAML::Comment("nextview object database; format described in common/sim/README.md");
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << "nextview-object-database";
  out << YAML::Key << "version" << YAML::Value << kFormatVersion;
  out << YAML::Key << "generator" << YAML::Value << kGeneratorVersion;
  out << YAML::Key << "seed" << YAML::Value << m.seed;
  out << YAML::Key << "build_key" << YAML::Value << HexU64(m.build_key);
  out << YAML::Key << "content_hash" << YAML::Value << HexU64(m.content_hash);
  out << YAML::Key << "px_per_m" << YAML::Value << px_per_m;
  out << YAML::Key << "classes" << YAML::Value << YAML::BeginSeq;
  for (std::size_t i = 0; i < m.classes.size(); ++i) {
    const ObjectClass& c = m.classes[i];
    out << YAML::BeginMap;
    out << YAML::Key << "id" << YAML::Value << c.id;
    out << YAML::Key << "name" << YAML::Value << c.name;
    out << YAML::Key << "family" << YAML::Value << c.family;
    out << YAML::Key << "colour" << YAML::Value << c.colour;
    out << YAML::Key << "shape" << YAML::Value << KindName(c.kind);
    if (c.kind == ShapeKind::kBox) {
      const Eigen::Vector3d s = 2 * c.shape.half_extents_m;
      out << YAML::Key << "size_m" << YAML::Value << YAML::Flow << std::vector<double>{s.x(), s.y(), s.z()};
    } else {
      out << YAML::Key << "profile_m" << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (const auto& p : c.profile_m) out << YAML::Flow << std::vector<double>{p.x(), p.y()};
      out << YAML::EndSeq;
    }
    out << YAML::Key << "symmetry" << YAML::Value << SymmetryName(c.shape.symmetry);
    out << YAML::Key << "texture" << YAML::Value << c.texture_file;
    out << YAML::Key << "texture_size_px" << YAML::Value << YAML::Flow
        << std::vector<int>{c.texture_width_px, c.texture_height_px};
    out << YAML::Key << "faces" << YAML::Value << YAML::BeginSeq;
    for (const Face& f : c.faces)
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << f.name << YAML::Key << "rect_px"
          << YAML::Value << YAML::Flow << std::vector<int>{f.x_px, f.y_px, f.width_px, f.height_px} << YAML::EndMap;
    out << YAML::EndSeq;
    out << YAML::Key << "features" << YAML::Value << c.features_file;
    out << YAML::Key << "feature_count" << YAML::Value << c.features.size();
    out << YAML::Key << "texture_hash" << YAML::Value << HexU64(m.files[i].texture_hash);
    out << YAML::Key << "features_hash" << YAML::Value << HexU64(m.files[i].features_hash);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Manifest ReadManifest(const std::filesystem::path& path) { return ManifestReader(path).Read(); }

}  // namespace nextview::sim::files
