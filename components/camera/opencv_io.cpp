// The camera component's one OpenCV translation unit: PNG reading (files source) and V4L2
// capture (v4l2 source).
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include "components/camera/source.hpp"

namespace nextview::camera {
namespace {

sim::ImageU8 ToImage(const cv::Mat& bgr) {
  cv::Mat rgb;
  if (bgr.channels() == 1)
    cv::cvtColor(bgr, rgb, cv::COLOR_GRAY2RGB);
  else if (bgr.channels() == 4)
    cv::cvtColor(bgr, rgb, cv::COLOR_BGRA2RGB);
  else
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  if (rgb.depth() != CV_8U) rgb.convertTo(rgb, CV_8U, rgb.depth() == CV_16U ? 1.0 / 257.0 : 1.0);
  sim::ImageU8 image(rgb.cols, rgb.rows, 3);
  for (int y = 0; y < rgb.rows; ++y)
    std::copy_n(rgb.ptr<std::uint8_t>(y), static_cast<std::size_t>(rgb.cols) * 3, &image.at(0, y));
  return image;
}

sim::ImageU8 ReadPngOrThrow(const std::filesystem::path& path, const Calibration& calibration) {
  const cv::Mat mat = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (mat.empty()) throw std::runtime_error("camera files source: cannot read image " + path.string());
  if (mat.cols != calibration.width || mat.rows != calibration.height)
    throw std::runtime_error("camera files source: " + path.string() + " is " + std::to_string(mat.cols) + "x" +
                             std::to_string(mat.rows) + ", the calibration says " + std::to_string(calibration.width) +
                             "x" + std::to_string(calibration.height));
  return ToImage(mat);
}

class FilesSource final : public CameraSource {
 public:
  FilesSource(const std::filesystem::path& dir, const std::filesystem::path& calibration_file, bool loop)
      : loop_(loop) {
    if (!std::filesystem::is_directory(dir))
      throw std::runtime_error("camera files source: " + dir.string() + " is not a directory");
    calibration_ = LoadCalibration(calibration_file.empty() ? dir / "calibration.yaml" : calibration_file);
    const std::string suffix = "_left.png";
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
        lefts_.push_back(entry.path());
    }
    std::sort(lefts_.begin(), lefts_.end());
    if (lefts_.empty()) throw std::runtime_error("camera files source: no *_left.png in " + dir.string());
    stereo_ = std::filesystem::exists(RightOf(lefts_.front()));
    for (const auto& left : lefts_)
      if (stereo_ != std::filesystem::exists(RightOf(left)))
        throw std::runtime_error("camera files source: " + RightOf(left).string() +
                                 (stereo_ ? " is missing" : " exists but the first pair is mono"));
  }
  const Calibration& calibration() const override { return calibration_; }
  bool stereo() const override { return stereo_; }
  StereoImages Capture(const Eigen::Isometry3d&) override {
    if (next_ >= lefts_.size()) {
      if (!loop_)
        throw std::runtime_error("camera files source: all " + std::to_string(lefts_.size()) + " images sent");
      next_ = 0;
    }
    const auto& left = lefts_[next_++];
    StereoImages images{ReadPngOrThrow(left, calibration_), {}};
    if (stereo_) images.right = ReadPngOrThrow(RightOf(left), calibration_);
    return images;
  }

 private:
  static std::filesystem::path RightOf(const std::filesystem::path& left) {
    std::string name = left.filename().string();
    name.replace(name.size() - 9, 9, "_right.png");
    return left.parent_path() / name;
  }
  bool loop_;
  Calibration calibration_;
  std::vector<std::filesystem::path> lefts_;
  bool stereo_{true};
  std::size_t next_{0};
};

class V4l2Source final : public CameraSource {
 public:
  V4l2Source(const std::string& device, bool side_by_side, const Calibration& calibration)
      : device_(device), side_by_side_(side_by_side), calibration_(calibration) {
    const bool is_index =
        !device.empty() && std::all_of(device.begin(), device.end(), [](unsigned char c) { return std::isdigit(c); });
    const bool opened = is_index ? capture_.open(std::stoi(device), cv::CAP_V4L2) : capture_.open(device, cv::CAP_V4L2);
    if (!opened || !capture_.isOpened())
      throw std::runtime_error("camera v4l2 source: cannot open video device '" + device +
                               "' (is it connected, and readable by this user? see v4l2-ctl --list-devices)");
    capture_.set(cv::CAP_PROP_FRAME_WIDTH, calibration.width * (side_by_side ? 2 : 1));
    capture_.set(cv::CAP_PROP_FRAME_HEIGHT, calibration.height);
  }
  const Calibration& calibration() const override { return calibration_; }
  bool stereo() const override { return side_by_side_; }
  StereoImages Capture(const Eigen::Isometry3d&) override {
    cv::Mat frame;
    if (!capture_.read(frame) || frame.empty())
      throw std::runtime_error("camera v4l2 source: reading " + device_ + " failed");
    const int w = calibration_.width;
    if (frame.rows != calibration_.height || frame.cols != w * (side_by_side_ ? 2 : 1))
      throw std::runtime_error("camera v4l2 source: " + device_ + " delivers " + std::to_string(frame.cols) + "x" +
                               std::to_string(frame.rows) + " frames, the calibration expects " +
                               std::to_string(w * (side_by_side_ ? 2 : 1)) + "x" + std::to_string(calibration_.height));
    if (!side_by_side_) return {ToImage(frame), {}};
    return {ToImage(frame(cv::Rect(0, 0, w, frame.rows)).clone()),
            ToImage(frame(cv::Rect(w, 0, w, frame.rows)).clone())};
  }

 private:
  std::string device_;
  bool side_by_side_;
  Calibration calibration_;
  cv::VideoCapture capture_;
};

}  // namespace

std::unique_ptr<CameraSource> MakeFilesSource(const std::filesystem::path& dir,
                                              const std::filesystem::path& calibration, bool loop) {
  return std::make_unique<FilesSource>(dir, calibration, loop);
}

std::unique_ptr<CameraSource> MakeV4l2Source(const std::string& device, bool side_by_side,
                                             const Calibration& calibration) {
  return std::make_unique<V4l2Source>(device, side_by_side, calibration);
}

}  // namespace nextview::camera
