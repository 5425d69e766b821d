#include "vrf/render/scene_input.h"

#include <chrono>

#include "vrf/io/mesh_reader.h"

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

std::optional<mesh::SpatialOrder> reorderForScene(mesh::HexMesh& mesh, const SceneDesc& scene) {
  // Below a few cells there is nothing to gain and the input order is easier to follow in tests.
  if (scene.mesh.reorder != MeshOrder::Spatial || mesh.cellCount() < 2) return std::nullopt;
  mesh::SpatialOrder order = mesh::computeSpatialOrder(mesh);
  mesh::applySpatialOrder(mesh, order);
  return order;
}

SceneInputMesh loadSceneInput(const SceneDesc& scene, const std::filesystem::path& base,
                              mesh::ValidationPolicy validation) {
  SceneInputMesh input;
  if (!scene.input.generator.empty()) {
    const gen::GenerateOptions g = generatorOptions(scene.input);
    input.source = "generator " + g.flow;
    input.mesh = gen::generateMesh(g);
  } else {
    const std::filesystem::path path = resolveInputPath(base, scene.input.file);
    input.source = path.string();
    io::LoadedMesh loaded = io::readMesh(path, {validation});
    input.mesh = std::move(loaded.mesh);
    input.warnings = std::move(loaded.warnings);
  }
  const auto start = std::chrono::steady_clock::now();
  input.order = reorderForScene(input.mesh, scene);
  input.reorderSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return input;
}

}  // namespace vrf::render
