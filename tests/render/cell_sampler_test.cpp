// CellSampler's float sample path: the entry's parametric point carried across shared faces
// (mapAcrossFace) and the chord between entry and exit locate every sample to the float path's
// tolerance, checked against the double map's full Newton solve of the same physical point.

#include "vrf/render/cell_sampler.h"

#include <gtest/gtest.h>

#include "support/test_meshes.h"

#include <algorithm>
#include <random>
#include <vector>

#include "support/collect_intervals.h"

#include "vrf/accel/cell_traversal.h"
#include "vrf/accel/face_topology.h"
#include "vrf/field/inverse_trilinear.h"
#include "vrf/gen/generator.h"
#include "vrf/render/render_parameters.h"
#include "vrf/render/scene.h"

namespace vrf::render {
namespace {

/// A box of n^3 cells whose nodes are jittered by `jitter` of the spacing: curved, non-planar faces.
mesh::HexMesh jitteredBox(int n, double jitter) { return test::jitteredShearBox(n, jitter, 11); }

field::TrilinearMap doubleMap(const mesh::HexMesh& m, mesh::CellId cell) {
  std::array<Vec3d, 8> x;
  for (std::size_t i = 0; i < 8; ++i) x[i] = m.points[m.cells[cell][i]].cast<double>();
  return field::TrilinearMap(x);
}

TEST(MapAcrossFace, GivesTheSamePhysicalPointInTheNeighbour) {
  const mesh::HexMesh m = jitteredBox(4, 0.15);
  const accel::FaceTopology topology(m);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  int faces = 0;
  for (mesh::CellId cell = 0; cell < m.cells.size(); ++cell)
    for (unsigned face = 0; face < 6; ++face) {
      const mesh::CellId other = topology.neighbour(cell, face);
      if (other == accel::kNoCell) continue;
      const unsigned otherFace = topology.neighbourFace(cell, face);
      field::Lane4f xi(u(rng), u(rng), u(rng), 0.0f);
      xi[face / 2] = static_cast<float>(face % 2);
      field::Lane4f mapped;
      ASSERT_TRUE(mapAcrossFace(m.cells[cell], face, xi, m.cells[other], otherFace, mapped));
      // On the neighbour's face exactly, and the same point of space as the double maps say.
      EXPECT_EQ(mapped[otherFace / 2], static_cast<float>(otherFace % 2));
      EXPECT_EQ(mapped[3], 0.0f);
      const Vec3d here = doubleMap(m, cell).point(Vec3d(xi[0], xi[1], xi[2]));
      const Vec3d there = doubleMap(m, other).point(Vec3d(mapped[0], mapped[1], mapped[2]));
      EXPECT_LT((here - there).norm(), 1e-6) << "cell " << cell << " face " << face;
      ++faces;
    }
  EXPECT_EQ(faces, 2 * 3 * 4 * 4 * 3);  // interior faces, seen from both sides
}

TEST(MapAcrossFace, RefusesCellsThatDoNotShareTheFace) {
  const mesh::HexMesh m = jitteredBox(3, 0.0);
  field::Lane4f mapped;
  // Cells 0 and 2 of a row are not neighbours: no corner of cell 0's face 1 is a node of cell 2.
  EXPECT_FALSE(mapAcrossFace(m.cells[0], 1, field::Lane4f(1.0f, 0.5f, 0.5f, 0.0f), m.cells[2], 0, mapped));
}

struct PathResult {
  SamplerCounters counters;
  int samples = 0;
  int referenceFailures = 0;  // points the double map's Newton did not solve (none expected)
  double worst = 0.0;  // largest parametric difference to the double map's solve
};

/// Walks random rays through `m` with the face walk, loads the intervals (`every` = 2 skips every
/// other one, as an interval without lattice points is skipped) and locates points along each,
/// comparing with the double map's full Newton from the cell centre.
PathResult locateAlongRays(const mesh::HexMesh& m, int every) {
  const auto traversal = accel::makeCellTraversal(m);
  const SceneDesc scene = parseScene(R"({"input": "unused.vtu", "model": "tensor"})", "test");
  const PreparedField field = prepareField(m, scene, "test");
  const RenderParameters p = resolveParameters(scene, field);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-0.8, 0.8);
  PathResult result;
  SamplerCounters total;
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3d target(u(rng), u(rng), u(rng));
    const Vec3d direction = Vec3d(u(rng), u(rng), u(rng)).normalized();
    const Vec3d origin = target - 5.0 * direction;
    accel::Ray ray;
    ray.origin = origin;
    ray.direction = direction;
    accel::TraversalStats stats;
    const std::vector<accel::CellInterval> intervals = test::collectIntervals(*traversal, ray, stats);
    const SampleShader shader(p, direction);
    CellSampler sampler(field, p, shader, origin, direction);
    for (std::size_t k = 0; k < intervals.size(); ++k) {
      if (k % static_cast<std::size_t>(every) != 0) continue;
      const accel::CellInterval& interval = intervals[k];
      sampler.load(m.cells[interval.cell], interval);
      const field::TrilinearMap map = doubleMap(m, interval.cell);
      for (const double f : {0.1, 0.37, 0.5, 0.81, 0.97}) {
        const double t = interval.tIn + f * (interval.tOut - interval.tIn);
        std::uint32_t failures = 0;
        const field::Lane4f xi = sampler.locate(t, failures);
        Vec3d expected = Vec3d::Constant(0.5);
        if (map.solve(origin + t * direction, expected) <= 0) {
          ++result.referenceFailures;
          continue;
        }
        expected = expected.cwiseMax(0.0).cwiseMin(1.0);
        for (int a = 0; a < 3; ++a) result.worst = std::max(result.worst, std::abs(double{xi[a]} - expected[a]));
        ++result.samples;
      }
    }
    const SamplerCounters& c = sampler.counters();
    total.anchors += c.anchors;
    total.anchorFailures += c.anchorFailures;
    total.floatSamples += c.floatSamples;
    total.doubleSamples += c.doubleSamples;
    total.chainedEntries += c.chainedEntries;
  }
  result.counters = total;
  return result;
}

TEST(CellSampler, ChainedEntriesLocateSamplesWithinTheFloatTolerance) {
  const PathResult r = locateAlongRays(jitteredBox(6, 0.12), 1);
  ASSERT_GT(r.samples, 1000);
  EXPECT_EQ(r.referenceFailures, 0);
  // All but each ray's first cell take their entry from the previous exit.
  const std::uint64_t loads = r.counters.anchors + r.counters.anchorFailures + r.counters.chainedEntries;
  EXPECT_GT(r.counters.chainedEntries, loads * 3 / 4);
  // The double map only for the odd sliver interval or grazing chord.
  EXPECT_LT(r.counters.doubleSamples * 100, r.counters.floatSamples);
  // kFloatSampleLocationTolerance (1e-5) plus the float map's own noise.
  EXPECT_LT(r.worst, 2e-5);
}

TEST(CellSampler, SkippedIntervalsFallBackToTheMidpointAnchor) {
  const PathResult r = locateAlongRays(jitteredBox(6, 0.12), 2);
  ASSERT_GT(r.samples, 500);
  EXPECT_EQ(r.referenceFailures, 0);
  EXPECT_EQ(r.counters.chainedEntries, 0u);  // never loaded straight after its predecessor
  EXPECT_GT(r.counters.anchors, 0u);
  EXPECT_LT(r.worst, 2e-5);
}

}  // namespace
}  // namespace vrf::render
