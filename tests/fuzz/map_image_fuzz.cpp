// Map images (shared/io/ros_map.h LoadRosMap): the bytes are written as the
// image of a fixed YAML in a private temporary folder and loaded with small
// limits, so the PNG/PGM header probe and the size checks run before OpenCV
// decodes; any bytes give a map within the limits or an error.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "shared/io/ros_map.h"
#include "tests/fuzz/fuzz_check.h"

namespace {

std::filesystem::path MakeFolder() {
  std::filesystem::path d = std::filesystem::temp_directory_path() /
                            ("cartomatic_map_image_fuzz." + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  std::ofstream(d / "map.yaml") << "image: map.img\nresolution: 0.05\norigin: [0, 0, 0]\n"
                                   "occupied_thresh: 0.65\nfree_thresh: 0.196\nnegate: 0\n";
  return d;
}

void RemoveFolder();

const std::filesystem::path& Folder() {
  static const std::filesystem::path dir = MakeFolder();
  // Registered once dir exists, so that it runs before dir is destroyed (a
  // handler registered during dir's initialisation ran after, and removed
  // nothing: every run left its folder in /tmp).
  static const bool registered = std::atexit(RemoveFolder) == 0;
  (void)registered;
  return dir;
}

void RemoveFolder() {
  std::error_code ec;
  std::filesystem::remove_all(Folder(), ec);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  const std::filesystem::path& dir = Folder();
  {
    std::ofstream out(dir / "map.img", std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  io::LoadOptions options;
  options.max_cells = 1 << 20;
  options.max_decoded_bytes = 8 << 20;
  options.max_image_file_bytes = 1 << 20;
  const Result<io::LoadedMap> map = io::LoadRosMap((dir / "map.yaml").string(), options);
  if (!map.ok()) return 0;
  FUZZ_CHECK(static_cast<int64_t>(map->occupancy.width()) * map->occupancy.height() <=
             options.max_cells);
  return 0;
}
