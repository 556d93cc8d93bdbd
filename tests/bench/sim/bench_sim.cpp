// bench_sim: how long the 100-class object database takes to build (and to load from its
// cache), and how many stereo frames per second the renderer makes of kitchen-fig4.
//
//   bench_sim [--db DIR] [--fresh] [--frames N] [--width W --height H] [--out DIR]
//
// --fresh deletes DIR first (a cold build); --out writes the left/right images of
// viewpoint 6 as PPM (and the instance ids as a PGM) for a look.

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/sim/camera.hpp"
#include "common/sim/database.hpp"
#include "common/sim/renderer.hpp"
#include "common/sim/scene.hpp"

namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point since) { return std::chrono::duration<double>(Clock::now() - since).count(); }

void WritePpm(const std::filesystem::path& path, const nextview::sim::ImageU8& image) {
  std::ofstream out(path, std::ios::binary);
  out << "P6\n" << image.width << " " << image.height << "\n255\n";
  out.write(reinterpret_cast<const char*>(image.data.data()), static_cast<std::streamsize>(image.data.size()));
}

void WriteIds(const std::filesystem::path& path, const nextview::sim::ImageU32& ids) {
  std::ofstream out(path, std::ios::binary);
  out << "P5\n" << ids.width << " " << ids.height << "\n255\n";
  for (const std::uint32_t id : ids.data) {
    const char v = static_cast<char>(id == nextview::sim::kTableInstance ? 40 : (id * 23) % 200 + (id ? 55 : 0));
    out.write(&v, 1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  namespace sim = nextview::sim;
  std::filesystem::path db_dir = NEXTVIEW_SIM_BENCH_DB, out_dir;
  bool fresh = false;
  int frames = 60;
  sim::StereoCameraConfig camera;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "bench_sim: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--db")
      db_dir = next();
    else if (a == "--fresh")
      fresh = true;
    else if (a == "--frames")
      frames = std::stoi(next());
    else if (a == "--width")
      camera.width = std::stoi(next());
    else if (a == "--height")
      camera.height = std::stoi(next());
    else if (a == "--out")
      out_dir = next();
    else {
      std::fprintf(stderr, "usage: bench_sim [--db DIR] [--fresh] [--frames N] [--width W --height H] [--out DIR]\n");
      return 2;
    }
  }
  camera.cx = (camera.width - 1) / 2.0;
  camera.cy = (camera.height - 1) / 2.0;
  if (fresh) std::filesystem::remove_all(db_dir);

  auto t = Clock::now();
  bool cached = false;
  sim::ObjectDatabase db = sim::BuildDatabase(2010, db_dir, {}, &cached);
  const double first_s = Seconds(t);
  t = Clock::now();
  db = sim::BuildDatabase(2010, db_dir, {}, &cached);
  const double cached_s = Seconds(t);
  std::size_t features = 0;
  for (const auto& c : db.classes()) features += c.features.size();
  std::printf("database: %zu classes, %zu features, %s in %.2f s; cached load %.3f s (%s)\n", db.classes().size(),
              features, fresh ? "built" : "built or loaded", first_s, cached_s, db_dir.c_str());

  t = Clock::now();
  sim::Renderer renderer(db);
  std::printf("renderer: %s, created in %.3f s\n", renderer.DeviceName().c_str(), Seconds(t));
  const sim::Scene scene = sim::KitchenFig4(db);
  const auto viewpoints = sim::MakeViewpoints({});
  const auto& start = viewpoints[5];  // viewpoint 6
  t = Clock::now();
  const sim::StereoFrame first = renderer.RenderStereo(scene, start.X_world_camera, camera, 0);
  std::printf("first frame (uploads textures): %.3f s\n", Seconds(t));
  if (!out_dir.empty()) {
    std::filesystem::create_directories(out_dir);
    WritePpm(out_dir / "vp6_left.ppm", first.left.rgb);
    WritePpm(out_dir / "vp6_right.ppm", first.right.rgb);
    WriteIds(out_dir / "vp6_ids.pgm", first.left.instance_id);
  }
  for (const bool ground_truth : {false, true}) {
    t = Clock::now();
    for (int f = 0; f < frames; ++f)
      (void)renderer.RenderStereo(scene, viewpoints[static_cast<std::size_t>(f % 8)].X_world_camera, camera,
                                  static_cast<std::uint64_t>(f), ground_truth);
    const double s = Seconds(t);
    std::printf("kitchen-fig4 %dx%d stereo, %s: %.1f frames/s (%.2f ms per stereo frame, %d frames, 8 viewpoints)\n",
                camera.width, camera.height, ground_truth ? "with depth + ids" : "images only", frames / s,
                1000 * s / frames, frames);
  }
  return 0;
}
