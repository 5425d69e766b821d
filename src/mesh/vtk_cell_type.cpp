#include "vrf/mesh/vtk_cell_type.h"

namespace vrf::mesh {

std::string vtkCellTypeName(int code) {
  switch (code) {
    case 0: return "VTK_EMPTY_CELL";
    case 1: return "VTK_VERTEX";
    case 2: return "VTK_POLY_VERTEX";
    case 3: return "VTK_LINE";
    case 4: return "VTK_POLY_LINE";
    case 5: return "VTK_TRIANGLE";
    case 6: return "VTK_TRIANGLE_STRIP";
    case 7: return "VTK_POLYGON";
    case 8: return "VTK_PIXEL";
    case 9: return "VTK_QUAD";
    case 10: return "VTK_TETRA";
    case 11: return "VTK_VOXEL";
    case 12: return "VTK_HEXAHEDRON";
    case 13: return "VTK_WEDGE";
    case 14: return "VTK_PYRAMID";
    case 15: return "VTK_PENTAGONAL_PRISM";
    case 16: return "VTK_HEXAGONAL_PRISM";
    case 21: return "VTK_QUADRATIC_EDGE";
    case 22: return "VTK_QUADRATIC_TRIANGLE";
    case 23: return "VTK_QUADRATIC_QUAD";
    case 24: return "VTK_QUADRATIC_TETRA";
    case 25: return "VTK_QUADRATIC_HEXAHEDRON";
    case 26: return "VTK_QUADRATIC_WEDGE";
    case 27: return "VTK_QUADRATIC_PYRAMID";
    case 29: return "VTK_TRIQUADRATIC_HEXAHEDRON";
    case 42: return "VTK_POLYHEDRON";
    case 72: return "VTK_LAGRANGE_HEXAHEDRON";
    default: return "VTK cell type " + std::to_string(code);
  }
}

int vtkCellNodeCount(int code) {
  switch (code) {
    case 1: return 1;
    case 3: return 2;
    case 5: return 3;
    case 8: case 9: case 10: return 4;
    case 11: case 12: return 8;
    case 13: return 6;
    case 14: return 5;
    case 15: return 10;
    case 16: return 12;
    case 21: return 3;
    case 22: return 6;
    case 23: return 8;
    case 24: return 10;
    case 25: return 20;
    case 26: return 15;
    case 27: return 13;
    case 29: return 27;
    default: return -1;
  }
}

}  // namespace vrf::mesh
