// libFuzzer target for the Exodus reader (libexodusii over netCDF): any input must give a mesh or an
// InputError, never a crash, a sanitizer report, an InternalError or a huge allocation. The
// library reads files by name, so each input is written to a temporary file first. Seeds:
// tests/data/real/*.exo (tools/test.sh).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "fuzz_outcome.h"
#include "vrf/io/exodus_reader.h"

namespace {

void removeInput();

/// One file per fuzzing process, removed when it exits (registered after the path is built, so
/// the handler runs before the path's destructor).
const std::filesystem::path& inputPath() {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("vrf_exodus_fuzz_" + std::to_string(::getpid()) + ".exo");
  static const int registered = std::atexit(removeInput);
  (void)registered;
  return path;
}

void removeInput() {
  std::error_code ignored;
  std::filesystem::remove(inputPath(), ignored);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path& path = inputPath();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  vrf::io::ReadLimits limits;
  limits.memoryBudgetBytes = vrf::fuzz::kFuzzMemoryBudget;
  vrf::fuzz::expectResultOrInputError([&] { (void)vrf::io::readExodus(path, 0, limits); });
  vrf::fuzz::expectResultOrInputError([&] { (void)vrf::io::exodusTimeValues(path); });
  return 0;
}
