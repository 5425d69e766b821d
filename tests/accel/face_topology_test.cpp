#include "vrf/accel/face_topology.h"

#include <gtest/gtest.h>

#include <chrono>

#include "vrf/accel/hex_intersect.h"
#include "vrf/core/error.h"

namespace vrf::accel {
namespace {

/// An nx x ny x nz grid of unit cubes, nodes numbered x fastest; optionally periodic in x.
mesh::HexMesh gridMesh(int nx, int ny, int nz, bool periodicX = false) {
  mesh::HexMesh m;
  const int px = periodicX ? nx : nx + 1;
  auto node = [&](int i, int j, int k) {
    return static_cast<mesh::NodeId>((i % px) + px * (j + (ny + 1) * k));
  };
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i < px; ++i)
        m.points.emplace_back(static_cast<float>(i), static_cast<float>(j), static_cast<float>(k));
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        mesh::Hex h{};
        for (int c = 0; c < 8; ++c) {
          const auto& o = mesh::kHexCorner[c];
          h[c] = node(i + o[0], j + o[1], k + o[2]);
        }
        m.cells.push_back(h);
      }
  return m;
}

mesh::CellId cellIndex(int i, int j, int k, int nx, int ny) {
  return static_cast<mesh::CellId>(i + nx * (j + ny * k));
}

TEST(FaceTopology, GridCountsAndFaceNumbering) {
  const int nx = 3, ny = 4, nz = 5;
  const mesh::HexMesh m = gridMesh(nx, ny, nz);
  const FaceTopology topology(m);
  EXPECT_EQ(topology.boundaryFaces().size(), 2u * (nx * ny + ny * nz + nz * nx));
  EXPECT_EQ(topology.interiorFaceCount(),
            std::size_t((nx - 1) * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1)));
  // Face f of kHexFaces is x-, x+, y-, y+, z-, z+; the neighbour sees the same face as f ^ 1.
  const int step[6][3] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (unsigned f = 0; f < 6; ++f) {
          const int a = i + step[f][0], b = j + step[f][1], c = k + step[f][2];
          const mesh::CellId cell = cellIndex(i, j, k, nx, ny);
          if (a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz) {
            EXPECT_EQ(topology.neighbour(cell, f), kNoCell);
          } else {
            EXPECT_EQ(topology.neighbour(cell, f), cellIndex(a, b, c, nx, ny));
            EXPECT_EQ(topology.neighbourFace(cell, f), f ^ 1u);
          }
        }
}

TEST(FaceTopology, PeriodicDirectionHasNoBoundary) {
  const int nx = 6, ny = 2, nz = 2;
  const FaceTopology topology(gridMesh(nx, ny, nz, true));
  EXPECT_EQ(topology.boundaryFaces().size(), 2u * (ny * nz * 0 + ny * nx + nz * nx));
  EXPECT_EQ(topology.neighbour(cellIndex(nx - 1, 1, 1, nx, ny), 1), cellIndex(0, 1, 1, nx, ny));
  EXPECT_EQ(topology.neighbourFace(cellIndex(nx - 1, 1, 1, nx, ny), 1), 0u);
}

TEST(FaceTopology, FaceSharedByThreeCellsIsRejected) {
  mesh::HexMesh m = gridMesh(2, 1, 1);
  m.cells.push_back(m.cells[0]);  // a duplicate cell: its faces are shared three ways
  try {
    FaceTopology topology(m);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("face shared by more than two cells"), std::string::npos);
    EXPECT_EQ(std::string(e.what()).rfind("mesh: cell ", 0), 0u) << e.what();
  }
}

TEST(FaceTopology, FacesOfUnitCubeAreOutwardCounterClockwise) {
  const mesh::HexMesh m = gridMesh(1, 1, 1);
  const Vec3d outward[6] = {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}};
  for (unsigned f = 0; f < 6; ++f) {
    const auto& q = kHexFaces[f];
    const mesh::Hex& h = m.cells[0];
    const Vec3d a = m.points[h[q[0]]].cast<double>(), b = m.points[h[q[1]]].cast<double>(),
                c = m.points[h[q[2]]].cast<double>();
    EXPECT_EQ((b - a).cross(c - a), outward[f]) << "face " << f;
  }
}

}  // namespace
TEST(FaceTopology, ManyCopiesOfOneHexAreRejectedInLinearithmicTime) {
  // Issue 13: one hex repeated 32,000 times put 96,000 faces in one bucket; comparing them pairwise
  // took 104 s before the error. Sorted runs take milliseconds.
  mesh::HexMesh m = gridMesh(1, 1, 1);
  const mesh::Hex hex = m.cells[0];
  m.cells.assign(32000, hex);
  const auto start = std::chrono::steady_clock::now();
  try {
    FaceTopology topology(m);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    // The smallest offender is the third copy's face 0: cells 0 and 1 pair, cell 2 is one too many.
    EXPECT_EQ(std::string(e.what()), "mesh: cell 2 face 0: face shared by more than two cells (non-conforming mesh)");
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
}

TEST(FaceTopology, DuplicatePairIsMatchedLikeAnyOtherPair) {
  // Two copies of one hex share all six faces: a legal (if odd) pairing, as before.
  mesh::HexMesh m = gridMesh(1, 1, 1);
  m.cells.push_back(m.cells[0]);
  const FaceTopology topology(m);
  EXPECT_EQ(topology.interiorFaceCount(), 6u);
  for (unsigned face = 0; face < 6; ++face) {
    EXPECT_EQ(topology.neighbour(0, face), 1u);
    EXPECT_EQ(topology.neighbourFace(0, face), face);
  }
}

}  // namespace vrf::accel
