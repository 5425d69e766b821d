// libFuzzer target for the EnSight Gold reader: any input must give a result or an InputError,
// never a crash, a sanitizer report, an InternalError or a huge allocation. The first byte picks
// what the rest is ('0' + n, so seeds stay readable):
//   n % 4 == 0  a geometry file (C Binary or ASCII), merged into a mesh when it parses;
//   n % 4 == 1  a .case text: every file it names for every step must stay in its folder;
//   n % 4 == 2  an ASCII variable file, read as each variable kind against a fixed geometry;
//   n % 4 == 3  the same for a C Binary variable file.
// Seeds: tests/fuzz/seeds/ensight/.
#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_outcome.h"
#include "vrf/io/ensight_case.h"
#include "vrf/io/ensight_reader.h"

namespace {

using vrf::io::EnsightVariableKind;

/// Two parts: a unit cube (hexa8) and its floor (quad4), both encodings.
std::string asciiGeometry() {
  return "fuzz\ngeometry\nnode id assign\nelement id assign\n"
         "part\n1\ncube\ncoordinates\n8\n0\n1\n1\n0\n0\n1\n1\n0\n0\n0\n1\n1\n0\n0\n1\n1\n0\n0\n0\n0\n1\n1\n1\n1\n"
         "hexa8\n1\n1 2 3 4 5 6 7 8\n"
         "part\n2\nfloor\ncoordinates\n4\n0\n1\n1\n0\n0\n0\n1\n1\n0\n0\n0\n0\nquad4\n1\n1 2 3 4\n";
}

std::string binaryGeometry() {
  std::string bytes;
  const auto text = [&](std::string_view s) {
    std::string record(s);
    record.resize(80, '\0');
    bytes += record;
  };
  const auto word = [&](std::uint32_t w) {
    for (int b = 0; b < 4; ++b) bytes += static_cast<char>((w >> (8 * b)) & 0xffu);
  };
  const auto floats = [&](std::initializer_list<float> values) {
    for (float v : values) word(std::bit_cast<std::uint32_t>(v));
  };
  for (const char* s : {"C Binary", "fuzz", "geometry", "node id off", "element id off", "part"}) text(s);
  word(1);
  text("cube");
  text("coordinates");
  word(8);
  floats({0, 1, 1, 0, 0, 1, 1, 0, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 1, 1});
  text("hexa8");
  word(1);
  for (std::uint32_t n = 1; n <= 8; ++n) word(n);
  text("part");
  word(2);
  text("floor");
  text("coordinates");
  word(4);
  floats({0, 1, 1, 0, 0, 0, 1, 1, 0, 0, 0, 0});
  text("quad4");
  word(1);
  for (std::uint32_t n = 1; n <= 4; ++n) word(n);
  return bytes;
}

void readVariable(std::string_view bytes, const std::string& geometryBytes) {
  for (EnsightVariableKind kind : {EnsightVariableKind::ScalarPerNode, EnsightVariableKind::VectorPerNode,
                                   EnsightVariableKind::ScalarPerElement, EnsightVariableKind::VectorPerElement})
    vrf::fuzz::expectResultOrInputError([&] {
      vrf::io::MemoryEstimate memory(vrf::fuzz::kFuzzMemoryBudget, "fuzz.geo");
      vrf::io::EnsightGeometry geometry = vrf::io::parseEnsightGeometry(geometryBytes, "fuzz.geo", memory);
      vrf::io::parseEnsightVariable(bytes, "fuzz.var", kind, "v", geometry, memory);
      (void)vrf::io::mergeEnsightPieces(std::move(geometry), "fuzz.case");
    });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch ((data[0] - '0') % 4) {
    case 0:
      vrf::fuzz::expectResultOrInputError([&] {
        vrf::io::MemoryEstimate memory(vrf::fuzz::kFuzzMemoryBudget, "fuzz.geo");
        (void)vrf::io::mergeEnsightPieces(vrf::io::parseEnsightGeometry(bytes, "fuzz.geo", memory), "fuzz.case");
      });
      break;
    case 1: {
      const std::filesystem::path casePath = "fuzz/set/x.case";
      vrf::fuzz::expectResultOrInputError([&] {
        const vrf::io::EnsightCase parsed = vrf::io::parseEnsightCase(bytes, casePath, false);
        // At most a few steps: a case may list thousands, each one a file to resolve.
        const std::uint64_t steps = parsed.stepCount();
        if (steps == 0 || parsed.stepTimes().size() != steps) std::abort();
        for (std::uint64_t step = 0; step < std::min<std::uint64_t>(steps, 4); ++step) {
          std::vector<std::filesystem::path> files{parsed.geometryPath(step)};
          for (const vrf::io::EnsightVariable& v : parsed.variables) files.push_back(parsed.variablePath(v, step));
          for (const std::filesystem::path& file : files) {
            // A file outside the case's folder got through: the confinement is broken.
            const auto relative = file.lexically_relative(casePath.parent_path());
            if (relative.empty() || *relative.begin() == "..") std::abort();
          }
        }
      });
      break;
    }
    case 2: {
      static const std::string geometry = asciiGeometry();
      readVariable(bytes, geometry);
      break;
    }
    default: {
      static const std::string geometry = binaryGeometry();
      readVariable(bytes, geometry);
      break;
    }
  }
  return 0;
}
