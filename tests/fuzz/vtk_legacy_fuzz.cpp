// libFuzzer target for the VTK legacy reader: any input must either parse or throw an
// InputError; crashes, sanitizer reports, InternalError, other exceptions and huge allocations
// are bugs.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_outcome.h"
#include "vrf/io/vtk_legacy_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  vrf::fuzz::expectResultOrInputError([&] {
    bool binary = false;
    (void)vrf::io::parseVtkLegacy(bytes, "fuzz.vtk", &binary, vrf::fuzz::kFuzzMemoryBudget);
  });
  return 0;
}
