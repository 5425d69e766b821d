// libFuzzer target for the binary PPM decoder (vrf compare reads it by content): any input must give an
// image or an InputError, never a crash, a sanitizer report, an InternalError or a huge allocation.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_outcome.h"
#include "vrf/image/ppm.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  vrf::fuzz::expectResultOrInputError([&] { (void)vrf::image::decodePpm(bytes, "fuzz.ppm"); });
  return 0;
}
