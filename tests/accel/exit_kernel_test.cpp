// The face walk's sign-mask exit test (exit_kernel.h, cell_exit_test.h): the same exits as the 12
// double triangle tests it replaces (intersectCell<true>), bit for bit, for both kernels; signs
// the kernels call certain are the double path's; the AVX2 and portable kernels agree bitwise;
// and the face walk gives bitwise the same intervals with either kernel or the triangle tests, on
// jittered, shuffled, folded and degenerate (coincident-node) meshes and rays through vertices,
// edges and face diagonals.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "support/collect_intervals.h"
#include "vrf/accel/box_bvh.h"
#include "vrf/accel/cell_exit_test.h"
#include "vrf/accel/face_walk_traversal.h"
#include "vrf/mesh/hex_topology.h"

namespace vrf::accel {
namespace {

/// A box of n^3 cells of side `scale` / n at `offset`, interior nodes jittered by up to
/// `jitter` cell sizes, node ids shuffled with `seed` (0: none); `collapse` edges of random
/// cells get both ends at one position (degenerate cells, zero-length edges).
mesh::HexMesh box(int n, double jitter, std::uint64_t seed, int collapse = 0, double scale = 1.0,
                  double offset = 0.0) {
  const int nodesPerSide = n + 1;
  const std::size_t nodeCount = std::size_t(nodesPerSide) * nodesPerSide * nodesPerSide;
  std::vector<mesh::NodeId> id(nodeCount);
  std::iota(id.begin(), id.end(), 0u);
  std::mt19937_64 rng(seed + 7);
  if (seed != 0) std::shuffle(id.begin(), id.end(), rng);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const auto index = [&](int a, int b, int c) { return std::size_t(a) + nodesPerSide * (std::size_t(b) + nodesPerSide * c); };
  mesh::HexMesh m;
  m.points.resize(nodeCount);
  const double h = scale / n;
  for (int c = 0; c <= n; ++c)
    for (int b = 0; b <= n; ++b)
      for (int a = 0; a <= n; ++a) {
        Vec3d p(a * h, b * h, c * h);
        const bool interior = a > 0 && b > 0 && c > 0 && a < n && b < n && c < n;
        for (int axis = 0; axis < 3; ++axis) p[axis] += offset + (interior ? jitter * h * unit(rng) : 0.0);
        m.points[id[index(a, b, c)]] = p.cast<float>();
      }
  for (int c = 0; c < n; ++c)
    for (int b = 0; b < n; ++b)
      for (int a = 0; a < n; ++a) {
        mesh::Hex hex{};
        for (int k = 0; k < 8; ++k) {
          const auto& o = mesh::kHexCorner[k];
          hex[k] = id[index(a + o[0], b + o[1], c + o[2])];
        }
        m.cells.push_back(hex);
      }
  for (int k = 0; k < collapse; ++k) {
    const mesh::Hex& hex = m.cells[rng() % m.cells.size()];
    const auto& edge = mesh::kHexEdges[rng() % 12];
    m.points[hex[edge[0]]] = m.points[hex[edge[1]]];
  }
  return m;
}

/// Rays from a sphere around the mesh toward random points, nodes (exact positions: edge
/// functions through them are zero), points on edges and on face diagonals, alternating.
class Rays {
 public:
  Rays(const mesh::HexMesh& mesh, std::uint64_t seed, double distance = 2.0) : mesh_(mesh), rng_(seed) {
    const Bounds3f b = mesh.bounds();
    lo_ = b.lower.cast<double>();
    hi_ = b.upper.cast<double>();
    centre_ = 0.5 * (lo_ + hi_);
    radius_ = distance * (hi_ - lo_).norm();
  }

  Ray next() {
    const mesh::Hex& hex = mesh_.cells[rng_() % mesh_.cells.size()];
    const auto node = [&](unsigned local) { return mesh_.points[hex[local]].cast<double>(); };
    Vec3d target;
    switch (count_++ % 5) {
      case 0: target = lo_ + Vec3d(u(), u(), u()).cwiseProduct(hi_ - lo_); break;
      case 1: target = node(static_cast<unsigned>(rng_() % 8)); break;
      case 2: {
        const auto& e = mesh::kHexEdges[rng_() % 12];
        target = node(e[0]) + u() * (node(e[1]) - node(e[0]));
        break;
      }
      case 3: {
        const auto& q = kHexFaces[rng_() % 6];
        const unsigned d = static_cast<unsigned>(rng_() % 2);
        target = node(q[d]) + u() * (node(q[d + 2]) - node(q[d]));
        break;
      }
      default: {
        // Axis-aligned through a node: the shear is zero and many edge functions vanish.
        target = node(static_cast<unsigned>(rng_() % 8));
        Ray r;
        const int axis = static_cast<int>(rng_() % 3);
        r.direction = Vec3d::Zero();
        r.direction[axis] = rng_() % 2 ? 1.0 : -1.0;
        r.origin = target - radius_ * r.direction;
        return r;
      }
    }
    Vec3d direction;
    do {
      direction = Vec3d(u() * 2 - 1, u() * 2 - 1, u() * 2 - 1);
    } while (direction.norm() < 0.1 || direction.norm() > 1.0);
    Ray r;
    r.origin = centre_ + radius_ * direction.normalized();
    r.direction = (target - r.origin).normalized();
    return r;
  }

 private:
  double u() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }
  const mesh::HexMesh& mesh_;
  std::mt19937_64 rng_;
  Vec3d lo_, hi_, centre_;
  double radius_ = 1.0;
  int count_ = 0;
};

struct MeshCase {
  std::string name;
  mesh::HexMesh mesh;
  bool tinyValues = false;  ///< Edge functions near the float normal range: all uncertain.
};

std::vector<MeshCase> meshCases() {
  std::vector<MeshCase> cases;
  cases.push_back({"jittered, shuffled", box(5, 0.2, 11)});
  cases.push_back({"regular, unshuffled", box(4, 0.0, 0)});
  cases.push_back({"folded (jitter 0.45), shuffled", box(5, 0.45, 12)});
  cases.push_back({"degenerate (collapsed edges), shuffled", box(5, 0.2, 13, 12)});
  cases.push_back({"far from the origin", box(4, 0.2, 14, 0, 1.0, 1000.0)});
  cases.push_back({"small (1e-12)", box(4, 0.2, 15, 0, 1e-12)});
  cases.push_back({"tiny (1e-18)", box(4, 0.2, 16, 0, 1e-18), true});
  return cases;
}

std::vector<ExitKernel> kernels() {
  std::vector<ExitKernel> out{ExitKernel::Portable};
  if (CellExitTest::avx2Available()) out.push_back(ExitKernel::Avx2);
  return out;
}

const char* kernelName(ExitKernel kernel) {
  return kernel == ExitKernel::Avx2 ? "avx2" : kernel == ExitKernel::Portable ? "portable" : "triangles";
}

TEST(ExitKernel, AxisAlignedCubeExitsThroughTheFarFaceAtTheAnalyticT) {
  mesh::HexMesh m = box(1, 0.0, 0);
  const CellGeometry geometry(m);
  Ray ray;
  ray.origin = Vec3d(0.3, 0.4, -1.0);
  ray.direction = Vec3d(0.0, 0.0, 1.0);
  const ShearedRay sheared(ray);
  const ExitRay exitRay(sheared, geometry);
  for (ExitKernel kernel : kernels()) {
    const CellExitTest test(geometry, kernel);
    FaceHit hits[kMaxCellHits];
    ASSERT_EQ(test.exits(0, exitRay, hits), 1) << kernelName(kernel);
    EXPECT_EQ(hits[0].face, 5) << kernelName(kernel);  // z+
    EXPECT_NEAR(hits[0].t, 2.0, 1e-12) << kernelName(kernel);
    EXPECT_TRUE(hits[0].exiting);
  }
  // The opposite direction leaves through z-: 1.0 from z = 2 down to z = 1, then 1 more.
  ray.origin = Vec3d(0.7, 0.1, 2.0);
  ray.direction = Vec3d(0.0, 0.0, -1.0);
  const ShearedRay down(ray);
  const ExitRay downRay(down, geometry);
  for (ExitKernel kernel : kernels()) {
    FaceHit hits[kMaxCellHits];
    ASSERT_EQ(CellExitTest(geometry, kernel).exits(0, downRay, hits), 1) << kernelName(kernel);
    EXPECT_EQ(hits[0].face, 4) << kernelName(kernel);  // z-
    EXPECT_NEAR(hits[0].t, 2.0, 1e-12) << kernelName(kernel);
  }
}

TEST(ExitKernel, ExitsEqualTheTriangleTestsBitForBit) {
  const ScopedFlushDenormals flush;  // as in the walk
  for (const MeshCase& c : meshCases()) {
    const CellGeometry geometry(c.mesh);
    std::vector<CellExitTest> tests;
    for (ExitKernel kernel : kernels()) tests.emplace_back(geometry, kernel);
    Rays rays(c.mesh, 21);
    long compared = 0, withExits = 0, multiple = 0;
    for (int n = 0; n < 600; ++n) {
      const Ray ray = rays.next();
      const ShearedRay sheared(ray);
      const ExitRay exitRay(sheared, geometry);
      for (mesh::CellId cell = 0; cell < geometry.cellCount(); ++cell) {
        FaceHit expected[kMaxCellHits];
        const int count = intersectCell<true>(geometry, cell, sheared, expected);
        withExits += count > 0;
        multiple += count > 1;
        for (const CellExitTest& test : tests) {
          FaceHit hits[kMaxCellHits];
          const std::string what = c.name + ", " + kernelName(test.kernel()) + ", ray " + std::to_string(n) +
                                   ", cell " + std::to_string(cell);
          ASSERT_EQ(test.exits(cell, exitRay, hits), count) << what;
          for (int k = 0; k < count; ++k) {
            ASSERT_EQ(hits[k].t, expected[k].t) << what;
            ASSERT_EQ(hits[k].face, expected[k].face) << what;
            ASSERT_EQ(hits[k].which, expected[k].which) << what;
            ASSERT_TRUE(hits[k].exiting) << what;
          }
          ++compared;
        }
      }
    }
    std::printf("%s: %ld comparisons, %ld cells with an exit, %ld with several\n", c.name.c_str(), compared,
                withExits, multiple);
    EXPECT_GT(withExits, 1000) << c.name;
  }
}

TEST(ExitKernel, CertainSignsAreTheDoublePathSignsAndTheKernelsAgree) {
  const ScopedFlushDenormals flush;  // as in the walk
  for (const MeshCase& c : meshCases()) {
    const CellGeometry geometry(c.mesh);
    const auto* points = reinterpret_cast<const float*>(c.mesh.points.data());
    Rays rays(c.mesh, 31);
    long edges = 0, uncertain = 0, randomEdges = 0, randomUncertain = 0;
    for (int n = 0; n < 400; ++n) {
      const Ray ray = rays.next();
      const bool randomRay = n % 5 == 0;  // Rays::next's random targets
      const ShearedRay sheared(ray);
      const ExitRay exitRay(sheared, geometry);
      for (mesh::CellId cell = 0; cell < geometry.cellCount(); ++cell) {
        const mesh::Hex& nodes = geometry.cell(cell);
        ShearedVertex v[8];
        for (unsigned i = 0; i < 8; ++i) v[i] = shearVertex(sheared, geometry.point(nodes[i]));
        const unsigned diagonals = geometry.diagonalMask(cell);
        const float x0 = static_cast<float>(v[0].x), y0 = static_cast<float>(v[0].y);
        const exit_kernel::CellSigns portable =
            exit_kernel::cellSignsPortable(points, nodes.data(), exitRay.frame, x0, y0, diagonals);
        const std::string what = c.name + ", ray " + std::to_string(n) + ", cell " + std::to_string(cell);
        if (CellExitTest::avx2Available()) {
          const exit_kernel::CellSigns avx2 =
              exit_kernel::cellSignsAvx2(points, nodes.data(), exitRay.frame, x0, y0, diagonals);
          ASSERT_EQ(avx2.negative, portable.negative) << what;
          ASSERT_EQ(avx2.uncertain, portable.uncertain) << what;
          ASSERT_EQ(avx2.exits, portable.exits) << what;
        }
        const std::uint32_t used = exit_kernel::kUsedSlots[diagonals];
        for (unsigned slot = 0; slot < 24; ++slot) {
          if (((used >> slot) & 1u) == 0) continue;
          // A collapsed edge (both ends at one position) has a zero edge function for every ray.
          const bool collapsed = geometry.point(nodes[exit_kernel::kSlotNodes[slot][0]]) ==
                                 geometry.point(nodes[exit_kernel::kSlotNodes[slot][1]]);
          ++edges;
          randomEdges += randomRay && !collapsed;
          if ((portable.uncertain >> slot) & 1u) {
            ++uncertain;
            randomUncertain += randomRay && !collapsed;
            continue;
          }
          const double exact = edgeFunction(v[exit_kernel::kSlotNodes[slot][0]], v[exit_kernel::kSlotNodes[slot][1]]);
          ASSERT_EQ(((portable.negative >> slot) & 1u) != 0, exact < 0.0) << what << ", slot " << slot;
          ASSERT_NE(exact, 0.0) << what << ", slot " << slot;
        }
      }
    }
    std::printf("%s: %ld edges, %ld uncertain (random rays: %ld of %ld)\n", c.name.c_str(), edges, uncertain,
                randomUncertain, randomEdges);
    // Rays through nodes, edges and diagonals put edge functions at zero: the double path must
    // see them. Random rays almost never come within rounding of an edge's line.
    EXPECT_GT(uncertain, 100) << c.name;
    if (!c.tinyValues) {
      EXPECT_LT(double(randomUncertain), 1e-3 * double(randomEdges)) << c.name;
    }
  }
}

std::vector<CellInterval> collect(const CellTraversal& traversal, const Ray& ray, TraversalStats& stats) {
  return test::collectIntervals(traversal, ray, stats);
}

TEST(ExitKernel, FaceWalkIntervalsAreBitwiseTheSameForEveryKernel) {
  for (const MeshCase& c : meshCases()) {
    auto geometry = std::make_shared<const CellGeometry>(c.mesh);
    const FaceWalkTraversal reference(geometry, ExitKernel::TriangleTests);
    ASSERT_EQ(reference.exitTest().kernel(), ExitKernel::TriangleTests);
    std::vector<std::unique_ptr<FaceWalkTraversal>> walks;
    for (ExitKernel kernel : kernels()) {
      walks.push_back(std::make_unique<FaceWalkTraversal>(geometry, kernel));
      ASSERT_EQ(walks.back()->exitTest().kernel(), kernel);
    }
    Rays rays(c.mesh, 41);
    long intervals = 0;
    TraversalStats referenceStats;
    for (int n = 0; n < 3000; ++n) {
      const Ray ray = rays.next();
      const auto expected = collect(reference, ray, referenceStats);
      intervals += static_cast<long>(expected.size());
      for (const auto& walk : walks) {
        TraversalStats stats;
        const auto got = collect(*walk, ray, stats);
        const std::string what = c.name + ", " + kernelName(walk->exitTest().kernel()) + ", ray " + std::to_string(n);
        ASSERT_EQ(got.size(), expected.size()) << what;
        for (std::size_t k = 0; k < got.size(); ++k) {
          ASSERT_EQ(got[k].cell, expected[k].cell) << what;
          ASSERT_EQ(got[k].tIn, expected[k].tIn) << what;
          ASSERT_EQ(got[k].tOut, expected[k].tOut) << what;
          ASSERT_EQ(got[k].entryFace, expected[k].entryFace) << what;
          ASSERT_EQ(got[k].exitFace, expected[k].exitFace) << what;
        }
      }
    }
    std::printf("%s: %ld intervals, %llu fallbacks\n", c.name.c_str(), intervals,
                static_cast<unsigned long long>(referenceStats.fallbacks));
    EXPECT_GT(intervals, 5000) << c.name;
  }
}

TEST(ExitKernel, EnvironmentForcesThePortableKernel) {
  mesh::HexMesh m = box(2, 0.1, 3);
  const CellGeometry geometry(m);
  ::setenv("VRF_EXIT_KERNEL", "portable", 1);
  EXPECT_EQ(CellExitTest(geometry).kernel(), ExitKernel::Portable);
  ::setenv("VRF_EXIT_KERNEL", "triangles", 1);
  EXPECT_EQ(CellExitTest(geometry).kernel(), ExitKernel::TriangleTests);
  ::unsetenv("VRF_EXIT_KERNEL");
  EXPECT_EQ(CellExitTest(geometry).kernel(),
            CellExitTest::avx2Available() ? ExitKernel::Avx2 : ExitKernel::Portable);
}

}  // namespace
}  // namespace vrf::accel
