#include "common/config/config.hpp"

#include <gtest/gtest.h>

namespace nextview::config {
namespace {

struct CameraLikeConfig {
  int fps{30};
  double baseline_m{0.12};
  std::string source{"sim"};
  bool noise{true};
  template <class V>
  void Visit(V& v) {
    v("fps", fps, "frames per second", Range<int>{1, 120});
    v("baseline_m", baseline_m, "stereo baseline", Range<double>{0.01, 1.0});
    v("source", source, "image source", OneOf{{"sim", "v4l2", "files"}});
    v("noise", noise, "pixel noise on");
  }
  void Validate() const {
    if (source == "files" && noise) throw ConfigError("camera.noise", "must be false for the files source");
  }
};

YAML::Node Yaml(const std::string& text) { return YAML::Load(text); }

std::string ErrorOf(const YAML::Node& root) {
  try {
    Load<CameraLikeConfig>(root, "camera");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, MissingSectionGivesDocumentedDefaults) {
  const auto c = Load<CameraLikeConfig>(Yaml("other: {x: 1}"), "camera");
  EXPECT_EQ(c.fps, 30);
  EXPECT_DOUBLE_EQ(c.baseline_m, 0.12);
  EXPECT_EQ(c.source, "sim");
}

TEST(Config, ReadsGivenValues) {
  const auto c =
      Load<CameraLikeConfig>(Yaml("camera: {fps: 10, baseline_m: 0.2, source: v4l2, noise: false}"), "camera");
  EXPECT_EQ(c.fps, 10);
  EXPECT_DOUBLE_EQ(c.baseline_m, 0.2);
  EXPECT_EQ(c.source, "v4l2");
  EXPECT_FALSE(c.noise);
}

TEST(Config, OutOfRangeValueNamesFieldAndRange) {
  EXPECT_EQ(ErrorOf(Yaml("camera: {fps: 500}")), "camera.fps: 500 is outside the allowed range [1, 120]");
}

TEST(Config, NonFiniteNumberIsRejected) {
  EXPECT_NE(ErrorOf(Yaml("camera: {baseline_m: .nan}")).find("camera.baseline_m"), std::string::npos);
}

TEST(Config, WrongTypeNamesFieldAndExpectedKind) {
  EXPECT_EQ(ErrorOf(Yaml("camera: {fps: fast}")), "camera.fps: expected an integer, got 'fast'");
}

TEST(Config, StringOutsideChoicesListsThem) {
  EXPECT_EQ(ErrorOf(Yaml("camera: {source: usb}")), "camera.source: \"usb\" is not one of [sim, v4l2, files]");
}

TEST(Config, UnknownKeyListsKnownOnes) {
  EXPECT_EQ(ErrorOf(Yaml("camera: {fsp: 10}")), "camera.fsp: unknown option (known: baseline_m, fps, noise, source)");
}

TEST(Config, CrossFieldValidationRuns) {
  EXPECT_EQ(ErrorOf(Yaml("camera: {source: files}")), "camera.noise: must be false for the files source");
}

TEST(Config, SectionThatIsNotAMapIsRejected) {
  EXPECT_EQ(ErrorOf(Yaml("camera: 3")), "camera: expected a map of options");
}

TEST(Config, OverrideCreatesNestedMapsAndParsesValueAsYaml) {
  YAML::Node root(YAML::NodeType::Map);
  ApplyOverride(root, "camera.fps=12");
  ApplyOverride(root, "camera.source=files");
  ApplyOverride(root, "camera.noise=false");
  const auto c = Load<CameraLikeConfig>(root, "camera");
  EXPECT_EQ(c.fps, 12);
  EXPECT_EQ(c.source, "files");
  EXPECT_FALSE(c.noise);
}

TEST(Config, OverrideReplacesFileValue) {
  YAML::Node root = Yaml("camera: {fps: 10, noise: true}");
  ApplyOverride(root, "camera.fps=20");
  const auto c = Load<CameraLikeConfig>(root, "camera");
  EXPECT_EQ(c.fps, 20);
  EXPECT_TRUE(c.noise);
}

TEST(Config, MalformedOverrideIsRejected) {
  YAML::Node root;
  EXPECT_THROW(ApplyOverride(root, "camera.fps"), ConfigError);
  EXPECT_THROW(ApplyOverride(root, "fps=3"), ConfigError);
  EXPECT_THROW(ApplyOverride(root, "camera..fps=3"), ConfigError);
}

TEST(Config, DumpGivesBackEffectiveValues) {
  CameraLikeConfig c;
  c.fps = 7;
  const YAML::Node dumped = Dump(c);
  YAML::Node root;
  root["camera"] = dumped;
  EXPECT_EQ(Load<CameraLikeConfig>(root, "camera").fps, 7);
}

TEST(Config, DescribeListsEveryOptionWithDefaultAndRange) {
  const std::string text = Describe<CameraLikeConfig>("camera");
  EXPECT_NE(text.find("camera.fps = 30  [1, 120]"), std::string::npos) << text;
  EXPECT_NE(text.find("camera.source = \"sim\"  one of [sim, v4l2, files]"), std::string::npos) << text;
  EXPECT_NE(text.find("frames per second"), std::string::npos);
}

TEST(Config, MissingFileIsAConfigError) { EXPECT_THROW(LoadFile("/nonexistent/nextview.yaml"), ConfigError); }

}  // namespace
}  // namespace nextview::config
