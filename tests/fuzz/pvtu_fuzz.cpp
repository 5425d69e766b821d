// libFuzzer target for the .pvtu piece list: any input must give a list of pieces confined to the
// .pvtu's folder, each named once, or an InputError. (Reading the pieces is the .vtu target's job.)
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string_view>

#include "fuzz_outcome.h"
#include "vrf/io/pvtu_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::filesystem::path pvtu = "fuzz/set/case.pvtu";
  vrf::fuzz::expectResultOrInputError([&] {
    const auto pieces = vrf::io::parsePvtuPieceList(bytes, pvtu, false);
    std::set<std::filesystem::path> unique;
    for (const std::filesystem::path& piece : pieces) {
      // A piece outside the folder, or listed twice, got through: the confinement is broken.
      const auto relative = piece.lexically_relative(pvtu.parent_path());
      if (relative.empty() || *relative.begin() == ".." || !unique.insert(piece).second) std::abort();
    }
  });
  return 0;
}
