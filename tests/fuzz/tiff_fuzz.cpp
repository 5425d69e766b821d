// libFuzzer target for the TIFF decoder (vrf compare reads it by content): any input must give an
// image or an InputError, never a crash, a sanitizer report, an InternalError or a huge allocation.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_outcome.h"
#include "vrf/image/tiff.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  vrf::fuzz::expectResultOrInputError([&] { (void)vrf::image::decodeTiff(bytes, "fuzz.tiff"); });
  return 0;
}
