#include "vrf/mesh/mesh_builder.h"

#include "vrf/core/error.h"
#include "vrf/mesh/vtk_cell_type.h"

namespace vrf::mesh {

MeshBuilder::MeshBuilder(std::string source) : source_(std::move(source)) {}

void MeshBuilder::setPoints(std::vector<Vec3f> points) {
  if (points.size() > kMaxNodes)
    throwInputError(source_, "points",
                    std::to_string(points.size()) + " nodes exceed the 32-bit limit of " +
                        std::to_string(kMaxNodes) + "; split the mesh into pieces (.pvtu)");
  mesh_.points = std::move(points);
}

void MeshBuilder::reserveCells(std::uint64_t cells) {
  if (cells > kMaxCells)
    throwInputError(source_, "cells",
                    std::to_string(cells) + " cells exceed the 32-bit limit of " +
                        std::to_string(kMaxCells) + "; split the mesh into pieces (.pvtu)");
  mesh_.cells.reserve(static_cast<std::size_t>(cells));
}

void MeshBuilder::setHexahedra(std::vector<Hex> cells) {
  reserveCells(cells.size());
  cellsSeen_ = cells.size();
  mesh_.cells = std::move(cells);
}

void MeshBuilder::addCell(std::uint64_t cellIndex, int vtkType, std::span<const std::int64_t> nodeIds) {
  ++cellsSeen_;
  if (cellsSeen_ > kMaxCells)
    throwInputError(source_, "cells", "more than " + std::to_string(kMaxCells) + " cells (32-bit limit)");
  const bool isHex = vtkType == static_cast<int>(VtkCellType::Hexahedron);
  const bool isVoxel = vtkType == static_cast<int>(VtkCellType::Voxel);
  const int expected = vtkCellNodeCount(vtkType);
  const auto place = [&] { return "cell " + std::to_string(cellIndex); };
  if (expected >= 0 && static_cast<std::size_t>(expected) != nodeIds.size())
    throwInputError(source_, place(),
                    vtkCellTypeName(vtkType) + " needs " + std::to_string(expected) + " nodes, got " +
                        std::to_string(nodeIds.size()));
  const auto nodeCount = static_cast<std::int64_t>(mesh_.points.size());
  for (std::int64_t id : nodeIds)
    if (id < 0 || id >= nodeCount)
      throwInputError(source_, place(),
                      "node id " + std::to_string(id) + " out of range [0, " + std::to_string(nodeCount) + ")");
  if (isHigherOrderHex(vtkType)) {
    higherOrder_.cells.push_back({cellIndex, vtkType, mesh_.cells.size(), higherOrder_.nodes.size(), nodeIds.size()});
    for (std::int64_t id : nodeIds) higherOrder_.nodes.push_back(static_cast<NodeId>(id));
    return;
  }
  if (!isHex && !isVoxel) {
    ++unsupported_[vtkType];
    return;
  }
  if (isVoxel) ++mesh_.voxelsConverted;
  Hex hex{};
  for (std::size_t i = 0; i < 8; ++i) {
    const std::size_t slot = isVoxel ? static_cast<std::size_t>(kVoxelToHex[i]) : i;
    hex[slot] = static_cast<NodeId>(nodeIds[i]);
  }
  mesh_.cells.push_back(hex);
}

HexMesh MeshBuilder::finish() {
  if (!unsupported_.empty()) {
    std::string counts;
    std::uint64_t total = 0;
    for (const auto& [type, count] : unsupported_) {
      if (!counts.empty()) counts += ", ";
      counts += std::to_string(count) + " " + vtkCellTypeName(type);
      total += count;
    }
    throwInputError(source_, "cells",
                    std::to_string(total) + " of " + std::to_string(cellsSeen_) +
                        " cells are not hexahedra (" + counts + ", " +
                        std::to_string(mesh_.cells.size()) + " VTK_HEXAHEDRON/VTK_VOXEL" +
                        (higherOrder_.empty() ? std::string()
                                              : ", " + std::to_string(higherOrder_.cells.size()) + " higher-order hexahedra") +
                        "); vrf renders hexahedral meshes only");
  }
  for (const DataArray& a : mesh_.pointData.arrays())
    if (a.components <= 0 || a.values.size() != mesh_.points.size() * static_cast<std::size_t>(a.components))
      throwInputError(source_, "point array '" + a.name + "'",
                      "has " + std::to_string(a.tuples()) + " tuples for " +
                          std::to_string(mesh_.points.size()) + " points");
  for (const DataArray& a : mesh_.cellData.arrays())
    if (a.components <= 0 || a.values.size() != cellsSeen_ * static_cast<std::size_t>(a.components))
      throwInputError(source_, "cell array '" + a.name + "'",
                      "has " + std::to_string(a.tuples()) + " tuples for " + std::to_string(cellsSeen_) + " cells");
  if (!mesh_.globalNodeIds.empty() && mesh_.globalNodeIds.size() != mesh_.points.size())
    throwInputError(source_, "GlobalNodeIds",
                    "has " + std::to_string(mesh_.globalNodeIds.size()) + " values for " +
                        std::to_string(mesh_.points.size()) + " points");
  // Every array is known to be whole: the subdivision may read and extend them.
  subdivideHigherOrderHexes(mesh_, higherOrder_, cellsSeen_, source_);
  return std::move(mesh_);
}

}  // namespace vrf::mesh
