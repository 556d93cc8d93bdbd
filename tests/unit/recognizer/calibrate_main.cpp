// Runs recognizer::Calibrate (what `nextview calibrate` wraps) with the default options:
//   recognizer_calibrate [views] [model.yaml] [plot.png]
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "components/recognizer/calibrate.hpp"

int main(int argc, char** argv) {
  nextview::recognizer::CalibrateOptions options;
  if (argc > 1) options.views = std::atoi(argv[1]);
  if (argc > 2) options.model_out = argv[2];
  if (argc > 3) options.plot_out = argv[3];
  options.progress = [](int done, int total) {
    if (done % 20 == 0 || done == total) std::fprintf(stderr, "view %d/%d\n", done, total);
  };
  try {
    const auto report = nextview::recognizer::Calibrate(options);
    std::printf("views %d, samples %d, detections %d (%d gross errors left out), %.1f s\n", report.views,
                report.samples, report.detections, report.gross_errors, report.seconds);
    std::printf("97%% ellipse (camera x-z): %.2f x %.2f mm (semi-axes)\n", report.ellipse_major_mm,
                report.ellipse_minor_mm);
    std::printf("model %s, plot %s\n", report.model_path.c_str(), report.plot_path.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "calibrate: %s\n", e.what());
    return 1;
  }
}
