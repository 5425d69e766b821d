#include "vrf/mesh/mesh_builder.h"

#include <gtest/gtest.h>

#include "support/error_capture.h"
#include "vrf/core/error.h"
#include "vrf/mesh/mesh_validation.h"

namespace vrf::mesh {
namespace {

std::vector<Vec3f> unitCubeCorners() {
  std::vector<Vec3f> points;
  for (const auto& c : kHexCorner)
    points.emplace_back(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
  return points;
}

TEST(MeshBuilder, StoresHexahedronNodesInOrder) {
  MeshBuilder builder("cube.vtk");
  builder.setPoints(unitCubeCorners());
  const std::vector<std::int64_t> ids{0, 1, 2, 3, 4, 5, 6, 7};
  builder.addCell(0, 12, ids);
  const HexMesh mesh = builder.finish();
  ASSERT_EQ(mesh.cellCount(), 1u);
  EXPECT_EQ(mesh.cells[0], (Hex{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(mesh.voxelsConverted, 0u);
  EXPECT_DOUBLE_EQ(minScaledCornerJacobian(mesh, 0), 1.0);
}

TEST(MeshBuilder, ReordersVoxelToHexahedron) {
  // Voxel order is x fastest, then y, then z: (0,0,0) (1,0,0) (0,1,0) (1,1,0) (0,0,1) ...
  std::vector<Vec3f> points;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) points.emplace_back(float(x), float(y), float(z));
  MeshBuilder builder("voxel.vtk");
  builder.setPoints(points);
  const std::vector<std::int64_t> ids{0, 1, 2, 3, 4, 5, 6, 7};
  builder.addCell(0, 11, ids);
  const HexMesh mesh = builder.finish();
  EXPECT_EQ(mesh.cells[0], (Hex{0, 1, 3, 2, 4, 5, 7, 6}));
  EXPECT_EQ(mesh.voxelsConverted, 1u);
  for (int i = 0; i < 8; ++i) {
    const Vec3f& p = mesh.points[mesh.cells[0][static_cast<std::size_t>(i)]];
    EXPECT_EQ(p.x(), float(kHexCorner[static_cast<std::size_t>(i)][0]));
    EXPECT_EQ(p.y(), float(kHexCorner[static_cast<std::size_t>(i)][1]));
    EXPECT_EQ(p.z(), float(kHexCorner[static_cast<std::size_t>(i)][2]));
  }
  EXPECT_DOUBLE_EQ(minScaledCornerJacobian(mesh, 0), 1.0);
}

TEST(MeshBuilder, RejectsOutOfRangeAndNegativeIds) {
  MeshBuilder builder("bad.vtk");
  builder.setPoints(unitCubeCorners());
  const std::vector<std::int64_t> tooLarge{0, 1, 2, 3, 4, 5, 6, 8};
  EXPECT_EQ(test::inputErrorOf([&] { builder.addCell(3, 12, tooLarge); }),
            "bad.vtk: cell 3: node id 8 out of range [0, 8)");
  const std::vector<std::int64_t> negative{0, 1, 2, 3, 4, 5, 6, -1};
  EXPECT_EQ(test::inputErrorOf([&] { builder.addCell(4, 12, negative); }),
            "bad.vtk: cell 4: node id -1 out of range [0, 8)");
}

TEST(MeshBuilder, RejectsWrongNodeCount) {
  MeshBuilder builder("bad.vtk");
  builder.setPoints(unitCubeCorners());
  const std::vector<std::int64_t> seven{0, 1, 2, 3, 4, 5, 6};
  EXPECT_EQ(test::inputErrorOf([&] { builder.addCell(0, 12, seven); }),
            "bad.vtk: cell 0: VTK_HEXAHEDRON needs 8 nodes, got 7");
}

TEST(MeshBuilder, RejectsMixedMeshWithCountsPerType) {
  MeshBuilder builder("mixed.vtu");
  builder.setPoints(unitCubeCorners());
  const std::vector<std::int64_t> hex{0, 1, 2, 3, 4, 5, 6, 7};
  const std::vector<std::int64_t> tet{0, 1, 3, 4};
  const std::vector<std::int64_t> wedge{0, 1, 3, 4, 5, 7};
  builder.addCell(0, 12, hex);
  builder.addCell(1, 10, tet);
  builder.addCell(2, 10, tet);
  builder.addCell(3, 13, wedge);
  EXPECT_EQ(test::inputErrorOf([&] { builder.finish(); }),
            "mixed.vtu: cells: 3 of 4 cells are not hexahedra (2 VTK_TETRA, 1 VTK_WEDGE, 1 "
            "VTK_HEXAHEDRON/VTK_VOXEL); vrf renders hexahedral meshes only");
}

TEST(MeshBuilder, RejectsArraysWithWrongTupleCount) {
  MeshBuilder builder("arrays.vtu");
  builder.setPoints(unitCubeCorners());
  const std::vector<std::int64_t> hex{0, 1, 2, 3, 4, 5, 6, 7};
  builder.addCell(0, 12, hex);
  builder.pointData().add(DataArray{"velocity", 3, std::vector<float>(21, 0.0f), ScalarType::Float32});
  EXPECT_EQ(test::inputErrorOf([&] { builder.finish(); }),
            "arrays.vtu: point array 'velocity': has 7 tuples for 8 points");
}

}  // namespace
}  // namespace vrf::mesh
