// The subdivision of higher-order hexahedra alone (mesh/higher_order_hex.h), through MeshBuilder
// as the readers use it. The node order tables are VTK 9.2's (ParaView 5.11's pvpython printed
// vtkLagrangeHexahedron::GetParametricCoords and vtkQuadraticHexahedron's and
// vtkTriQuadraticHexahedron's), not vrf's.

#include "vrf/mesh/higher_order_hex.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "support/error_capture.h"
#include "vrf/accel/face_topology.h"
#include "vrf/mesh/mesh_builder.h"
#include "vrf/mesh/mesh_validation.h"
#include "vrf/mesh/node_merge.h"

namespace vrf::mesh {
namespace {

using Ijk = std::array<int, 3>;

/// VTK's parametric coordinates × 2 of VTK_TRIQUADRATIC_HEXAHEDRON's 27 nodes (the first 20 are
/// VTK_QUADRATIC_HEXAHEDRON's, the 27 also the order-2 VTK_LAGRANGE_HEXAHEDRON's).
const std::vector<Ijk> kVtkOrder2{
    {0, 0, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {0, 0, 2}, {2, 0, 2}, {2, 2, 2}, {0, 2, 2}, {1, 0, 0},
    {2, 1, 0}, {1, 2, 0}, {0, 1, 0}, {1, 0, 2}, {2, 1, 2}, {1, 2, 2}, {0, 1, 2}, {0, 0, 1}, {2, 0, 1},
    {2, 2, 1}, {0, 2, 1}, {0, 1, 1}, {2, 1, 1}, {1, 0, 1}, {1, 2, 1}, {1, 1, 0}, {1, 1, 2}, {1, 1, 1}};

/// VTK's parametric coordinates × 3 of the order-3 VTK_LAGRANGE_HEXAHEDRON's 64 nodes.
const std::vector<Ijk> kVtkOrder3{
    {0, 0, 0}, {3, 0, 0}, {3, 3, 0}, {0, 3, 0}, {0, 0, 3}, {3, 0, 3}, {3, 3, 3}, {0, 3, 3}, {1, 0, 0},
    {2, 0, 0}, {3, 1, 0}, {3, 2, 0}, {1, 3, 0}, {2, 3, 0}, {0, 1, 0}, {0, 2, 0}, {1, 0, 3}, {2, 0, 3},
    {3, 1, 3}, {3, 2, 3}, {1, 3, 3}, {2, 3, 3}, {0, 1, 3}, {0, 2, 3}, {0, 0, 1}, {0, 0, 2}, {3, 0, 1},
    {3, 0, 2}, {3, 3, 1}, {3, 3, 2}, {0, 3, 1}, {0, 3, 2}, {0, 1, 1}, {0, 2, 1}, {0, 1, 2}, {0, 2, 2},
    {3, 1, 1}, {3, 2, 1}, {3, 1, 2}, {3, 2, 2}, {1, 0, 1}, {2, 0, 1}, {1, 0, 2}, {2, 0, 2}, {1, 3, 1},
    {2, 3, 1}, {1, 3, 2}, {2, 3, 2}, {1, 1, 0}, {2, 1, 0}, {1, 2, 0}, {2, 2, 0}, {1, 1, 3}, {2, 1, 3},
    {1, 2, 3}, {2, 2, 3}, {1, 1, 1}, {2, 1, 1}, {1, 2, 1}, {2, 2, 1}, {1, 1, 2}, {2, 1, 2}, {1, 2, 2},
    {2, 2, 2}};

TEST(HigherOrderHex, PointIndexIsVtksNodeOrder) {
  for (std::size_t n = 0; n < kVtkOrder2.size(); ++n)
    EXPECT_EQ(lagrangeHexPointIndex(kVtkOrder2[n][0], kVtkOrder2[n][1], kVtkOrder2[n][2], {2, 2, 2}), n);
  for (std::size_t n = 0; n < kVtkOrder3.size(); ++n)
    EXPECT_EQ(lagrangeHexPointIndex(kVtkOrder3[n][0], kVtkOrder3[n][1], kVtkOrder3[n][2], {3, 3, 3}), n);
  // Anisotropic orders: every lattice node gets its own index in [0, nodes).
  const Ijk order{2, 3, 1};
  std::set<std::size_t> seen;
  for (int k = 0; k <= order[2]; ++k)
    for (int j = 0; j <= order[1]; ++j)
      for (int i = 0; i <= order[0]; ++i) seen.insert(lagrangeHexPointIndex(i, j, k, order));
  EXPECT_EQ(seen.size(), 24u);
  EXPECT_EQ(*seen.rbegin(), 23u);
}

using Map = std::function<Vec3d(double, double, double)>;

/// Points of one cell whose VTK node n sits at map(ijk_n / order).
std::vector<Vec3f> cellPoints(const std::vector<Ijk>& table, std::size_t nodes, double order, const Map& map) {
  std::vector<Vec3f> points;
  for (std::size_t n = 0; n < nodes; ++n)
    points.push_back(map(table[n][0] / order, table[n][1] / order, table[n][2] / order).cast<float>());
  return points;
}

std::vector<std::int64_t> iota(std::size_t count, std::int64_t first = 0) {
  std::vector<std::int64_t> ids(count);
  for (std::size_t i = 0; i < count; ++i) ids[i] = first + static_cast<std::int64_t>(i);
  return ids;
}

/// A curved map of the unit cube (not affine: faces bulge, edges bend).
Vec3d curved(double r, double s, double t) { return {r + 0.2 * s * t, s + 0.1 * r * r, t + 0.15 * r * s}; }

void expectNear(const Vec3f& actual, const Vec3d& expected, const std::string& what) {
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(actual[a], expected[a], 1e-6) << what << " axis " << a;
}

TEST(HigherOrderHex, TriquadraticBecomesEightHexahedraThroughItsNodes) {
  MeshBuilder builder("tq.vtu");
  builder.setPoints(cellPoints(kVtkOrder2, 27, 2.0, curved));
  builder.addCell(0, 29, iota(27));
  const HexMesh mesh = builder.finish();
  ASSERT_EQ(mesh.cellCount(), 8u);
  EXPECT_EQ(mesh.nodeCount(), 27u);  // no node is created
  EXPECT_EQ(mesh.subdivided.triquadratic, 1u);
  EXPECT_EQ(mesh.subdivided.childCells, 8u);
  // Child (a, b, c), i fastest: its corner n at lattice (a, b, c) + kHexCorner[n].
  for (int c = 0; c < 2; ++c)
    for (int b = 0; b < 2; ++b)
      for (int a = 0; a < 2; ++a) {
        const Hex& child = mesh.cells[static_cast<std::size_t>(a + 2 * b + 4 * c)];
        for (std::size_t n = 0; n < 8; ++n)
          expectNear(mesh.points[child[n]],
                     curved((a + kHexCorner[n][0]) / 2.0, (b + kHexCorner[n][1]) / 2.0, (c + kHexCorner[n][2]) / 2.0),
                     "child " + std::to_string(a) + std::to_string(b) + std::to_string(c) + " corner " +
                         std::to_string(n));
      }
  EXPECT_TRUE(validateMesh(mesh).clean());
}

TEST(HigherOrderHex, LagrangeOrderThreeBecomes27Hexahedra) {
  MeshBuilder builder("lagrange.vtu");
  builder.setPoints(cellPoints(kVtkOrder3, 64, 3.0, curved));
  builder.addCell(0, 72, iota(64));
  const HexMesh mesh = builder.finish();
  ASSERT_EQ(mesh.cellCount(), 27u);
  EXPECT_EQ(mesh.subdivided.lagrange, 1u);
  const Hex& last = mesh.cells[26];  // child (2, 2, 2): corner 0 at lattice (2, 2, 2)
  expectNear(mesh.points[last[0]], curved(2 / 3.0, 2 / 3.0, 2 / 3.0), "child 26 corner 0");
  expectNear(mesh.points[last[6]], curved(1, 1, 1), "child 26 corner 6");
  const Hex& second = mesh.cells[1];  // child (1, 0, 0)
  expectNear(mesh.points[second[2]], curved(2 / 3.0, 1 / 3.0, 0), "child 1 corner 2");
  EXPECT_TRUE(validateMesh(mesh).clean());
}

/// VTK_QUADRATIC_HEXAHEDRON nodes of a face (corners, then mid-edge nodes) and of the body.
struct SerendipityStencil {
  std::vector<int> corners, middles;
  Ijk centre;
};
const std::vector<SerendipityStencil> kFaces{
    {{0, 3, 7, 4}, {11, 19, 15, 16}, {0, 1, 1}}, {{1, 2, 6, 5}, {9, 18, 13, 17}, {2, 1, 1}},
    {{0, 1, 5, 4}, {8, 17, 12, 16}, {1, 0, 1}},  {{3, 2, 6, 7}, {10, 18, 14, 19}, {1, 2, 1}},
    {{0, 1, 2, 3}, {8, 9, 10, 11}, {1, 1, 0}},   {{4, 5, 6, 7}, {12, 13, 14, 15}, {1, 1, 2}}};

template <class Value>
Value serendipity(const SerendipityStencil& s, const std::function<Value(int)>& at, double middleWeight) {
  Value sum = at(s.corners[0]) * 0.0;
  for (int n : s.corners) sum += -0.25 * at(n);
  for (int n : s.middles) sum += middleWeight * at(n);
  return sum;
}

TEST(HigherOrderHex, QuadraticGetsSerendipityFaceAndBodyCentres) {
  const std::vector<Vec3f> points = cellPoints(kVtkOrder2, 20, 2.0, curved);
  MeshBuilder builder("quadratic.vtu");
  builder.setPoints(points);
  builder.addCell(0, 25, iota(20));
  DataArray scalar{"s", 1, {}};
  for (const Vec3f& p : points) scalar.values.push_back(p.x() * p.x() * p.y() + p.z());  // cubic: not exact
  builder.pointData().add(scalar);
  const HexMesh mesh = builder.finish();
  ASSERT_EQ(mesh.cellCount(), 8u);
  ASSERT_EQ(mesh.nodeCount(), 27u);  // six face centres and the body centre
  EXPECT_EQ(mesh.subdivided.quadratic, 1u);
  // Lattice node (i, j, k) is a corner of the child that holds it: find it through child corners.
  const auto nodeAt = [&](const Ijk& ijk) {
    const int a = ijk[0] == 2 ? 1 : 0, b = ijk[1] == 2 ? 1 : 0, c = ijk[2] == 2 ? 1 : 0;
    const Hex& child = mesh.cells[static_cast<std::size_t>(a + 2 * b + 4 * c)];
    for (std::size_t n = 0; n < 8; ++n)
      if (a + kHexCorner[n][0] == ijk[0] && b + kHexCorner[n][1] == ijk[1] && c + kHexCorner[n][2] == ijk[2])
        return child[n];
    ADD_FAILURE() << "no child corner at the lattice node";
    return NodeId{0};
  };
  const std::function<Vec3d(int)> position = [&](int n) { return points[static_cast<std::size_t>(n)].cast<double>(); };
  const std::function<double(int)> value = [&](int n) { return static_cast<double>(scalar.values[static_cast<std::size_t>(n)]); };
  const DataArray& s = *mesh.pointData.find("s");
  for (const SerendipityStencil& face : kFaces) {
    const NodeId node = nodeAt(face.centre);
    EXPECT_GE(node, 20u);
    expectNear(mesh.points[node], serendipity(face, position, 0.5), "face centre");
    // The map is quadratic in (r, s, t), inside the serendipity space: the centre is on it.
    expectNear(mesh.points[node], curved(face.centre[0] / 2.0, face.centre[1] / 2.0, face.centre[2] / 2.0),
               "face centre on the map");
    EXPECT_NEAR(s.values[node], serendipity(face, value, 0.5), 1e-6);
  }
  SerendipityStencil body{{0, 1, 2, 3, 4, 5, 6, 7}, {8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19}, {1, 1, 1}};
  const NodeId centre = nodeAt(body.centre);
  expectNear(mesh.points[centre], serendipity(body, position, 0.25), "body centre");
  expectNear(mesh.points[centre], curved(0.5, 0.5, 0.5), "body centre on the map");
  EXPECT_NEAR(s.values[centre], serendipity(body, value, 0.25), 1e-6);
  EXPECT_TRUE(validateMesh(mesh).clean());
}

/// Two quadratic cells side by side on the unit map, x in [0, 1] and [1, 2], sharing their
/// x = 1 face; node ids of the second offset by `offset`, its shared nodes those of the first.
struct QuadraticPair {
  std::vector<Vec3f> points;
  std::vector<std::int64_t> first, second;
};

QuadraticPair quadraticPair() {
  QuadraticPair pair;
  std::map<std::array<int, 3>, std::int64_t> ids;
  const auto add = [&](int x0, std::vector<std::int64_t>& cell) {
    for (std::size_t n = 0; n < 20; ++n) {
      const std::array<int, 3> key{x0 * 2 + kVtkOrder2[n][0], kVtkOrder2[n][1], kVtkOrder2[n][2]};
      auto [it, inserted] = ids.emplace(key, static_cast<std::int64_t>(pair.points.size()));
      if (inserted) pair.points.push_back(curved(key[0] / 2.0, key[1] / 2.0, key[2] / 2.0).cast<float>());
      cell.push_back(it->second);
    }
  };
  add(0, pair.first);
  add(1, pair.second);
  return pair;
}

TEST(HigherOrderHex, AdjacentQuadraticCellsShareTheirFaceCentre) {
  const QuadraticPair pair = quadraticPair();
  ASSERT_EQ(pair.points.size(), 32u);
  MeshBuilder builder("pair.vtu");
  builder.setPoints(pair.points);
  builder.addCell(0, 25, pair.first);
  builder.addCell(1, 25, pair.second);
  const HexMesh mesh = builder.finish();
  EXPECT_EQ(mesh.cellCount(), 16u);
  EXPECT_EQ(mesh.nodeCount(), 32u + 11u + 2u);  // 11 distinct face centres, 2 body centres
  const accel::FaceTopology faces(mesh);
  // 12 faces inside each cell, 4 on the shared face.
  EXPECT_EQ(faces.interiorFaceCount(), 28u);
  EXPECT_EQ(faces.boundaryFaces().size(), 16u * 6u - 2u * 28u);
  // Child (1, 0, 0) of the first cell meets child (0, 0, 0) of the second across its x+ face.
  EXPECT_EQ(faces.neighbour(1, 1), 8u);
  EXPECT_TRUE(validateMesh(mesh).clean());
}

TEST(HigherOrderHex, PiecesWithGlobalIdsMergeTheirNewFaceCentres) {
  // The pair as two pieces (as two ranks or a .pvtu's pieces hold it), tied by GlobalNodeIds.
  const QuadraticPair pair = quadraticPair();
  std::vector<HexMesh> pieces;
  for (const auto* cell : {&pair.first, &pair.second}) {
    MeshBuilder builder("piece.vtu");
    std::vector<Vec3f> points;
    std::vector<std::int64_t> local, global;
    for (std::int64_t id : *cell) {
      local.push_back(static_cast<std::int64_t>(points.size()));
      points.push_back(pair.points[static_cast<std::size_t>(id)]);
      global.push_back(1000 + id);
    }
    builder.setPoints(points);
    builder.globalNodeIds() = global;
    builder.addCell(0, 25, local);
    pieces.push_back(builder.finish());
    EXPECT_EQ(pieces.back().globalNodeIds.size(), 27u);
    EXPECT_LT(pieces.back().globalNodeIds[20], 0);  // created nodes: negative ids
  }
  const HexMesh merged = mergeSharedNodes(std::move(pieces), "pair.pvtu");
  EXPECT_EQ(merged.nodeCount(), 45u);  // as the one-piece mesh: the shared face centre merged
  EXPECT_EQ(merged.subdivided.quadratic, 2u);
  EXPECT_EQ(accel::FaceTopology(merged).interiorFaceCount(), 28u);
}

TEST(HigherOrderHex, CellValuesFollowTheirCellsInFileOrder) {
  // A hexahedron, a triquadratic cell, a hexahedron: cell values 1, 2, 3 become 1, 2 x 8, 3.
  std::vector<Vec3f> points = cellPoints(kVtkOrder2, 27, 2.0, curved);
  MeshBuilder builder("mixed.vtu");
  builder.setPoints(points);
  builder.addCell(0, 12, std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7});
  builder.addCell(1, 29, iota(27));
  builder.addCell(2, 12, std::vector<std::int64_t>{0, 1, 2, 3, 4, 5, 6, 7});
  builder.cellData().add({"c", 2, {1, 10, 2, 20, 3, 30}});
  const HexMesh mesh = builder.finish();
  ASSERT_EQ(mesh.cellCount(), 10u);
  const DataArray& c = *mesh.cellData.find("c");
  ASSERT_EQ(c.tuples(), 10u);
  EXPECT_EQ(c.at(0, 1), 10.0f);
  for (std::size_t cell = 1; cell <= 8; ++cell) EXPECT_EQ(c.at(cell, 0), 2.0f) << cell;
  EXPECT_EQ(c.at(9, 1), 30.0f);
  EXPECT_EQ(mesh.cells[0], (Hex{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(mesh.cells[9], (Hex{0, 1, 2, 3, 4, 5, 6, 7}));
}

TEST(HigherOrderHex, DegreesArraySetsAnisotropicOrdersAndIsUsedUp) {
  // Orders 2 x 3 x 1: 24 nodes on the lattice (i/2, j/3, k), VTK's order from PointIndexFromIJK.
  const Ijk order{2, 3, 1};
  std::vector<Vec3f> points(24);
  for (int k = 0; k <= 1; ++k)
    for (int j = 0; j <= 3; ++j)
      for (int i = 0; i <= 2; ++i) points[lagrangeHexPointIndex(i, j, k, order)] = curved(i / 2.0, j / 3.0, k).cast<float>();
  MeshBuilder builder("aniso.vtu");
  builder.setPoints(points);
  builder.addCell(0, 72, iota(24));
  builder.cellData().add({"HigherOrderDegrees", 3, {2, 3, 1}});
  const HexMesh mesh = builder.finish();
  ASSERT_EQ(mesh.cellCount(), 6u);
  EXPECT_EQ(mesh.cellData.find("HigherOrderDegrees"), nullptr);
  expectNear(mesh.points[mesh.cells[5][6]], curved(1, 1, 1), "last child, corner 6");
  expectNear(mesh.points[mesh.cells[1][0]], curved(0.5, 0, 0), "child 1, corner 0");
  EXPECT_TRUE(validateMesh(mesh).clean());
}

std::string errorOf(int type, std::size_t nodes, std::vector<float> degrees = {}) {
  MeshBuilder builder("bad.vtu");
  builder.setPoints(std::vector<Vec3f>(64, Vec3f::Zero()));
  return test::inputErrorOf([&] {
    builder.addCell(0, type, iota(nodes));
    if (!degrees.empty()) builder.cellData().add({"HigherOrderDegrees", static_cast<int>(degrees.size()), degrees});
    builder.finish();
  });
}

TEST(HigherOrderHex, RejectsMalformedCells) {
  EXPECT_EQ(errorOf(25, 21), "bad.vtu: cell 0: VTK_QUADRATIC_HEXAHEDRON needs 20 nodes, got 21");
  EXPECT_EQ(errorOf(29, 20), "bad.vtu: cell 0: VTK_TRIQUADRATIC_HEXAHEDRON needs 27 nodes, got 20");
  EXPECT_EQ(errorOf(72, 30),
            "bad.vtu: cell 0: VTK_LAGRANGE_HEXAHEDRON with 30 nodes and no HigherOrderDegrees cell array: "
            "(p+1)^3 nodes are needed for an order p >= 1");
  EXPECT_NE(errorOf(72, 1).find("(p+1)^3 nodes are needed"), std::string::npos);
  EXPECT_EQ(errorOf(72, 24, {2, 3, 2}),
            "bad.vtu: cell 0: VTK_LAGRANGE_HEXAHEDRON of orders 2 x 3 x 2 needs 36 nodes, got 24");
  EXPECT_NE(errorOf(72, 24, {2, 0, 7}).find("is not an integer of at least 1"), std::string::npos);
  EXPECT_NE(errorOf(72, 24, {2.5f, 3, 1}).find("is not an integer of at least 1"), std::string::npos);
  EXPECT_NE(errorOf(72, 24, {2, 3, 1e30f}).find("is not an integer of at least 1"), std::string::npos);
  EXPECT_EQ(errorOf(72, 24, {2, 3}),
            "bad.vtu: cell array 'HigherOrderDegrees': has 2 components and 1 tuples; the orders of higher-order "
            "cells need 3 x 1");
}

}  // namespace
}  // namespace vrf::mesh
