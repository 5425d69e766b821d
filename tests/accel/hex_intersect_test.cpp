#include "vrf/accel/hex_intersect.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <random>

namespace vrf::accel {
namespace {

/// Two unit cubes side by side in x (sharing the face x = 1), node ids given by `ids`.
mesh::HexMesh twoCubes(const std::array<mesh::NodeId, 12>& ids) {
  mesh::HexMesh m;
  m.points.resize(12);
  auto put = [&](int i, int j, int k) {
    const mesh::NodeId id = ids[i + 3 * (j + 2 * k)];
    m.points[id] = Vec3f(static_cast<float>(i), static_cast<float>(j), static_cast<float>(k));
    return id;
  };
  for (int c = 0; c < 2; ++c) {
    mesh::Hex h{};
    for (int n = 0; n < 8; ++n) {
      const auto& o = mesh::kHexCorner[n];
      h[n] = put(c + o[0], o[1], o[2]);
    }
    m.cells.push_back(h);
  }
  return m;
}

Ray makeRay(const Vec3d& origin, const Vec3d& target) {
  Ray r;
  r.origin = origin;
  r.direction = (target - origin).normalized();
  return r;
}

TEST(HexIntersect, EdgeFunctionIsExactlyAntisymmetric) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 10000; ++i) {
    ShearedVertex p{u(rng), u(rng), 0.0};
    ShearedVertex q{u(rng), u(rng), 0.0};
    if (i % 3 == 0) q = {p.x * 3.0, p.y * 3.0, 0.0};  // collinear with the ray: the exact path
    EXPECT_EQ(edgeFunction(p, q), -edgeFunction(q, p));
  }
  // Exactly collinear points (the ray through the edge's line) take the sign of the symbolic
  // perturbation, eps * (q.y - p.y) here, as a tiny value; nearly collinear ones the exact sign.
  const double onLine = edgeFunction({0.5, 0.25, 0}, {1.0, 0.5, 0});
  EXPECT_GT(onLine, 0.0);
  EXPECT_LT(onLine, 1e-100);
  EXPECT_EQ(edgeFunction({1.0, 0.5, 0}, {0.5, 0.25, 0}), -onLine);
  EXPECT_LT(edgeFunction({0.0, 0.25, 0}, {0.0, -0.5, 0}), 0.0);  // through the origin, along y
  EXPECT_GT(edgeFunction({0.5, std::nextafter(0.25, 1.0), 0}, {1.0, 0.5, 0}), 0.0);
  EXPECT_LT(edgeFunction({0.5, std::nextafter(0.25, 0.0), 0}, {1.0, 0.5, 0}), 0.0);
}

TEST(HexIntersect, RayThroughCubeEntersBottomLeavesTop) {
  const mesh::HexMesh m = twoCubes({0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  const CellGeometry g(m);
  const ShearedRay r(makeRay({0.3, 0.4, -2.0}, {0.3, 0.4, 5.0}));
  FaceHit hits[kMaxCellHits];
  const int n = intersectCell(g, 0, r, hits);
  ASSERT_EQ(n, 2);
  CellInterval out[kMaxCellIntervals];
  ASSERT_EQ(pairCellHits(hits, n, 0, 1e-10, out), 1);
  EXPECT_DOUBLE_EQ(out[0].tIn, 2.0);
  EXPECT_DOUBLE_EQ(out[0].tOut, 3.0);
  EXPECT_EQ(out[0].entryFace, 4);
  EXPECT_EQ(out[0].exitFace, 5);
  // The same ray backwards enters by the top.
  const ShearedRay back(makeRay({0.3, 0.4, 5.0}, {0.3, 0.4, -2.0}));
  const int nb = intersectCell(g, 0, back, hits);
  ASSERT_EQ(pairCellHits(hits, nb, 0, 1e-10, out), 1);
  EXPECT_EQ(out[0].entryFace, 5);
  EXPECT_DOUBLE_EQ(out[0].length(), 1.0);
}

TEST(HexIntersect, SplitDiagonalGoesThroughFirstNodeByPositionWhateverTheNumbering) {
  // Face 1 (x+) of cell 0 is local nodes 1,2,6,5 = (1,0,0),(1,1,0),(1,1,1),(1,0,1); the first by
  // position (x, then y, then z) is local node 1 at (1,0,0), so both triangles contain local
  // nodes 1 and 6 (the diagonal), for any global numbering of the nodes.
  for (const auto& numbering : {std::array<mesh::NodeId, 12>{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11},
                                std::array<mesh::NodeId, 12>{5, 6, 7, 8, 0, 9, 10, 11, 1, 2, 3, 4},
                                std::array<mesh::NodeId, 12>{11, 3, 7, 1, 9, 0, 5, 10, 2, 8, 4, 6}}) {
    const mesh::HexMesh m = twoCubes(numbering);
    const CellGeometry g(m);
    for (unsigned which = 0; which < 2; ++which) {
      const SortedTriangle t = g.triangle(0, 1, which);
      EXPECT_EQ(t.a, 1);  // node order: the first by position first
      EXPECT_TRUE(t.b == 6 || t.c == 6);
    }
  }
}

TEST(HexIntersect, SharedFaceGivesBitwiseEqualExitAndEntry) {
  const mesh::HexMesh m = twoCubes({11, 3, 7, 1, 9, 0, 5, 10, 2, 8, 4, 6});
  const CellGeometry g(m);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    // Aim at the shared face, half the time exactly at its diagonal or an edge of it.
    Vec3d target(1.0, u(rng), u(rng));
    if (i % 4 == 1) target.z() = target.y();
    if (i % 4 == 2) target.z() = 1.0 - target.y();
    if (i % 4 == 3) target.y() = 0.0;
    const Vec3d origin(-1.0 - u(rng), 3.0 * u(rng) - 1.0, 3.0 * u(rng) - 1.0);
    const ShearedRay r(makeRay(origin, target));
    FaceHit h0[kMaxCellHits], h1[kMaxCellHits];
    CellInterval i0[kMaxCellIntervals], i1[kMaxCellIntervals];
    const int n0 = pairCellHits(h0, intersectCell(g, 0, r, h0), 0, 1e-10, i0);
    const int n1 = pairCellHits(h1, intersectCell(g, 1, r, h1), 1, 1e-10, i1);
    if (n0 == 0 || n1 == 0) continue;  // grazing the cubes elsewhere
    ASSERT_EQ(n0, 1);
    ASSERT_EQ(n1, 1);
    // Through the shared face (not one of its outer edges, where cell 1 may be entered by
    // another face at a rounding-different t): the exit of 0 is bitwise the entry of 1.
    if (i0[0].exitFace == 1 && i1[0].entryFace == 0) {
      EXPECT_EQ(i0[0].tOut, i1[0].tIn) << "ray " << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}


/// One hex with every corner moved at random (non-planar faces), node ids shuffled.
mesh::HexMesh distortedCell(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  mesh::HexMesh m;
  std::array<mesh::NodeId, 8> ids{0, 1, 2, 3, 4, 5, 6, 7};
  std::shuffle(ids.begin(), ids.end(), rng);
  m.points.resize(8);
  mesh::Hex h{};
  for (int n = 0; n < 8; ++n) {
    const auto& o = mesh::kHexCorner[n];
    m.points[ids[n]] = Vec3f(static_cast<float>(o[0] + jitter(rng)), static_cast<float>(o[1] + jitter(rng)),
                             static_cast<float>(o[2] + jitter(rng)));
    h[n] = ids[n];
  }
  m.cells.push_back(h);
  return m;
}

TEST(HexIntersect, SharedEdgeKernelEqualsTestingEachTriangleOnItsOwn) {
  // intersectCell evaluates each of the 18 edges once; the one-triangle-at-a-time test must give
  // the same hits, bit for bit, and the exits-only form exactly the exiting ones.
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int hitsSeen = 0;
  for (int c = 0; c < 200; ++c) {
    const mesh::HexMesh m = distortedCell(rng);
    const CellGeometry g(m);
    const mesh::Hex& nodes = m.cells[0];
    for (int i = 0; i < 50; ++i) {
      // Aim at a random point of the cell's box, or exactly at one of its corners.
      Vec3d target(u(rng), u(rng), u(rng));
      if (i % 5 == 0) target = m.points[nodes[static_cast<std::size_t>(i / 5 % 8)]].cast<double>();
      const Vec3d origin = Vec3d(0.5, 0.5, 0.5) + 3.0 * Vec3d(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5).normalized();
      const ShearedRay r(makeRay(origin, target));
      ShearedVertex v[8];
      for (unsigned k = 0; k < 8; ++k) v[k] = shearVertex(r, m.points[nodes[k]]);
      FaceHit expected[kMaxCellHits];
      int expectedCount = 0;
      for (unsigned face = 0; face < 6; ++face)
        for (unsigned which = 0; which < 2; ++which) {
          const SortedTriangle tri = g.triangle(0, face, which);
          FaceHit& h = expected[expectedCount];
          if (intersectSortedTriangle(v[tri.a], v[tri.b], v[tri.c], tri.odd, h.t, h.exiting)) {
            h.face = static_cast<std::uint8_t>(face);
            h.which = static_cast<std::uint8_t>(which);
            ++expectedCount;
          }
        }
      FaceHit all[kMaxCellHits], exits[kMaxCellHits];
      const int allCount = intersectCell(g, 0, r, all);
      const int exitCount = intersectCell<true>(g, 0, r, exits);
      ASSERT_EQ(allCount, expectedCount) << "cell " << c << " ray " << i;
      int e = 0;
      for (int k = 0; k < allCount; ++k) {
        EXPECT_EQ(all[k].t, expected[k].t);
        EXPECT_EQ(all[k].exiting, expected[k].exiting);
        EXPECT_EQ(all[k].face, expected[k].face);
        EXPECT_EQ(all[k].which, expected[k].which);
        if (!expected[k].exiting) continue;
        ASSERT_LT(e, exitCount);
        EXPECT_EQ(exits[e].t, expected[k].t);
        EXPECT_EQ(exits[e].face, expected[k].face);
        ++e;
      }
      EXPECT_EQ(e, exitCount);
      hitsSeen += allCount;
    }
  }
  EXPECT_GT(hitsSeen, 10000);
}

TEST(HexIntersect, DiagonalMaskNamesTheEdgeBothTrianglesOfAFaceShare) {
  std::mt19937_64 rng(5);
  for (int c = 0; c < 100; ++c) {
    const mesh::HexMesh m = distortedCell(rng);
    const CellGeometry g(m);
    const unsigned mask = g.diagonalMask(0);
    for (unsigned face = 0; face < 6; ++face) {
      const SortedTriangle t0 = g.triangle(0, face, 0), t1 = g.triangle(0, face, 1);
      const auto& q = kHexFaces[face];
      const bool odd = ((mask >> face) & 1u) != 0;
      const std::uint8_t d0 = odd ? q[1] : q[0], d1 = odd ? q[3] : q[2];
      const auto has = [](const SortedTriangle& t, std::uint8_t n) { return t.a == n || t.b == n || t.c == n; };
      EXPECT_TRUE(has(t0, d0) && has(t0, d1) && has(t1, d0) && has(t1, d1)) << "cell " << c << " face " << face;
    }
  }
}

/// The rank code as the pairwise comparison before issue 15 computed it (the reference): corner
/// j comes before corner i by x, then y, then z (float comparison), then global id or index,
/// then corner number.
std::uint32_t referenceRankCode(const mesh::HexMesh& mesh, mesh::CellId cell) {
  const mesh::Hex& nodes = mesh.cells[cell];
  const bool global = mesh.globalNodeIds.size() == mesh.points.size();
  const auto before = [&](unsigned j, unsigned i) {
    const Vec3f& a = mesh.points[nodes[j]];
    const Vec3f& b = mesh.points[nodes[i]];
    for (int axis = 0; axis < 3; ++axis)
      if (a[axis] != b[axis]) return a[axis] < b[axis];
    const std::int64_t kj = global ? mesh.globalNodeIds[nodes[j]] : static_cast<std::int64_t>(nodes[j]);
    const std::int64_t ki = global ? mesh.globalNodeIds[nodes[i]] : static_cast<std::int64_t>(nodes[i]);
    return kj < ki || (kj == ki && j < i);
  };
  std::uint32_t code = 0;
  for (unsigned i = 0; i < 8; ++i) {
    std::uint32_t rank = 0;
    for (unsigned j = 0; j < 8; ++j) rank += j != i && before(j, i) ? 1u : 0u;
    code |= rank << (3u * i);
  }
  return code;
}

/// Expects every triangle and diagonal of every cell of `g` to be those of the reference ranks.
void expectReferenceTriangleCodes(const mesh::HexMesh& m) {
  const CellGeometry g(m);
  std::size_t mismatches = 0;
  for (mesh::CellId c = 0; c < m.cells.size(); ++c) {
    const std::uint32_t ranks = referenceRankCode(m, c);
    unsigned mask = 0;
    for (unsigned face = 0; face < 6; ++face) {
      mask |= (faceSplitCorner(ranks, face) & 1u) << face;
      for (unsigned which = 0; which < 2; ++which) {
        const SortedTriangle want = faceTriangle(ranks, face, which), got = g.triangle(c, face, which);
        mismatches += want.a != got.a || want.b != got.b || want.c != got.c || want.odd != got.odd ? 1 : 0;
      }
    }
    mismatches += g.diagonalMask(c) != mask ? 1 : 0;
    // The exit test's view: half h of face f on its diagonal d is (q_d, q_d+1, q_d+2) for h = 0
    // and (q_d, q_d+2, q_d+3) for h = 1, whichever corner is lowest; the triangle it names by
    // `which` has exactly those corners.
    for (unsigned face = 0; face < 6; ++face) {
      const auto& q = kHexFaces[face];
      const unsigned d = (mask >> face) & 1u;
      for (unsigned half = 0; half < 2; ++half) {
        const unsigned corners = 1u << q[d] | 1u << q[(d + 1 + half) % 4] | 1u << q[(d + 2 + half) % 4];
        unsigned which = 9;
        const SortedTriangle got = g.diagonalTriangle(c, face, half, which);
        const SortedTriangle want = faceTriangle(ranks, face, which < 2 ? which : 0);
        mismatches += which > 1 || (1u << got.a | 1u << got.b | 1u << got.c) != corners || want.a != got.a ||
                              want.b != got.b || want.c != got.c || want.odd != got.odd
                          ? 1
                          : 0;
      }
    }
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(HexIntersect, TriangleCodesEqualThoseOfThePairwiseNodeOrder) {
  // Coordinates from a small set, so that corners often tie in x, in x and y, or in all three
  // (repeated positions, degenerate cells); signed zeros, denormals and NaNs among them (the
  // bounds skip NaNs; an infinite coordinate is refused before the codes).
  const float values[] = {-1.0f, -0.0f, 0.0f, 0.5f, 1.0f, 1e-40f, -1e-40f, 3.0f, 2.0f,
                          std::numeric_limits<float>::quiet_NaN()};
  std::mt19937_64 rng(21);
  for (int variant = 0; variant < 3; ++variant) {
    mesh::HexMesh m;
    for (int n = 0; n < 400; ++n) {
      const std::size_t range = variant == 0 ? 9 : 10;  // variant 0: no NaNs
      m.points.emplace_back(values[rng() % range], values[rng() % range], values[rng() % range]);
    }
    for (int c = 0; c < 20000; ++c) {
      mesh::Hex h{};
      for (mesh::NodeId& node : h) node = static_cast<mesh::NodeId>(rng() % m.points.size());
      if (c % 7 == 0) h[rng() % 8] = h[rng() % 8];  // a repeated node
      m.cells.push_back(h);
    }
    if (variant == 2) {  // ties broken by global ids, here in the reverse of the index order
      for (std::size_t n = 0; n < m.points.size(); ++n) m.globalNodeIds.push_back(1000 - static_cast<std::int64_t>(n));
    }
    SCOPED_TRACE(variant);
    expectReferenceTriangleCodes(m);
  }
  // A regular jittered grid too: the common case, no ties.
  mesh::HexMesh grid;
  std::uniform_real_distribution<float> jitter(-0.2f, 0.2f);
  const int n = 12;
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        grid.points.emplace_back(static_cast<float>(i) + jitter(rng), static_cast<float>(j) + jitter(rng),
                                 static_cast<float>(k) + jitter(rng));
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        mesh::Hex h{};
        for (int c = 0; c < 8; ++c) {
          const auto& o = mesh::kHexCorner[c];
          h[c] = static_cast<mesh::NodeId>((i + o[0]) + (n + 1) * ((j + o[1]) + (n + 1) * (k + o[2])));
        }
        grid.cells.push_back(h);
      }
  expectReferenceTriangleCodes(grid);
}

}  // namespace
}  // namespace vrf::accel
