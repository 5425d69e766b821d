#pragma once
/// \file VTK cell type codes (vtkCellType.h values) that readers meet, and their names.

#include <cstdint>
#include <string>

namespace vrf::mesh {

/// The VTK cell types by their numeric codes.
enum class VtkCellType : std::uint8_t {
  Empty = 0,
  Vertex = 1,
  PolyVertex = 2,
  Line = 3,
  PolyLine = 4,
  Triangle = 5,
  TriangleStrip = 6,
  Polygon = 7,
  Pixel = 8,
  Quad = 9,
  Tetra = 10,
  Voxel = 11,
  Hexahedron = 12,
  Wedge = 13,
  Pyramid = 14,
  PentagonalPrism = 15,
  HexagonalPrism = 16,
  QuadraticHexahedron = 25,
  TriquadraticHexahedron = 29,
  Polyhedron = 42,
  LagrangeHexahedron = 72,
};

/// "VTK_HEXAHEDRON", "VTK_TETRA", ..., or "VTK cell type <code>" for codes without a name here.
std::string vtkCellTypeName(int code);

/// Number of nodes a fixed-size cell type has, or -1 for variable-size types and unknown codes.
int vtkCellNodeCount(int code);

}  // namespace vrf::mesh
