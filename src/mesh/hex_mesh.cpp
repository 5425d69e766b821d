#include "vrf/mesh/hex_mesh.h"

namespace vrf::mesh {

Bounds3f HexMesh::bounds() const {
  Bounds3f box;
  for (const Vec3f& p : points) box.extend(p);
  return box;
}

std::size_t HexMesh::memoryBytes() const {
  std::size_t bytes = points.capacity() * sizeof(Vec3f) + cells.capacity() * sizeof(Hex) +
                      globalNodeIds.capacity() * sizeof(std::int64_t);
  for (const FieldSet* set : {&pointData, &cellData})
    for (const DataArray& a : set->arrays()) bytes += a.values.capacity() * sizeof(float);
  return bytes;
}

}  // namespace vrf::mesh
