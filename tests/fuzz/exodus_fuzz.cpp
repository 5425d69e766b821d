// libFuzzer target for the Exodus reader (libexodusii over netCDF): any input must give a mesh or an
// InputError, never a crash, a sanitizer report, an InternalError or a huge allocation. The
// library reads files by name, so each input is written to a temporary file first. Seeds:
// tests/data/real/*.exo (tools/test.sh).
#include <cstddef>
#include <cstdint>

#include "fuzz_input_file.h"
#include "fuzz_outcome.h"
#include "vrf/io/exodus_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path& path = vrf::fuzz::writeInputFile(data, size, "vrf_exodus_fuzz", ".exo");
  vrf::io::ReadLimits limits;
  limits.memoryBudgetBytes = vrf::fuzz::kFuzzMemoryBudget;
  vrf::fuzz::expectResultOrInputError([&] { (void)vrf::io::readExodus(path, 0, limits); });
  vrf::fuzz::expectResultOrInputError([&] { (void)vrf::io::exodusTimeValues(path); });
  return 0;
}
