#include "vrf/parallel/kd_decomposition.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "vrf/core/error.h"

namespace vrf::parallel {
namespace {

std::vector<Vec3f> randomPoints(std::size_t count, const Vec3f& size, std::uint32_t seed) {
  std::mt19937 random(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  std::vector<Vec3f> points(count);
  for (Vec3f& p : points) p = Vec3f(unit(random), unit(random), unit(random)).cwiseProduct(size);
  return points;
}

/// Centroids of an nx x ny x nz grid of unit cells: many centroids share each coordinate plane.
std::vector<Vec3f> gridCentroids(int nx, int ny, int nz) {
  std::vector<Vec3f> points;
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
        points.emplace_back(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f,
                            static_cast<float>(z) + 0.5f);
  return points;
}

double countRatio(const KdDecomposition& kd) {
  const std::vector<std::size_t> counts = kd.blockPointCounts();
  const auto [low, high] = std::minmax_element(counts.begin(), counts.end());
  return static_cast<double>(*high) / static_cast<double>(*low);
}

bool contains(const Bounds3f& box, const Vec3f& p, const Bounds3f& domain) {
  // Half-open boxes [lower, upper), closed at the domain's upper faces.
  for (int a = 0; a < 3; ++a) {
    if (p[a] < box.lower[a]) return false;
    if (p[a] > box.upper[a] || (p[a] == box.upper[a] && box.upper[a] < domain.upper[a])) return false;
  }
  return true;
}

TEST(KdDecomposition, BalancesRandomPointsForEveryBlockCount) {
  const std::vector<Vec3f> points = randomPoints(8000, Vec3f(4.0f, 1.0f, 2.0f), 11);
  for (int blocks = 1; blocks <= 16; ++blocks) {
    const KdDecomposition kd(points, {}, blocks);
    ASSERT_EQ(kd.blockCount(), blocks);
    const std::vector<std::size_t> counts = kd.blockPointCounts();
    for (std::size_t count : counts) {  // distinct coordinates: each split is off by < 1 point
      EXPECT_NEAR(static_cast<double>(count), 8000.0 / blocks, 2.0) << blocks << " blocks";
    }
    for (std::size_t i = 0; i < points.size(); ++i) ASSERT_EQ(kd.locate(points[i]), kd.pointBlocks()[i]);
  }
}

TEST(KdDecomposition, KeepsGridLayersTogetherAndStaysBalanced) {
  const std::vector<Vec3f> points = gridCentroids(24, 20, 16);  // 7680 cells
  double worst = 1.0;
  for (int blocks = 1; blocks <= 16; ++blocks) {
    const KdDecomposition kd(points, {}, blocks);
    worst = std::max(worst, countRatio(kd));
    // Split planes fall halfway between centroid layers, i.e. on cell faces.
    for (const KdNode& node : kd.nodes()) {
      if (!node.isLeaf()) {
        EXPECT_EQ(node.split, std::floor(node.split)) << blocks << " blocks";
      }
    }
    for (std::size_t i = 0; i < points.size(); ++i) ASSERT_EQ(kd.locate(points[i]), kd.pointBlocks()[i]);
  }
  // Whole layers only, so some counts cannot split evenly: 15 blocks is the worst at 1.35 (a
  // node of 3 blocks over 5 layers of 384 cells gets 2 : 3 layers).
  EXPECT_LE(worst, 1.36);
}

TEST(KdDecomposition, BoxesPartitionTheDomain) {
  const std::vector<Vec3f> points = randomPoints(3000, Vec3f(2.0f, 3.0f, 1.0f), 5);
  const Bounds3f domain{Vec3f(-1.0f, -1.0f, -1.0f), Vec3f(3.0f, 4.0f, 2.0f)};
  const std::vector<Vec3f> probes = randomPoints(4000, Vec3f(4.0f, 5.0f, 3.0f), 6);
  for (int blocks : {1, 2, 3, 5, 7, 8, 13, 16}) {
    const KdDecomposition kd(points, {}, blocks, domain);
    double volume = 0.0;
    for (const Bounds3f& box : kd.boxes()) {
      const Vec3f extent = box.upper - box.lower;
      EXPECT_GT(extent.minCoeff(), 0.0f);
      EXPECT_TRUE((box.lower.array() >= domain.lower.array()).all());
      EXPECT_TRUE((box.upper.array() <= domain.upper.array()).all());
      volume += extent.cast<double>().prod();
    }
    EXPECT_NEAR(volume, 4.0 * 5.0 * 3.0, 1e-4) << blocks;
    for (const Vec3f& offset : probes) {
      const Vec3f p = domain.lower + offset;
      int inside = 0;
      int block = -1;
      for (int b = 0; b < blocks; ++b)
        if (contains(kd.boxes()[static_cast<std::size_t>(b)], p, domain)) {
          ++inside;
          block = b;
        }
      ASSERT_EQ(inside, 1) << blocks << " blocks";
      EXPECT_EQ(kd.locate(p), block);
    }
  }
}

/// For every pair of boxes separated by an axis plane, the box on the viewer's side must come
/// first. side(axis, low, high) says where the viewer is for the slab between the lower box's
/// upper face `low` and the upper box's lower face `high`: -1 below, +1 above, 0 inside the slab or
/// undecided (then no ray from the viewer meets both boxes, so either order is right). Boxes
/// separated along several axes are checked only when every axis names the same box first;
/// otherwise, too, no ray meets both.
/// Returns the number of pairs in the wrong order.
template <typename Side>
int misorderedPairs(const KdDecomposition& kd, const std::vector<int>& order, const Side& side) {
  std::vector<int> position(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) position[static_cast<std::size_t>(order[i])] = static_cast<int>(i);
  const std::vector<Bounds3f>& boxes = kd.boxes();
  int checked = 0;
  int wrong = 0;
  for (std::size_t a = 0; a < boxes.size(); ++a) {
    for (std::size_t b = a + 1; b < boxes.size(); ++b) {
      int votes = 0;  // +1 for each axis that puts a first, -1 for b first
      int planes = 0;
      for (int axis = 0; axis < 3; ++axis) {
        if (boxes[a].upper[axis] <= boxes[b].lower[axis]) {  // a below b
          ++planes;
          votes -= side(axis, boxes[a].upper[axis], boxes[b].lower[axis]);
        } else if (boxes[b].upper[axis] <= boxes[a].lower[axis]) {  // b below a
          ++planes;
          votes += side(axis, boxes[b].upper[axis], boxes[a].lower[axis]);
        }
      }
      if (planes == 0 || std::abs(votes) != planes) continue;
      ++checked;
      if ((votes > 0) != (position[a] < position[b])) ++wrong;
    }
  }
  if (boxes.size() > 1) {
    EXPECT_GT(checked, 0);
  }
  return wrong;
}

TEST(KdDecomposition, PerspectiveOrderPutsTheEyesSideFirst) {
  const std::vector<Vec3f> points = randomPoints(2000, Vec3f(3.0f, 2.0f, 1.0f), 9);
  // Eyes inside and far outside the domain.
  const std::vector<Vec3f> eyes = randomPoints(40, Vec3f(9.0f, 8.0f, 7.0f), 10);
  for (int blocks : {1, 2, 3, 4, 6, 7, 11, 16}) {
    const KdDecomposition kd(points, {}, blocks);
    for (const Vec3f& offset : eyes) {
      const Vec3f eye = offset - Vec3f(3.0f, 3.0f, 3.0f);
      const std::vector<int> order = kd.visibilityOrder(eye);
      std::vector<int> sorted = order;
      std::sort(sorted.begin(), sorted.end());
      for (int b = 0; b < blocks; ++b) ASSERT_EQ(sorted[static_cast<std::size_t>(b)], b);
      const auto side = [&](int axis, float low, float high) {
        return eye[axis] < low ? -1 : (eye[axis] > high ? 1 : 0);
      };
      EXPECT_EQ(misorderedPairs(kd, order, side), 0) << blocks << " blocks";
      if (blocks > 1) {
        EXPECT_GT(misorderedPairs(kd, {order.rbegin(), order.rend()}, side), 0);
      }
    }
  }
}

TEST(KdDecomposition, OrthographicOrderFacesTheViewer) {
  const std::vector<Vec3f> points = randomPoints(2000, Vec3f(1.0f, 2.0f, 3.0f), 12);
  std::mt19937 random(13);
  std::normal_distribution<float> normal;
  for (int blocks : {2, 5, 8, 9, 16}) {
    const KdDecomposition kd(points, {}, blocks);
    for (int view = 0; view < 30; ++view) {
      const Vec3f direction(normal(random), normal(random), normal(random));
      // Looking along +axis, the viewer sits on the lower side of every plane.
      const auto side = [&](int axis, float, float) {
        return direction[axis] > 0.0f ? -1 : (direction[axis] < 0.0f ? 1 : 0);
      };
      const std::vector<int> order = kd.visibilityOrderOrthographic(direction);
      EXPECT_EQ(misorderedPairs(kd, order, side), 0) << blocks << " blocks";
      EXPECT_GT(misorderedPairs(kd, {order.rbegin(), order.rend()}, side), 0);
    }
  }
  // Looking down -z: the block at the top (highest z) comes first.
  const KdDecomposition slabs(gridCentroids(1, 1, 4), {}, 4);
  EXPECT_EQ(slabs.visibilityOrderOrthographic(Vec3f(0.0f, 0.0f, -1.0f)), (std::vector<int>{3, 2, 1, 0}));
  EXPECT_EQ(slabs.visibilityOrder(Vec3f(0.5f, 0.5f, 2.2f)), (std::vector<int>{2, 3, 1, 0}));
}

TEST(KdDecomposition, BalancesWeightsRatherThanCounts) {
  const std::vector<Vec3f> points = randomPoints(6000, Vec3f(2.0f, 1.0f, 1.0f), 14);
  std::vector<double> weights;
  for (const Vec3f& p : points) weights.push_back(p.x() < 1.0f ? 3.0 : 1.0);
  const KdDecomposition kd(points, weights, 4);
  double total = 0.0;
  for (double w : weights) total += w;
  for (double w : kd.blockWeights()) EXPECT_NEAR(w, total / 4.0, 3.0);
  const std::vector<std::size_t> counts = kd.blockPointCounts();
  EXPECT_GT(*std::max_element(counts.begin(), counts.end()), 2 * *std::min_element(counts.begin(), counts.end()));
}

TEST(KdDecomposition, HandlesFewerPointsThanBlocks) {
  const std::vector<Vec3f> points{Vec3f(0.0f, 0.0f, 0.0f), Vec3f(1.0f, 1.0f, 1.0f)};
  const KdDecomposition kd(points, {}, 5);
  const std::vector<std::size_t> counts = kd.blockPointCounts();
  EXPECT_EQ(counts[0] + counts[1] + counts[2] + counts[3] + counts[4], 2u);
  EXPECT_NE(kd.pointBlocks()[0], kd.pointBlocks()[1]);
  EXPECT_EQ(kd.visibilityOrder(Vec3f(5.0f, 5.0f, 5.0f)).size(), 5u);
}

TEST(KdDecomposition, RejectsBadArguments) {
  const std::vector<Vec3f> points{Vec3f::Zero(), Vec3f::Ones()};
  EXPECT_THROW(KdDecomposition(points, {}, 0), InternalError);
  EXPECT_THROW(KdDecomposition(points, std::vector<double>{1.0}, 2), InternalError);
  EXPECT_THROW(KdDecomposition(points, std::vector<double>{1.0, -1.0}, 2), InternalError);
}

}  // namespace
}  // namespace vrf::parallel
