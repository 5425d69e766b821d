#include "vrf/accel/face_topology.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "support/explicit_arena.h"
#include "vrf/accel/hex_intersect.h"
#include "vrf/core/error.h"
#include "vrf/gen/generator.h"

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

/// The table as the serial implementation before issue 15 built it (kept as the reference):
/// faces bucketed by their lowest node, each bucket sorted by (sorted nodes, face index), runs
/// of two paired, a run of three or more an error naming its third face, the smallest such.
struct ReferenceTopology {
  std::vector<mesh::CellId> neighbourCell;
  std::vector<std::uint8_t> neighbourFace;
  std::vector<CellFace> boundary;
  std::size_t interior = 0;
  std::optional<std::string> error;

  explicit ReferenceTopology(const mesh::HexMesh& mesh) {
    const std::size_t faces = mesh.cells.size() * 6;
    neighbourCell.assign(faces, kNoCell);
    neighbourFace.assign(faces, 0);
    auto sortedNodes = [&](std::size_t f) {
      std::array<mesh::NodeId, 4> n{};
      for (unsigned i = 0; i < 4; ++i) n[i] = mesh.cells[f / 6][kHexFaces[f % 6][i]];
      std::sort(n.begin(), n.end());
      return n;
    };
    std::vector<std::vector<std::size_t>> buckets(mesh.points.size());
    for (std::size_t f = 0; f < faces; ++f) buckets[sortedNodes(f)[0]].push_back(f);
    std::uint64_t firstOverShared = ~std::uint64_t{0};
    for (const std::vector<std::size_t>& bucket : buckets) {
      std::vector<std::pair<std::array<mesh::NodeId, 4>, std::size_t>> keyed;
      for (std::size_t f : bucket) keyed.emplace_back(sortedNodes(f), f);
      std::sort(keyed.begin(), keyed.end());
      for (std::size_t i = 0; i < keyed.size();) {
        std::size_t j = i + 1;
        while (j < keyed.size() && keyed[j].first == keyed[i].first) ++j;
        if (j - i == 2) {
          const std::size_t a = keyed[i].second, b = keyed[i + 1].second;
          neighbourCell[a] = static_cast<mesh::CellId>(b / 6);
          neighbourFace[a] = static_cast<std::uint8_t>(b % 6);
          neighbourCell[b] = static_cast<mesh::CellId>(a / 6);
          neighbourFace[b] = static_cast<std::uint8_t>(a % 6);
          ++interior;
        } else if (j - i > 2) {
          firstOverShared = std::min<std::uint64_t>(firstOverShared, keyed[i + 2].second);
        }
        i = j;
      }
    }
    if (firstOverShared != ~std::uint64_t{0}) {
      error = "mesh: cell " + std::to_string(firstOverShared / 6) + " face " + std::to_string(firstOverShared % 6) +
              ": face shared by more than two cells (non-conforming mesh)";
    }
    for (std::size_t f = 0; f < faces; ++f)
      if (neighbourCell[f] == kNoCell) boundary.push_back({static_cast<mesh::CellId>(f / 6), static_cast<std::uint8_t>(f % 6)});
  }
};

/// Builds the table on `threads` threads; the error message instead if it throws.
std::optional<std::string> buildOn(int threads, const mesh::HexMesh& mesh, bool wideEntries,
                                   std::optional<FaceTopology>& out) {
  std::optional<std::string> error;
  test::runInArena(threads, [&] {
    try {
      out.emplace(mesh, FaceTopologyOptions{wideEntries});
    } catch (const InputError& e) {
      error = e.what();
    }
  });
  return error;
}

/// Every neighbour, neighbour face, boundary face (in order) and the interior count of the
/// table equal the reference's, for 1, 2 and 3 threads and both entry widths; or both fail with
/// the same message. Returns the number of interior faces.
std::size_t expectSameAsReference(const mesh::HexMesh& mesh) {
  const ReferenceTopology reference(mesh);
  for (bool wide : {false, true}) {
    for (int threads : {1, 2, 3}) {
      SCOPED_TRACE("threads " + std::to_string(threads) + (wide ? ", 64-bit entries" : ", 32-bit entries"));
      std::optional<FaceTopology> topology;
      const std::optional<std::string> error = buildOn(threads, mesh, wide, topology);
      EXPECT_EQ(error, reference.error);
      if (error || reference.error) continue;
      EXPECT_EQ(topology->interiorFaceCount(), reference.interior);
      std::size_t mismatches = 0;
      for (std::size_t f = 0; f < reference.neighbourCell.size(); ++f) {
        const auto cell = static_cast<mesh::CellId>(f / 6);
        const auto face = static_cast<unsigned>(f % 6);
        if (topology->neighbour(cell, face) != reference.neighbourCell[f]) ++mismatches;
        if (reference.neighbourCell[f] != kNoCell && topology->neighbourFace(cell, face) != reference.neighbourFace[f])
          ++mismatches;
      }
      EXPECT_EQ(mismatches, 0u);
      const std::vector<CellFace>& boundary = topology->boundaryFaces();
      EXPECT_EQ(boundary.size(), reference.boundary.size());
      if (boundary.size() != reference.boundary.size()) continue;
      for (std::size_t i = 0; i < boundary.size(); ++i) {
        EXPECT_EQ(boundary[i].cell, reference.boundary[i].cell) << i;
        EXPECT_EQ(boundary[i].face, reference.boundary[i].face) << i;
      }
    }
  }
  return reference.interior;
}

/// The mesh with its node ids renumbered by a random permutation and its cells shuffled: faces
/// then fall in bins far from their cells' chunks.
mesh::HexMesh shuffled(mesh::HexMesh m, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<mesh::NodeId> renumber(m.points.size());
  std::iota(renumber.begin(), renumber.end(), mesh::NodeId{0});
  std::shuffle(renumber.begin(), renumber.end(), rng);
  std::vector<Vec3f> points(m.points.size());
  for (std::size_t n = 0; n < m.points.size(); ++n) points[renumber[n]] = m.points[n];
  m.points = points;
  for (mesh::Hex& hex : m.cells)
    for (mesh::NodeId& node : hex) node = renumber[node];
  std::shuffle(m.cells.begin(), m.cells.end(), rng);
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

TEST(FaceTopology, StoredTableTakenOverEqualsTheBuiltOneAndKeepsTheChecks) {
  const int nx = 3, ny = 4, nz = 5;
  const mesh::HexMesh m = gridMesh(nx, ny, nz);
  const FaceTopology built(m);
  const std::vector<mesh::CellId> cells = built.neighbourCellArray();
  const std::vector<std::uint8_t> faces = built.neighbourFaceArray();
  const FaceTopology taken =
      FaceTopology::fromStored(m.cells.size(), std::vector<mesh::CellId>(cells), std::vector<std::uint8_t>(faces), "t");
  ASSERT_EQ(taken.boundaryFaces().size(), 2u * (nx * ny + ny * nz + nz * nx));
  EXPECT_EQ(taken.interiorFaceCount(), built.interiorFaceCount());
  for (mesh::CellId c = 0; c < m.cells.size(); ++c)
    for (unsigned f = 0; f < 6; ++f) {
      EXPECT_EQ(taken.neighbour(c, f), built.neighbour(c, f));
      if (built.neighbour(c, f) != kNoCell) {
        EXPECT_EQ(taken.neighbourFace(c, f), built.neighbourFace(c, f));
      }
    }
  // A moved-from topology keeps naming the same arrays (the table is not copied on a move).
  FaceTopology moved = FaceTopology::fromStored(m.cells.size(), std::vector<mesh::CellId>(cells),
                                                std::vector<std::uint8_t>(faces), "t");
  const FaceTopology::FaceWord* where = moved.faceWords().data();
  const FaceTopology target(std::move(moved));
  EXPECT_EQ(target.faceWords().data(), where);
  EXPECT_EQ(target.neighbour(cellIndex(1, 1, 1, nx, ny), 1), cellIndex(2, 1, 1, nx, ny));
  // The same errors as the copying overload: a pairing that is not mutual, a wrong size.
  const auto errorOf = [&](std::vector<mesh::CellId> c, std::vector<std::uint8_t> f, std::size_t count) {
    try {
      (void)FaceTopology::fromStored(count, std::move(c), std::move(f), "f.vrfcache");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::vector<mesh::CellId> broken = cells;
  const std::size_t face = std::size_t{cellIndex(1, 1, 1, nx, ny)} * 6 + 1;
  broken[face] = cellIndex(0, 0, 0, nx, ny);
  EXPECT_EQ(errorOf(broken, faces, m.cells.size()),
            "f.vrfcache: face table: cell " + std::to_string(face / 6) +
                " face 1: names a neighbour that is not a cell of the mesh or does not name it back");
  EXPECT_EQ(errorOf(cells, faces, m.cells.size() + 1),
            "f.vrfcache: face table: has 360 and 360 entries for 61 cells (6 per cell)");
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
TEST(FaceTopology, LargeGridHasAnalyticCountsAndMatchesTheReference) {
  // 40 x 40 x 21 cells: 36,982 nodes in ten bins of 4,096, 33,600 cells in three chunks.
  const int nx = 40, ny = 40, nz = 21;
  const mesh::HexMesh m = gridMesh(nx, ny, nz);
  const std::size_t interior = expectSameAsReference(m);
  EXPECT_EQ(interior, std::size_t((nx - 1) * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1)));
  const FaceTopology topology(m);
  EXPECT_EQ(topology.boundaryFaces().size(), 2u * (nx * ny + ny * nz + nz * nx));
  // Interior cell (5, 7, 9): every neighbour is the grid's, seen through the opposite face.
  const mesh::CellId cell = cellIndex(5, 7, 9, nx, ny);
  EXPECT_EQ(topology.neighbour(cell, 0), cellIndex(4, 7, 9, nx, ny));
  EXPECT_EQ(topology.neighbour(cell, 3), cellIndex(5, 8, 9, nx, ny));
  EXPECT_EQ(topology.neighbour(cell, 5), cellIndex(5, 7, 10, nx, ny));
  EXPECT_EQ(topology.neighbourFace(cell, 5), 4u);
}

TEST(FaceTopology, ShuffledNodesAndCellsMatchTheReference) {
  const int nx = 37, ny = 29, nz = 23;
  const mesh::HexMesh m = shuffled(gridMesh(nx, ny, nz, true), 7);
  const std::size_t interior = expectSameAsReference(m);
  EXPECT_EQ(interior, std::size_t(nx * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1)));  // periodic in x
}

TEST(FaceTopology, SmallMeshesMatchTheReference) {
  expectSameAsReference(gridMesh(1, 1, 1));
  expectSameAsReference(gridMesh(3, 4, 5));
  expectSameAsReference(gridMesh(6, 2, 2, true));
  expectSameAsReference(shuffled(gridMesh(5, 3, 4), 3));
}

TEST(FaceTopology, WavyVortexAnnulusMatchesTheReference) {
  // The default scene's flow domain: an annulus, periodic in theta (the seam's faces pair up).
  gen::GenerateOptions options;
  options.flow = "wavy-vortex";
  options.resolution = std::array<int, 3>{8, 64, 16};
  const mesh::HexMesh m = gen::generateMesh(options);
  const std::size_t interior = expectSameAsReference(m);
  // Radial, azimuthal (closed ring: 64 faces per ring) and axial interior faces of 8 x 64 x 16 cells.
  EXPECT_EQ(interior, std::size_t(7 * 64 * 16 + 8 * 64 * 16 + 8 * 64 * 15));
}

/// The mesh with each cell's corners renumbered by one of the cube's 24 rotations, chosen at
/// random per cell: the same cells, but a neighbour sees a shared face under any face number
/// (not f ^ 1 as in a grid), as in unstructured meshes.
mesh::HexMesh rotatedCorners(mesh::HexMesh m, std::uint64_t seed) {
  std::vector<std::array<int, 8>> rotations;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  const int permSign[6] = {1, -1, -1, 1, 1, -1};
  for (int p = 0; p < 6; ++p)
    for (int flips = 0; flips < 8; ++flips) {
      const int flipSign = (flips & 1 ? -1 : 1) * (flips & 2 ? -1 : 1) * (flips & 4 ? -1 : 1);
      if (permSign[p] * flipSign != 1) continue;  // a reflection, not a rotation
      std::array<int, 8> corner{};
      for (int c = 0; c < 8; ++c) {
        int o[3];
        for (int axis = 0; axis < 3; ++axis) {
          const int v = mesh::kHexCorner[c][perms[p][axis]];
          o[axis] = (flips >> axis) & 1 ? 1 - v : v;
        }
        for (int d = 0; d < 8; ++d)
          if (mesh::kHexCorner[d][0] == o[0] && mesh::kHexCorner[d][1] == o[1] && mesh::kHexCorner[d][2] == o[2])
            corner[c] = d;
      }
      rotations.push_back(corner);
    }
  EXPECT_EQ(rotations.size(), 24u);
  std::mt19937_64 rng(seed);
  for (mesh::Hex& hex : m.cells) {
    const std::array<int, 8>& corner = rotations[rng() % rotations.size()];
    const mesh::Hex old = hex;
    for (int c = 0; c < 8; ++c) hex[c] = old[corner[c]];
  }
  return m;
}

TEST(FaceTopology, RotatedCornerNumberingMatchesTheReference) {
  // Shuffled nodes and cells, each cell's corners rotated: the reference's (sorted-node) matching
  // and the analytic count of a 9 x 7 x 5 grid's interior faces.
  const int nx = 9, ny = 7, nz = 5;
  const mesh::HexMesh m = rotatedCorners(shuffled(gridMesh(nx, ny, nz), 13), 17);
  EXPECT_EQ(expectSameAsReference(m), std::size_t((nx - 1) * ny * nz + nx * (ny - 1) * nz + nx * ny * (nz - 1)));
  const FaceTopology topology(m);
  std::size_t notOpposite = 0;
  for (mesh::CellId c = 0; c < m.cells.size(); ++c)
    for (unsigned f = 0; f < 6; ++f) {
      const CellFace across = topology.across(c, f);
      if (across.cell == kNoCell) continue;
      // Walking across and back returns to the same face.
      EXPECT_EQ(topology.across(across.cell, across.face).cell, c);
      EXPECT_EQ(topology.across(across.cell, across.face).face, f);
      notOpposite += across.face != (f ^ 1u) ? 1 : 0;
    }
  EXPECT_GT(notOpposite, 0u);  // the rotations did change the face numbering
  // The wavy-vortex annulus (jittered-free but curved, periodic seam) with rotated corners.
  gen::GenerateOptions options;
  options.flow = "wavy-vortex";
  options.resolution = std::array<int, 3>{6, 48, 10};
  EXPECT_EQ(expectSameAsReference(rotatedCorners(gen::generateMesh(options), 19)),
            std::size_t(5 * 48 * 10 + 6 * 48 * 10 + 6 * 48 * 9));
}

TEST(FaceTopology, FaceWordsPackNeighbourAndFaceAndMarkTheBoundaryAllOnes) {
  const int nx = 3, ny = 2, nz = 2;
  const FaceTopology topology(gridMesh(nx, ny, nz));
  ASSERT_EQ(topology.faceWords().size(), std::size_t{nx * ny * nz * 6});
  const mesh::CellId cell = cellIndex(1, 1, 0, nx, ny);
  // x+ of (1, 1, 0) is x- (face 0) of (2, 1, 0); y+ is on the boundary.
  EXPECT_EQ(topology.faceWords()[cell * 6 + 1], FaceTopology::FaceWord{cellIndex(2, 1, 0, nx, ny)} << 3 | 0u);
  EXPECT_EQ(topology.faceWords()[cell * 6 + 3], 0xFFFFFFFFu);
  EXPECT_EQ(topology.across(cell, 3).cell, kNoCell);
  EXPECT_EQ(topology.memoryBytes(), std::size_t{nx * ny * nz * 6 * 4} + topology.boundaryFaces().size() * sizeof(CellFace));
  // The two arrays a prepared cache stores: boundary entries as kNoCell and face 0.
  EXPECT_EQ(topology.neighbourCellArray()[cell * 6 + 3], kNoCell);
  EXPECT_EQ(topology.neighbourFaceArray()[cell * 6 + 3], 0u);
  EXPECT_EQ(topology.neighbourFaceArray()[cell * 6 + 1], 0u);
  EXPECT_EQ(topology.neighbourCellArray()[cell * 6 + 1], cellIndex(2, 1, 0, nx, ny));
  EXPECT_EQ(topology.neighbourFaceArray()[std::size_t{cellIndex(2, 1, 0, nx, ny)} * 6], 1u);
}

TEST(FaceTopology, MoreCellsThanTheWordsHoldAreRefusedBeforeBuilding) {
  // 2^29 cells: the largest cell id shifted by 3 with face 5 is 2^32 - 3, below the boundary mark.
  EXPECT_NO_THROW(FaceTopology::requireCellsFit(kMaxFaceTableCells, "m.vtu"));
  EXPECT_EQ(std::size_t{kMaxFaceTableCells - 1} << 3 | 5u, std::size_t{0xFFFFFFFDu});
  try {
    FaceTopology::requireCellsFit(kMaxFaceTableCells + 1, "big.vtu");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "big.vtu: 536870913 cells: more than the face table of one process holds (2^29 = 536870912 "
              "cells); split the mesh into pieces (vrf partition) and render them with one rank each (mpirun)");
  }
}

TEST(FaceTopology, DegenerateAndNonManifoldMeshesBehaveAsTheReference) {
  // Collapsed nodes: faces with repeated nodes (a wedge-like cell, a face collapsed to an edge).
  mesh::HexMesh collapsed = gridMesh(6, 5, 4);
  std::mt19937_64 rng(11);
  for (int k = 0; k < 30; ++k) {
    mesh::Hex& hex = collapsed.cells[rng() % collapsed.cells.size()];
    hex[rng() % 8] = hex[rng() % 8];
  }
  expectSameAsReference(collapsed);
  // A cell whose eight nodes are one node: every face is the same degenerate face.
  mesh::HexMesh point = gridMesh(3, 3, 3);
  point.cells[13].fill(point.cells[13][0]);
  expectSameAsReference(point);
  // Three cells on a face, far apart in a shuffled mesh: the same (smallest) offender is named.
  mesh::HexMesh tripled = shuffled(gridMesh(30, 30, 20), 5);
  tripled.cells.push_back(tripled.cells[17000]);
  tripled.cells.push_back(tripled.cells[4]);
  tripled.cells.push_back(tripled.cells[4]);
  expectSameAsReference(tripled);
  // Duplicate pairs are legal: both copies see each other through all six faces.
  mesh::HexMesh doubled = gridMesh(4, 4, 4);
  doubled.cells.push_back(doubled.cells[21]);
  expectSameAsReference(doubled);
  // A node no cell uses, and nodes used only by a far bin.
  mesh::HexMesh sparse = gridMesh(2, 2, 2);
  sparse.points.resize(20000, Vec3f(9.0f, 9.0f, 9.0f));
  sparse.cells[3][6] = 19999;
  expectSameAsReference(sparse);
}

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
