// libFuzzer target for the collection files (only their parsing, no entry is opened): every input
// goes through the .pvd and the .series parsers (io/time_series.h) and the .vtm block list
// (io/vtm_reader.h), with and without outside files allowed; each must give its entries or an
// InputError, never a crash, a sanitizer report, an InternalError or another exception. Seeded
// with the .pvd, .series and .vtm files of tests/data and tests/fuzz/seeds/time_series.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_outcome.h"
#include "vrf/io/time_series.h"
#include "vrf/io/vtm_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  for (const bool allowOutside : {false, true}) {
    vrf::fuzz::expectResultOrInputError([&] { (void)vrf::io::parseTimeSeries(bytes, "fuzz/c.pvd", allowOutside); });
    vrf::fuzz::expectResultOrInputError([&] { (void)vrf::io::parseTimeSeries(bytes, "fuzz/c.vtu.series", allowOutside); });
    vrf::fuzz::expectResultOrInputError([&] { (void)vrf::io::parseVtmBlockList(bytes, "fuzz/m.vtm", allowOutside); });
  }
  return 0;
}
