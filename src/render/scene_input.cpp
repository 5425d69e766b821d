#include "vrf/render/scene_input.h"

namespace vrf::render {

gen::GenerateOptions generatorOptions(const InputDesc& input) {
  gen::GenerateOptions g;
  g.flow = input.generator;
  g.parameters = input.parameters;
  g.jitter = input.jitter;
  g.seed = input.seed;
  if (input.resolution.size() == 3) {
    g.resolution = std::array<int, 3>{input.resolution[0], input.resolution[1], input.resolution[2]};
  } else if (input.resolution.size() == 1) {
    const gen::Dataset probe(g);
    g.resolution = gen::parseResolution(std::to_string(input.resolution[0]), probe.flow().domain().resolution);
  }
  return g;
}

std::filesystem::path resolveInputPath(const std::filesystem::path& base, const std::string& file) {
  const std::filesystem::path p(file);
  return p.is_absolute() ? p : base / p;
}

}  // namespace vrf::render
