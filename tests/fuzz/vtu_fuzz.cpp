// libFuzzer target for the .vtu reader: any input must give a mesh or an InputError, never a
// crash, a sanitizer report, an InternalError or a huge allocation. Seed it with tests/data/vtu
// and tests/corpus.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_outcome.h"
#include "vrf/io/vtu_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  vrf::fuzz::expectResultOrInputError([&] { (void)vrf::io::parseVtu(bytes, "fuzz.vtu", vrf::fuzz::kFuzzMemoryBudget); });
  return 0;
}
