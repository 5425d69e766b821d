#include "vrf/mesh/submesh.h"

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include "vrf/core/error.h"

namespace vrf::mesh {

HexMesh extractCells(const HexMesh& whole, std::size_t begin, std::size_t end) {
  if (begin > end || end > whole.cells.size())
    throw InternalError("extractCells: range [" + std::to_string(begin) + ", " + std::to_string(end) + ") of " +
                        std::to_string(whole.cells.size()) + " cells");
  constexpr std::uint32_t kUnused = UINT32_MAX;
  HexMesh part;
  std::vector<std::uint32_t> localIndex(whole.nodeCount(), kUnused);
  std::vector<std::size_t> used;
  part.cells.resize(end - begin);
  for (std::size_t c = begin; c < end; ++c)
    for (std::size_t k = 0; k < 8; ++k) {
      const NodeId n = whole.cells[c][k];
      if (localIndex[n] == kUnused) {
        localIndex[n] = static_cast<std::uint32_t>(used.size());
        used.push_back(n);
      }
      part.cells[c - begin][k] = localIndex[n];
    }
  part.points.resize(used.size());
  part.globalNodeIds.resize(used.size());
  const bool hasIds = !whole.globalNodeIds.empty();
  for (std::size_t i = 0; i < used.size(); ++i) {
    part.points[i] = whole.points[used[i]];
    part.globalNodeIds[i] = hasIds ? whole.globalNodeIds[used[i]] : static_cast<std::int64_t>(used[i]);
  }
  for (const DataArray& array : whole.pointData.arrays()) {
    DataArray copy{array.name, array.components, {}, array.sourceType};
    const auto comps = static_cast<std::size_t>(array.components);
    copy.values.resize(used.size() * comps);
    for (std::size_t i = 0; i < used.size(); ++i)
      std::copy_n(array.values.begin() + static_cast<std::ptrdiff_t>(used[i] * comps), comps,
                  copy.values.begin() + static_cast<std::ptrdiff_t>(i * comps));
    part.pointData.add(std::move(copy));
  }
  for (const DataArray& array : whole.cellData.arrays()) {
    const auto comps = static_cast<std::size_t>(array.components);
    DataArray copy{array.name, array.components,
                   std::vector<float>(array.values.begin() + static_cast<std::ptrdiff_t>(begin * comps),
                                      array.values.begin() + static_cast<std::ptrdiff_t>(end * comps)),
                   array.sourceType};
    part.cellData.add(std::move(copy));
  }
  part.skippedArrays = whole.skippedArrays;
  return part;
}

}  // namespace vrf::mesh
