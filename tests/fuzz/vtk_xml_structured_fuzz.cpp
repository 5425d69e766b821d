// libFuzzer target for the VTK XML structured readers (.vts, .vtr, .vti: one parser, the type
// read from the file): any input must give a mesh or an InputError, never a crash, a sanitizer
// report, an InternalError or a huge allocation. Seeded with tests/data/real/structured.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_outcome.h"
#include "vrf/io/vtk_xml_structured_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  vrf::fuzz::expectResultOrInputError(
      [&] { (void)vrf::io::parseVtkXmlStructured(bytes, "fuzz.vts", vrf::fuzz::kFuzzMemoryBudget); });
  return 0;
}
