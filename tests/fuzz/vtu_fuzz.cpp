// libFuzzer target for the .vtu reader: any input must give a mesh or a vrf::Error, never a
// crash, a sanitizer report or a huge allocation. Seed it with tests/data/vtu and tests/corpus.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "vrf/core/error.h"
#include "vrf/io/vtu_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const std::string_view bytes(reinterpret_cast<const char*>(data), size);
    (void)vrf::io::parseVtu(bytes, "fuzz.vtu");
  } catch (const vrf::Error&) {
  }
  return 0;
}
