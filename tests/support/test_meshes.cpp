#include "support/test_meshes.h"

#include <array>
#include <numbers>

#include "vrf/gen/generator.h"

namespace vrf::test {

mesh::HexMesh structuredMesh(int nx, int ny, int nz, const ParametricMap& map) {
  mesh::HexMesh m;
  const auto id = [&](int i, int j, int k) { return static_cast<mesh::NodeId>((k * (ny + 1) + j) * (nx + 1) + i); };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) m.points.push_back(map(double(i) / nx, double(j) / ny, double(k) / nz).cast<float>());
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        m.cells.push_back({id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k), id(i, j, k + 1),
                           id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)});
  return m;
}

mesh::HexMesh abcBox(int resolution, double jitter) {
  gen::GenerateOptions g;
  g.flow = "abc";
  g.resolution = std::array<int, 3>{resolution, resolution, resolution};
  g.jitter = jitter;
  mesh::HexMesh m = gen::generateMesh(g);
  for (Vec3f& p : m.points) p = (p / float(std::numbers::pi)) - Vec3f::Ones();
  return m;
}

mesh::HexMesh jitteredShearBox(int n, double jitter, std::uint64_t seed) {
  gen::GenerateOptions g;
  g.flow = "linear";
  g.parameters["J0"] = "0,1,0,0,0,0,0,0,0";
  g.resolution = std::array<int, 3>{n, n, n};
  g.jitter = jitter;
  g.seed = seed;
  return gen::generateMesh(g);
}

}  // namespace vrf::test
