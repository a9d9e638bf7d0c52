// libFuzzer target: the controller's YAML configuration loader. The loader only
// reads files, so each input is written to a per-process temporary file (in a
// folder where maps/ points at config/maps, so the shipped relative paths
// resolve). A ConfigError is the expected outcome of a bad file; anything else
// escaping (another exception, a sanitizer report) is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "carenav/core/validation.hpp"
#include "carenav/rt/config_loader.hpp"

namespace {

namespace fs = std::filesystem;

struct Scratch {
  Scratch() {
    dir = fs::temp_directory_path() / ("carenav_fuzz_config_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    std::error_code ec;
    fs::create_directory_symlink(fs::path(CARENAV_SOURCE_DIR) / "config/maps", dir / "maps", ec);
    file = dir / "input.yaml";
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  fs::path dir, file;
};

Scratch& scratch() {
  static Scratch s;
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Scratch& s = scratch();
  {
    std::FILE* f = std::fopen(s.file.c_str(), "wb");
    if (f == nullptr) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  try {
    const auto cfg = carenav::rt::load_controller_config(s.file);
    (void)cfg;
  } catch (const carenav::ConfigError&) {
    // expected for bad input
  }
  return 0;
}
