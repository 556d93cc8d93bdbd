#include "common/sim/database.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <map>
#include <set>

#include "common/sim/mesh.hpp"
#include "tests/unit/sim/test_database.hpp"

namespace nextview::sim {
namespace {

std::filesystem::path FreshDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("nextview-sim-" + name + "-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Catalogue, HasHundredClassesOfThreeShapeFamiliesAtHouseholdSizes) {
  const auto classes = CatalogueClasses();
  ASSERT_EQ(classes.size(), 100u);
  std::set<ShapeKind> kinds;
  std::set<std::string> names;
  for (std::size_t i = 0; i < classes.size(); ++i) {
    const ObjectClass& c = classes[i];
    EXPECT_EQ(c.id, i + 1);
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    kinds.insert(c.kind);
    // Real household sizes: between a matchbox and a detergent box.
    EXPECT_GE(c.HeightM(), 0.01) << c.name;
    EXPECT_LE(c.shape.BoundingRadius(), 0.25) << c.name;
  }
  EXPECT_EQ(kinds.size(), 3u);
}

TEST(Catalogue, HasFiveLookAlikeFamiliesAndSymmetricClasses) {
  std::map<std::string, std::set<std::string>> colours_by_family;
  int continuous = 0, discrete = 0;
  for (const ObjectClass& c : CatalogueClasses()) {
    if (!c.family.empty()) colours_by_family[c.family].insert(c.colour);
    if (c.shape.symmetry.kind == estimation::Symmetry::Kind::kContinuousZ) ++continuous;
    if (c.shape.symmetry.kind == estimation::Symmetry::Kind::kDiscreteZ) ++discrete;
  }
  int families = 0;
  for (const auto& [family, colours] : colours_by_family) families += colours.size() >= 2;
  EXPECT_GE(families, 5);
  EXPECT_GE(continuous, 1);
  EXPECT_GE(discrete, 1);
}

TEST(Database, SameSeedGivesByteIdenticalFilesWhateverTheThreadCount) {
  DatabaseOptions one_thread;
  one_thread.only_classes = {"soup_box_green", "jam_tin_strawberry", "water_bottle_still"};
  one_thread.threads = 1;
  DatabaseOptions two_threads = one_thread;
  two_threads.threads = 2;
  const auto a_dir = FreshDir("det-a"), b_dir = FreshDir("det-b"), c_dir = FreshDir("det-c");
  const ObjectDatabase a = BuildDatabase(5, a_dir, one_thread);
  const ObjectDatabase b = BuildDatabase(5, b_dir, two_threads);
  const ObjectDatabase c = BuildDatabase(6, c_dir, one_thread);
  EXPECT_EQ(a.content_hash(), b.content_hash());
  EXPECT_NE(a.content_hash(), c.content_hash());
  for (const ObjectClass& k : a.classes()) {
    EXPECT_EQ(ReadBytes(a_dir / k.texture_file), ReadBytes(b_dir / k.texture_file)) << k.name;
    EXPECT_EQ(ReadBytes(a_dir / k.features_file), ReadBytes(b_dir / k.features_file)) << k.name;
    EXPECT_GT(k.features.size(), 50u) << k.name;
  }
  EXPECT_EQ(ReadBytes(a_dir / "database.yaml"), ReadBytes(b_dir / "database.yaml"));
  for (const auto& d : {a_dir, b_dir, c_dir}) std::filesystem::remove_all(d);
}

TEST(Database, SecondBuildUsesTheCacheAndAChangedFileIsRebuilt) {
  DatabaseOptions options;
  options.only_classes = {"ham_tin"};
  const auto dir = FreshDir("cache");
  bool cached = true;
  const ObjectDatabase first = BuildDatabase(1, dir, options, &cached);
  EXPECT_FALSE(cached);
  const ObjectDatabase second = BuildDatabase(1, dir, options, &cached);
  EXPECT_TRUE(cached);
  EXPECT_EQ(first.content_hash(), second.content_hash());
  BuildDatabase(2, dir, options, &cached);  // another seed: another key
  EXPECT_FALSE(cached);
  { std::ofstream(dir / first.classes()[0].features_file, std::ios::app) << "x"; }
  const ObjectDatabase repaired = BuildDatabase(2, dir, options, &cached);
  EXPECT_FALSE(cached);
  EXPECT_TRUE(LoadCachedDatabase(2, dir, options).has_value());
  std::filesystem::remove_all(dir);
}

TEST(Database, FeaturesLieOnTheObjectSurfaceWithUnitOutwardNormals) {
  for (const ObjectClass& c : testing::TestDatabase().classes()) {
    for (const Feature& f : c.features) {
      const Eigen::Vector3d p = f.p_object_m.cast<double>(), n = f.n_object.cast<double>();
      ASSERT_NEAR(n.norm(), 1.0, 1e-5);
      if (c.kind == ShapeKind::kBox) {
        const Eigen::Vector3d h = c.shape.half_extents_m;
        const Eigen::Vector3d q = p.cwiseAbs().cwiseQuotient(h);
        ASSERT_LE(q.maxCoeff(), 1.0 + 1e-5) << c.name;
        int axis = 0;
        q.maxCoeff(&axis);
        ASSERT_NEAR(q[axis], 1.0, 1e-5) << c.name;            // on a face...
        ASSERT_NEAR(std::abs(n[axis]), 1.0, 1e-6) << c.name;  // ...with that face's normal
        ASSERT_GT(n[axis] * p[axis], 0) << c.name;            // pointing out
      } else if (c.kind == ShapeKind::kCylinder) {
        const double r = std::hypot(p.x(), p.y());
        const bool on_side = std::abs(r - c.shape.radius_m) < 1e-5,
                   on_cap = std::abs(std::abs(p.z()) - c.shape.height_m / 2) < 1e-5;
        ASSERT_TRUE(on_side || on_cap) << c.name;
        ASSERT_GT(n.dot(p), 0) << c.name;
      } else {
        ASSERT_LE(std::hypot(p.x(), p.y()), c.shape.radius_m + 1e-5) << c.name;
        ASSERT_GT(n.dot(p), 0) << c.name;
      }
    }
  }
}

/// Fraction of a's features whose nearest descriptor in b is close and passes Lowe's ratio
/// test against the second nearest.
double MatchFraction(const ObjectClass& a, const ObjectClass& b) {
  int matched = 0;
  for (const Feature& fa : a.features) {
    double best = 1e18, second = 1e18;
    for (const Feature& fb : b.features) {
      double d = 0;
      for (int k = 0; k < 128; ++k) {
        const double diff = double(fa.descriptor[std::size_t(k)]) - fb.descriptor[std::size_t(k)];
        d += diff * diff;
      }
      if (d < best) {
        second = best;
        best = d;
      } else if (d < second) {
        second = d;
      }
    }
    matched += std::sqrt(best) < 0.8 * std::sqrt(second) && std::sqrt(best) < 150;
  }
  return a.features.empty() ? 0 : double(matched) / a.features.size();
}

TEST(Database, LookAlikesMatchEachOtherAsWellAsThemselvesAndOtherClassesDoNot) {
  const ObjectDatabase& db = testing::TestDatabase();
  const ObjectClass& green = db.Get("soup_box_green");
  const ObjectClass& blue = db.Get("soup_box_blue");
  const ObjectClass& red = db.Get("soup_box_red");
  const ObjectClass& tea = db.Get("tea_green");
  const ObjectClass& salt = db.Get("salt_box");
  EXPECT_EQ(green.family, blue.family);
  const double self = MatchFraction(green, green);
  EXPECT_GT(self, 0.6);
  EXPECT_GT(MatchFraction(green, blue), 0.9 * self);
  EXPECT_GT(MatchFraction(red, green), 0.9 * MatchFraction(red, red));
  EXPECT_GT(MatchFraction(db.Get("jam_tin_apricot"), db.Get("jam_tin_strawberry")), 0.5);
  EXPECT_LT(MatchFraction(green, tea), 0.1);
  EXPECT_LT(MatchFraction(green, salt), 0.1);
  EXPECT_LT(MatchFraction(tea, salt), 0.1);
}

TEST(Database, LookAlikesDifferInColourButNotInGrey) {
  const ObjectDatabase& db = testing::TestDatabase();
  const ImageU8 green = db.LoadTexture(db.Get("soup_box_green"));
  const ImageU8 blue = db.LoadTexture(db.Get("soup_box_blue"));
  ASSERT_EQ(green.width, blue.width);
  ASSERT_EQ(green.height, blue.height);
  double colour_diff = 0;
  int grey_max_diff = 0;
  for (int y = 0; y < green.height; ++y)
    for (int x = 0; x < green.width; ++x) {
      for (int c = 0; c < 3; ++c) colour_diff += std::abs(green.at(x, y, c) - blue.at(x, y, c));
      grey_max_diff = std::max(grey_max_diff, std::abs(GreyOf(green.at(x, y, 0), green.at(x, y, 1), green.at(x, y, 2)) -
                                                       GreyOf(blue.at(x, y, 0), blue.at(x, y, 1), blue.at(x, y, 2))));
    }
  EXPECT_GT(colour_diff / (3.0 * green.width * green.height), 10.0);
  EXPECT_LE(grey_max_diff, 2);
}

/// The face's pixels, grey.
std::vector<int> FaceGrey(const ImageU8& atlas, const Face& f) {
  std::vector<int> g;
  for (int y = f.y_px; y < f.y_px + f.height_px; ++y)
    for (int x = f.x_px; x < f.x_px + f.width_px; ++x)
      g.push_back(GreyOf(atlas.at(x, y, 0), atlas.at(x, y, 1), atlas.at(x, y, 2)));
  return g;
}

TEST(Database, SymmetricClassesLookTheSameAfterTheirSymmetryRotation) {
  const ObjectDatabase& db = testing::TestDatabase();
  {  // 4-fold box: four identical sides, a top that a quarter turn maps onto itself
    const ObjectClass& c = db.Get("tissue_box_square");
    ASSERT_EQ(c.shape.symmetry.kind, estimation::Symmetry::Kind::kDiscreteZ);
    ASSERT_EQ(c.shape.symmetry.order, 4);
    const ImageU8 atlas = db.LoadTexture(c);
    for (int i = 1; i < 4; ++i) EXPECT_EQ(FaceGrey(atlas, c.faces[0]), FaceGrey(atlas, c.faces[std::size_t(i)]));
    const Face& top = c.faces[4];
    ASSERT_EQ(top.width_px, top.height_px);
    const int n = top.width_px;
    int differing = 0;
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        for (int ch = 0; ch < 3; ++ch)
          differing += atlas.at(top.x_px + x, top.y_px + y, ch) != atlas.at(top.x_px + n - 1 - y, top.y_px + x, ch);
    EXPECT_EQ(differing, 0);
  }
  {  // 3-fold tin: the side repeats every third of the way round
    const ObjectClass& c = db.Get("spice_tin_triple");
    const ImageU8 atlas = db.LoadTexture(c);
    const Face& side = c.faces[0];
    ASSERT_EQ(side.width_px % 3, 0);
    int differing = 0;
    for (int y = side.y_px; y < side.y_px + side.height_px; ++y)
      for (int x = side.x_px; x < side.x_px + side.width_px / 3 * 2; ++x)
        differing += atlas.at(x, y, 0) != atlas.at(x + side.width_px / 3, y, 0);
    EXPECT_EQ(differing, 0);
  }
  {  // continuous: every column of the side is the same
    const ObjectClass& c = db.Get("cookie_tin");
    ASSERT_EQ(c.shape.symmetry.kind, estimation::Symmetry::Kind::kContinuousZ);
    const ImageU8 atlas = db.LoadTexture(c);
    const Face& side = c.faces[0];
    int differing = 0;
    for (int y = side.y_px; y < side.y_px + side.height_px; ++y)
      for (int x = side.x_px + 1; x < side.x_px + side.width_px; ++x)
        differing += atlas.at(x, y, 1) != atlas.at(side.x_px, y, 1);
    EXPECT_EQ(differing, 0);
  }
  {  // and an asymmetric box is not symmetric
    const ObjectClass& c = db.Get("salt_box");
    const ImageU8 atlas = db.LoadTexture(c);
    EXPECT_NE(FaceGrey(atlas, c.faces[0]), FaceGrey(atlas, c.faces[1]));
  }
}

TEST(Database, LoadOfAMalformedManifestNamesFileAndLine) {
  const auto dir = FreshDir("bad-manifest");
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "database.yaml") << "format: nextview-object-database\nversion: 1\nseed: [oops\n";
  try {
    (void)ObjectDatabase::Load(dir);
    FAIL() << "no error";
  } catch (const DatabaseError& e) {
    EXPECT_NE(std::string(e.what()).find("database.yaml:"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Database, UnknownClassToBuildIsRejectedByName) {
  DatabaseOptions options;
  options.only_classes = {"flux_capacitor"};
  EXPECT_THROW(
      {
        try {
          BuildDatabase(1, FreshDir("unknown"), options);
        } catch (const DatabaseError& e) {
          EXPECT_NE(std::string(e.what()).find("flux_capacitor"), std::string::npos);
          throw;
        }
      },
      DatabaseError);
}

}  // namespace
}  // namespace nextview::sim
