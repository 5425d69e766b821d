// libFuzzer target for the scene parser: the JSON scene and `--set key=value` overrides. The
// bytes before the first 0x01 are the scene text, each further 0x01-separated part one override.
// Only vrf::InputError is an expected outcome: any other exception (vrf::InternalError, a stray
// nlohmann or std exception) escapes and crashes the fuzzer, as do stack overflows and sanitizer
// reports. Seed it with scenes/*.json.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/render/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = bytes.find('\x01', start);
    parts.emplace_back(bytes.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  const std::string scene = parts.front();
  parts.erase(parts.begin());
  try {
    const vrf::render::SceneDesc parsed = vrf::render::parseScene(scene, "fuzz.json", parts);
    // What a render does next with the text: it is written into the EXR header and re-read.
    (void)vrf::render::parseScene(parsed.sourceText, "fuzz.json");
  } catch (const vrf::InputError&) {
    // Rejected input: the expected outcome for most mutations.
  }
  return 0;
}
