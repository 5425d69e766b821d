// libFuzzer target for the VTK legacy reader: any input must either parse or throw a vrf::Error;
// crashes, sanitizer reports, other exceptions and huge allocations are bugs.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "vrf/core/error.h"
#include "vrf/io/vtk_legacy_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    bool binary = false;
    const vrf::mesh::HexMesh mesh = vrf::io::parseVtkLegacy(bytes, "fuzz.vtk", &binary);
    (void)mesh;
  } catch (const vrf::Error&) {
    // Rejected input: the expected outcome for most mutations.
  }
  return 0;
}
