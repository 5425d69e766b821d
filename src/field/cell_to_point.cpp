#include "vrf/field/cell_to_point.h"

#include <algorithm>
#include <vector>

#include "vrf/core/error.h"

namespace vrf::field {

mesh::DataArray cellToPoint(const mesh::HexMesh& mesh, const mesh::DataArray& cellArray) {
  const auto components = static_cast<std::size_t>(std::max(cellArray.components, 0));
  if (components == 0 || cellArray.values.size() != mesh.cellCount() * components)
    throw InternalError("cellToPoint: cell array '" + cellArray.name + "' does not have one tuple per cell");
  std::vector<double> sums(mesh.nodeCount() * components, 0.0);
  std::vector<std::uint32_t> uses(mesh.nodeCount(), 0);
  for (std::size_t c = 0; c < mesh.cellCount(); ++c) {
    const mesh::Hex& hex = mesh.cells[c];
    const float* value = cellArray.values.data() + c * components;
    for (std::size_t k = 0; k < hex.size(); ++k) {
      // A degenerate hex may list a node twice; ParaView counts the cell once per node.
      if (std::find(hex.begin(), hex.begin() + static_cast<std::ptrdiff_t>(k), hex[k]) !=
          hex.begin() + static_cast<std::ptrdiff_t>(k))
        continue;
      const std::size_t n = hex[k];
      ++uses[n];
      for (std::size_t i = 0; i < components; ++i) sums[n * components + i] += static_cast<double>(value[i]);
    }
  }
  mesh::DataArray point{cellArray.name, cellArray.components, std::vector<float>(sums.size(), 0.0f),
                        cellArray.sourceType};
  for (std::size_t n = 0; n < uses.size(); ++n) {
    if (uses[n] == 0) continue;
    for (std::size_t i = 0; i < components; ++i)
      point.values[n * components + i] = static_cast<float>(sums[n * components + i] / uses[n]);
  }
  return point;
}

std::optional<std::string> addPointDataFromCells(mesh::HexMesh& mesh, std::string_view name, const std::string& source) {
  if (mesh.pointData.find(name) != nullptr) return std::nullopt;
  const mesh::DataArray* cells = mesh.cellData.find(name);
  if (cells == nullptr) return std::nullopt;
  mesh.pointData.add(cellToPoint(mesh, *cells));
  return source + ": note: '" + std::string(name) +
         "' is cell data only; converted to point data (each node the plain average of the cells around it, as "
         "ParaView's Cell Data to Point Data)";
}

}  // namespace vrf::field
