#include "support/test_meshes.h"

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

}  // namespace vrf::test
