// libFuzzer target for the prepared-data cache (io/prepared_cache.h): any input must decode or
// give an InputError, never a crash, a sanitizer report, an InternalError or a huge allocation.
// Seeds: tests/fuzz/seeds/vrfcache. A mutated header almost always fails its checksum first, so
// each input is also decoded with the header checksum made right again: the section entries'
// checks (counts, offsets, sizes against the file) are then what has to refuse it.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz_outcome.h"
#include "vrf/io/prepared_cache.h"

namespace {

/// CRC-32 (the cache's, zlib's polynomial), bit by bit: independent of the code under test.
std::uint32_t crc32Of(std::string_view bytes) {
  std::uint32_t crc = 0xffffffffu;
  for (const char c : bytes) {
    crc ^= static_cast<unsigned char>(c);
    for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  vrf::fuzz::expectResultOrInputError(
      [&] { (void)vrf::io::decodePreparedCache(bytes, "fuzz.vrfcache", vrf::fuzz::kFuzzMemoryBudget); });
  // Header length at bytes 12..15, its CRC at 16..19 over bytes 24..length.
  if (size < 24) return 0;
  std::string sealed(bytes);
  std::uint32_t length = 0;
  for (int i = 0; i < 4; ++i) length |= std::uint32_t{static_cast<unsigned char>(sealed[12 + i])} << (8 * i);
  if (length < 24 || length > size) return 0;
  const std::uint32_t crc = crc32Of(std::string_view(sealed).substr(24, length - 24));
  for (int i = 0; i < 4; ++i) sealed[16 + i] = static_cast<char>((crc >> (8 * i)) & 0xffu);
  vrf::fuzz::expectResultOrInputError(
      [&] { (void)vrf::io::decodePreparedCache(sealed, "fuzz.vrfcache", vrf::fuzz::kFuzzMemoryBudget); });
  return 0;
}
