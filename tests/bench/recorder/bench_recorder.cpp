// Recording throughput: 640x480 RGB images (the camera's samples) written through
// McapWriter uncompressed, with lz4 and with zstd, next to the disk's own write speed for the
// same bytes in the same run (plain 4 MiB writes). Every run ends with fsync, so the page
// cache does not flatter either side. Images: a smooth gradient with Gaussian pixel noise
// (sigma 2 grey levels, the simulated camera's), so compression sees what it would.
// Usage: bench_recorder [--messages N] [--dir DIR]
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "components/recorder/mcap.hpp"

namespace {

using Clock = std::chrono::steady_clock;

void Sync(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

std::vector<std::uint8_t> Image(std::uint32_t seed) {
  std::vector<std::uint8_t> data(640 * 480 * 3);
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 2.0);
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x)
      for (int c = 0; c < 3; ++c) {
        const double v = 60.0 + 0.2 * x + 0.1 * y + 30.0 * c + noise(rng);
        data[static_cast<std::size_t>((y * 640 + x) * 3 + c)] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
      }
  return data;
}

struct Result {
  double seconds{0}, bytes_in{0}, bytes_out{0};
};

Result WriteMcap(const std::string& path, nextview::recorder::Compression compression,
                 const std::vector<std::vector<std::uint8_t>>& images, int messages) {
  const auto start = Clock::now();
  {
    nextview::recorder::McapWriter::Options options;
    options.compression = compression;
    nextview::recorder::McapWriter writer(path, options);
    const auto schema = writer.AddSchema("sensor_msgs/msg/Image", "ros2msg", "uint8[] data\n");
    const auto channel = writer.AddChannel(schema, "/camera/left/image_raw", "cdr", {});
    nextview::recorder::McapMessage m;
    m.channel_id = channel;
    for (int i = 0; i < messages; ++i) {
      m.sequence = static_cast<std::uint32_t>(i);
      m.log_time_ns = m.publish_time_ns = static_cast<std::uint64_t>(i) * 33'333'333ULL;
      m.data = images[static_cast<std::size_t>(i) % images.size()];
      writer.Write(m);
    }
    writer.Close();
  }
  Sync(path);
  Result r;
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  r.bytes_in = static_cast<double>(messages) * static_cast<double>(images[0].size());
  r.bytes_out = static_cast<double>(std::filesystem::file_size(path));
  return r;
}

Result WriteRaw(const std::string& path, const std::vector<std::vector<std::uint8_t>>& images, int messages) {
  const auto start = Clock::now();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    std::vector<std::uint8_t> block;
    for (int i = 0; i < messages; ++i) {
      const auto& image = images[static_cast<std::size_t>(i) % images.size()];
      block.insert(block.end(), image.begin(), image.end());
      if (block.size() >= (4u << 20)) {
        out.write(reinterpret_cast<const char*>(block.data()), static_cast<std::streamsize>(block.size()));
        block.clear();
      }
    }
    out.write(reinterpret_cast<const char*>(block.data()), static_cast<std::streamsize>(block.size()));
  }
  Sync(path);
  Result r;
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  r.bytes_in = r.bytes_out = static_cast<double>(messages) * static_cast<double>(images[0].size());
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  int messages = 600;
  std::string dir = std::filesystem::temp_directory_path().string();
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--messages" && i + 1 < argc) {
      messages = std::max(10, std::atoi(argv[++i]));
    } else if (arg == "--dir" && i + 1 < argc) {
      dir = argv[++i];
    } else {
      std::fprintf(stderr, "usage: bench_recorder [--messages N] [--dir DIR]\n");
      return 2;
    }
  }
  std::vector<std::vector<std::uint8_t>> images;
  for (std::uint32_t s = 0; s < 8; ++s) images.push_back(Image(s));
  const std::string stem = dir + "/nextview_bench_recorder_" + std::to_string(::getpid());
  const Result disk = WriteRaw(stem + ".raw", images, messages);
  std::printf("%d images of 640x480 RGB (%.0f MB), fsync at the end; in %s\n", messages, disk.bytes_in / 1e6,
              dir.c_str());
  std::printf("%-22s %10s %10s %12s %10s\n", "", "MB/s in", "msg/s", "file MB", "vs disk");
  std::printf("%-22s %10.0f %10.0f %12.0f %10s\n", "disk (plain writes)", disk.bytes_in / 1e6 / disk.seconds,
              messages / disk.seconds, disk.bytes_out / 1e6, "1.00");
  for (const auto& [name, compression] : {std::pair{"mcap, uncompressed", nextview::recorder::Compression::kNone},
                                          std::pair{"mcap, lz4", nextview::recorder::Compression::kLz4},
                                          std::pair{"mcap, zstd", nextview::recorder::Compression::kZstd}}) {
    const Result r = WriteMcap(stem + ".mcap", compression, images, messages);
    std::printf("%-22s %10.0f %10.0f %12.0f %10.2f\n", name, r.bytes_in / 1e6 / r.seconds, messages / r.seconds,
                r.bytes_out / 1e6, (r.bytes_in / r.seconds) / (disk.bytes_in / disk.seconds));
  }
  std::filesystem::remove(stem + ".raw");
  std::filesystem::remove(stem + ".mcap");
  return 0;
}
