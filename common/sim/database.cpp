#include "common/sim/database.hpp"

#include <cstdlib>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "common/sim/database_files.hpp"
#include "common/sim/hash.hpp"
#include "common/sim/imaging.hpp"
#include "common/sim/mesh.hpp"
#include "common/sim/rng.hpp"

namespace nextview::sim {
namespace {

using files::ClassFiles;
using files::EmitManifest;
using files::kGeneratorVersion;
using files::Manifest;
using files::ReadFeatures;
using files::ReadManifest;
using files::WriteFeatures;

struct CatalogueEntry {
  std::string name, family, colour;
  ShapeKind kind;
  std::vector<double> dims;  // box: x y z; cylinder: r h; bottle: R H neck_r; cup (kBottle): -1 rb rt H
  estimation::Symmetry symmetry;
};

std::vector<Eigen::Vector2d> ProfileOf(const CatalogueEntry& e) {
  if (e.kind == ShapeKind::kCylinder) {
    const double r = e.dims[0], h = e.dims[1];
    return {{r, -h / 2}, {r, h / 2}};
  }
  if (e.dims[0] < 0) {  // cup: a frustum, wider at the top
    const double rb = e.dims[1], rt = e.dims[2], h = e.dims[3];
    return {{rb, -h / 2}, {rt, h / 2}};
  }
  const double R = e.dims[0], H = e.dims[1], neck = e.dims[2];
  const double z0 = -H / 2;
  return {{0.92 * R, z0}, {R, z0 + 0.01}, {R, z0 + 0.6 * H}, {neck, z0 + 0.8 * H}, {neck, H / 2}};
}

const std::vector<CatalogueEntry>& Catalogue() {
  static const std::vector<CatalogueEntry> catalogue = [] {
    using estimation::Symmetry;
    std::vector<CatalogueEntry> c;
    const auto family = [&](const std::string& base, ShapeKind kind, std::vector<double> dims,
                            std::vector<std::pair<std::string, std::string>> variants) {
      for (const auto& [variant, colour] : variants)
        c.push_back({base + "_" + variant, base, colour, kind, dims, Symmetry::None()});
    };
    const auto B = ShapeKind::kBox, C = ShapeKind::kCylinder, R = ShapeKind::kBottle;
    // Look-alike families: one print, several colours (identical in grey).
    family("soup_box", B, {0.11, 0.04, 0.16},
           {{"green", "green"}, {"blue", "blue"}, {"red", "red"}, {"yellow", "yellow"}});
    family("tea", B, {0.14, 0.065, 0.075},
           {{"green", "green"}, {"black", "purple"}, {"fruit", "red"}, {"camomile", "yellow"}});
    family("jam_tin", C, {0.04, 0.065}, {{"strawberry", "red"}, {"apricot", "orange"}, {"blueberry", "blue"}});
    family("soup_can", C, {0.0375, 0.105},
           {{"tomato", "red"}, {"pea", "green"}, {"mushroom", "brown"}, {"chicken", "yellow"}});
    family("juice_carton", B, {0.095, 0.065, 0.2}, {{"orange", "orange"}, {"apple", "lime"}, {"cherry", "magenta"}});
    family("chocolate", B, {0.2, 0.1, 0.03}, {{"milk", "purple"}, {"dark", "brown"}, {"hazelnut", "blue"}});
    family("water_bottle", R, {0.04, 0.25, 0.014}, {{"still", "blue"}, {"sparkling", "green"}, {"lemon", "yellow"}});
    family("cereal", B, {0.19, 0.07, 0.28}, {{"corn", "yellow"}, {"choco", "brown"}, {"fruit", "red"}});
    family("yogurt", R, {-1, 0.028, 0.036, 0.07}, {{"strawberry", "pink"}, {"vanilla", "gold"}, {"plain", "cyan"}});
    // Rotationally symmetric in appearance, not only in shape.
    c.push_back({"tissue_box_square", "", "teal", B, {0.12, 0.12, 0.13}, Symmetry::DiscreteZ(4)});
    c.push_back({"napkin_box", "", "pink", B, {0.2, 0.1, 0.08}, Symmetry::DiscreteZ(2)});
    c.push_back({"cookie_tin", "", "navy", C, {0.1, 0.08}, Symmetry::ContinuousZ()});
    c.push_back({"glass_jar", "", "olive", C, {0.045, 0.12}, Symmetry::ContinuousZ()});
    c.push_back({"candle", "", "white", C, {0.035, 0.1}, Symmetry::ContinuousZ()});
    c.push_back({"spice_tin_triple", "", "orange", C, {0.025, 0.08}, Symmetry::DiscreteZ(3)});
    c.push_back({"vase", "", "cyan", R, {0.05, 0.2, 0.025}, Symmetry::ContinuousZ()});
    c.push_back({"bowl", "", "red", R, {-1, 0.04, 0.07, 0.06}, Symmetry::ContinuousZ()});
    // Single classes (the paper's salt box and ham tin first).
    const std::vector<std::pair<std::string, std::vector<double>>> boxes = {
        {"salt_box", {0.09, 0.05, 0.14}},       {"ham_tin", {0.11, 0.07, 0.04}},
        {"rice_box", {0.12, 0.06, 0.19}},       {"pasta_box", {0.2, 0.06, 0.1}},
        {"cracker_box", {0.22, 0.08, 0.06}},    {"sugar_box", {0.1, 0.06, 0.15}},
        {"flour_box", {0.12, 0.07, 0.2}},       {"biscuit_box", {0.2, 0.06, 0.06}},
        {"toothpaste_box", {0.2, 0.04, 0.045}}, {"detergent_box", {0.2, 0.1, 0.25}},
        {"muesli_box", {0.15, 0.07, 0.24}},     {"oat_box", {0.13, 0.06, 0.2}},
        {"pudding_box", {0.1, 0.03, 0.12}},     {"cake_mix_box", {0.16, 0.05, 0.2}},
        {"tablets_box", {0.1, 0.03, 0.06}},     {"matches_box", {0.05, 0.035, 0.015}},
        {"butter_box", {0.1, 0.055, 0.035}},    {"cheese_box", {0.12, 0.08, 0.04}},
        {"sardine_tin", {0.105, 0.075, 0.025}}, {"lentils_box", {0.1, 0.05, 0.17}},
        {"couscous_box", {0.11, 0.05, 0.18}},   {"tissue_pack", {0.11, 0.05, 0.03}},
        {"soap_box", {0.09, 0.06, 0.035}},      {"battery_box", {0.08, 0.02, 0.12}},
        {"sponge_box", {0.12, 0.08, 0.05}},     {"milk_carton", {0.07, 0.07, 0.2}},
        {"coffee_box", {0.1, 0.07, 0.16}},      {"cocoa_box", {0.12, 0.06, 0.14}},
        {"candy_box", {0.14, 0.09, 0.03}},      {"cough_drops_box", {0.07, 0.03, 0.1}}};
    const std::vector<std::pair<std::string, std::vector<double>>> cylinders = {
        {"coffee_tin", {0.05, 0.15}},         {"tuna_can", {0.042, 0.04}},         {"beans_can", {0.037, 0.11}},
        {"corn_can", {0.037, 0.11}},          {"cat_food_can", {0.037, 0.035}},    {"dog_food_can", {0.05, 0.11}},
        {"coconut_milk_can", {0.037, 0.1}},   {"tomato_paste_can", {0.027, 0.06}}, {"chickpeas_can", {0.037, 0.11}},
        {"chips_tube", {0.037, 0.23}},        {"soda_can", {0.033, 0.115}},        {"energy_drink_can", {0.027, 0.16}},
        {"beer_can", {0.033, 0.167}},         {"spray_can", {0.026, 0.2}},         {"deodorant", {0.024, 0.15}},
        {"honey_jar", {0.038, 0.1}},          {"mustard_jar", {0.03, 0.09}},       {"pickle_jar", {0.045, 0.14}},
        {"peanut_butter_jar", {0.042, 0.11}}, {"coffee_jar", {0.045, 0.13}},       {"baking_powder_tin", {0.03, 0.08}},
        {"oatmeal_canister", {0.065, 0.18}}};
    const std::vector<std::pair<std::string, std::vector<double>>> bottles = {
        {"olive_oil_bottle", {0.035, 0.28, 0.013}}, {"vinegar_bottle", {0.035, 0.26, 0.013}},
        {"ketchup_bottle", {0.035, 0.2, 0.018}},    {"shampoo_bottle", {0.032, 0.2, 0.015}},
        {"dish_soap_bottle", {0.035, 0.24, 0.012}}, {"wine_bottle", {0.037, 0.3, 0.014}},
        {"milk_bottle", {0.045, 0.25, 0.02}},       {"syrup_bottle", {0.03, 0.2, 0.012}},
        {"lemonade_bottle", {0.04, 0.28, 0.014}},   {"noodle_cup", {-1, 0.035, 0.048, 0.09}}};
    static const char* kPalette[] = {"blue",    "red",  "green", "orange", "purple", "teal",  "brown", "navy",
                                     "magenta", "gold", "lime",  "cyan",   "pink",   "olive", "yellow"};
    int k = 0;
    const auto single = [&](const std::string& name, ShapeKind kind, const std::vector<double>& dims) {
      c.push_back({name, "", kPalette[k++ % 15], kind, dims, estimation::Symmetry::None()});
    };
    for (const auto& [n, d] : boxes) single(n, B, d);
    for (const auto& [n, d] : cylinders) single(n, C, d);
    for (const auto& [n, d] : bottles) single(n, R, d);
    return c;
  }();
  return catalogue;
}

ObjectClass ClassFromCatalogue(std::size_t index, double px_per_m) {
  const CatalogueEntry& e = Catalogue()[index];
  ObjectClass c;
  c.id = static_cast<ClassId>(index + 1);
  c.name = e.name;
  c.family = e.family;
  c.colour = e.colour;
  c.kind = e.kind;
  c.px_per_m = px_per_m;
  if (e.kind == ShapeKind::kBox) {
    c.shape = estimation::ObjectShape::Box(Eigen::Vector3d(e.dims[0], e.dims[1], e.dims[2]) / 2, e.symmetry);
  } else {
    c.profile_m = ProfileOf(e);
    double r_max = 0;
    for (const auto& p : c.profile_m) r_max = std::max(r_max, p.x());
    c.shape = estimation::ObjectShape::Cylinder(r_max, c.profile_m.back().y() - c.profile_m.front().y(), e.symmetry);
  }
  LayOutAtlas(c);
  char prefix[8];
  std::snprintf(prefix, sizeof prefix, "%03d_", static_cast<int>(c.id));
  c.texture_file = "textures/" + std::string(prefix) + c.name + ".png";
  c.features_file = "features/" + std::string(prefix) + c.name + ".feat";
  return c;
}

std::uint64_t BuildKey(std::uint64_t seed, const DatabaseOptions& options, const std::vector<std::size_t>& indices) {
  Hasher h;
  h.AddU64(kGeneratorVersion);
  h.AddU64(seed);
  h.AddU64(static_cast<std::uint64_t>(std::lround(options.px_per_m * 1000)));
  h.AddU64(static_cast<std::uint64_t>(options.max_features_per_face));
  for (const std::size_t i : indices) h.Add(Catalogue()[i].name + "\n");
  return h.value();
}

std::uint64_t ContentHash(const Manifest& m) {
  Hasher h;
  h.AddU64(m.build_key);
  for (std::size_t i = 0; i < m.classes.size(); ++i) {
    h.Add(m.classes[i].name + "\n");
    h.AddU64(m.files[i].texture_hash);
    h.AddU64(m.files[i].features_hash);
  }
  return h.value();
}

/// True when every file of the manifest is there with its recorded hash.
bool FilesIntact(const std::filesystem::path& dir, const Manifest& m) {
  for (std::size_t i = 0; i < m.classes.size(); ++i) {
    try {
      if (HashFile(dir / m.classes[i].texture_file) != m.files[i].texture_hash) return false;
      if (HashFile(dir / m.classes[i].features_file) != m.files[i].features_hash) return false;
    } catch (const std::exception&) {
      return false;
    }
  }
  return true;
}

std::vector<std::size_t> SelectClasses(const DatabaseOptions& options) {
  std::vector<std::size_t> indices;
  const auto& catalogue = Catalogue();
  if (options.only_classes.empty()) {
    for (std::size_t i = 0; i < catalogue.size(); ++i) indices.push_back(i);
  } else {
    std::set<std::size_t> chosen;
    for (const std::string& name : options.only_classes) {
      const auto it = std::find_if(catalogue.begin(), catalogue.end(), [&](const auto& e) { return e.name == name; });
      if (it == catalogue.end())
        throw DatabaseError("unknown object class '" + name + "' in DatabaseOptions::only_classes");
      chosen.insert(static_cast<std::size_t>(it - catalogue.begin()));
    }
    indices.assign(chosen.begin(), chosen.end());
  }
  return indices;
}

std::optional<ObjectDatabase> LoadCached(const std::filesystem::path& dir, std::uint64_t build_key) {
  const auto manifest_path = dir / "database.yaml";
  if (!std::filesystem::exists(manifest_path)) return std::nullopt;
  try {
    const Manifest old = ReadManifest(manifest_path);
    if (old.build_key == build_key && FilesIntact(dir, old)) return ObjectDatabase::Load(dir);
  } catch (const DatabaseError&) {
    // A broken or foreign manifest: not a usable cache.
  }
  return std::nullopt;
}

}  // namespace

double ObjectClass::HeightM() const {
  if (kind == ShapeKind::kBox) return 2 * shape.half_extents_m.z();
  return profile_m.back().y() - profile_m.front().y();
}

std::optional<ObjectDatabase> LoadCachedDatabase(std::uint64_t seed, const std::filesystem::path& dir,
                                                 const DatabaseOptions& options) {
  return LoadCached(dir, BuildKey(seed, options, SelectClasses(options)));
}

std::vector<ObjectClass> CatalogueClasses(double px_per_m) {
  std::vector<ObjectClass> classes;
  for (std::size_t i = 0; i < Catalogue().size(); ++i) classes.push_back(ClassFromCatalogue(i, px_per_m));
  return classes;
}

std::vector<std::string> CatalogueClassNames() {
  std::vector<std::string> names;
  for (const auto& e : Catalogue()) names.push_back(e.name);
  return names;
}

ObjectDatabase ObjectDatabase::Load(const std::filesystem::path& dir) {
  const Manifest m = ReadManifest(dir / "database.yaml");
  ObjectDatabase db;
  db.dir_ = dir;
  db.seed_ = m.seed;
  db.content_hash_ = m.content_hash;
  db.classes_ = m.classes;
  for (ObjectClass& c : db.classes_) c.features = ReadFeatures(dir / c.features_file, c.faces.size());
  std::sort(db.classes_.begin(), db.classes_.end(), [](const auto& a, const auto& b) { return a.id < b.id; });
  return db;
}

const ObjectClass* ObjectDatabase::Find(std::string_view name) const {
  for (const ObjectClass& c : classes_)
    if (c.name == name) return &c;
  return nullptr;
}

const ObjectClass* ObjectDatabase::Find(ClassId id) const {
  const auto it = std::lower_bound(classes_.begin(), classes_.end(), id,
                                   [](const ObjectClass& c, ClassId value) { return c.id < value; });
  return it != classes_.end() && it->id == id ? &*it : nullptr;
}

const ObjectClass& ObjectDatabase::Get(std::string_view name) const {
  if (const ObjectClass* c = Find(name)) return *c;
  throw DatabaseError("unknown object class '" + std::string(name) + "' (database " + dir_.string() + ")");
}

ImageU8 ObjectDatabase::LoadTexture(const ObjectClass& c) const { return detail::ReadPng(dir_ / c.texture_file); }

estimation::ShapeLookup ObjectDatabase::Shapes() const {
  return [this](ClassId id) -> const estimation::ObjectShape* {
    const ObjectClass* c = Find(id);
    return c ? &c->shape : nullptr;
  };
}

ObjectDatabase BuildDatabase(std::uint64_t seed, const std::filesystem::path& dir, const DatabaseOptions& options,
                             bool* was_cached) {
  if (!(options.px_per_m >= 100 && options.px_per_m <= 10000)) throw DatabaseError("px_per_m must lie in [100, 10000]");
  const std::vector<std::size_t> indices = SelectClasses(options);
  const auto& catalogue = Catalogue();
  const std::uint64_t build_key = BuildKey(seed, options, indices);
  const auto manifest_path = dir / "database.yaml";
  if (auto cached = LoadCached(dir, build_key)) {
    if (was_cached) *was_cached = true;
    return std::move(*cached);
  }
  if (was_cached) *was_cached = false;
  std::error_code ec;
  std::filesystem::create_directories(dir / "textures", ec);
  std::filesystem::create_directories(dir / "features", ec);
  if (ec) throw DatabaseError(dir.string() + ": cannot create the database directory: " + ec.message());
  std::filesystem::remove(manifest_path, ec);  // a half-written build must never look complete

  Manifest m;
  m.seed = seed;
  m.build_key = build_key;
  m.classes.resize(indices.size());
  m.files.resize(indices.size());
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::string error;
  const auto work = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < indices.size();) {
      try {
        ObjectClass c = ClassFromCatalogue(indices[k], options.px_per_m);
        const CatalogueEntry& e = catalogue[indices[k]];
        // One print per family (seeded by the family's name), coloured per class.
        const std::uint64_t print_seed = DeriveSeed(seed, e.family.empty() ? e.name : "family:" + e.family);
        const ImageU8 atlas = detail::DrawAtlas(c, print_seed, detail::ColouringFor(c.colour.c_str()));
        c.features = detail::ExtractFeatures(c, atlas, options.max_features_per_face);
        detail::WritePng(dir / c.texture_file, atlas);
        WriteFeatures(dir / c.features_file, c.features);
        m.files[k] = {HashFile(dir / c.texture_file), HashFile(dir / c.features_file)};
        m.classes[k] = std::move(c);
      } catch (const std::exception& ex) {
        const std::lock_guard lock(error_mutex);
        if (error.empty()) error = ex.what();
      }
    }
  };
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const unsigned threads = std::min<unsigned>(options.threads > 0 ? static_cast<unsigned>(options.threads) : hw,
                                              static_cast<unsigned>(indices.size()));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (!error.empty()) throw DatabaseError(dir.string() + ": building the database failed: " + error);
  m.content_hash = ContentHash(m);
  const auto temp = dir / "database.yaml.tmp";
  {
    std::ofstream out(temp);
    out << EmitManifest(m, options.px_per_m);
    if (!out) throw DatabaseError(temp.string() + ": cannot write");
  }
  std::filesystem::rename(temp, manifest_path);
  return ObjectDatabase::Load(dir);
}

std::filesystem::path DefaultDatabaseDir() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return std::filesystem::path(xdg) / "nextview" / "db";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".cache" / "nextview" / "db";
  return "out/db";
}

}  // namespace nextview::sim
