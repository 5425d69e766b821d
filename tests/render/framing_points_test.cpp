#include "vrf/render/framing_points.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "vrf/parallel/local_communicator.h"
#include "vrf/render/camera_framing.h"

namespace vrf::render {
namespace {

/// Nodes on the sphere of radius `r` about the origin: a latitude-longitude net.
std::vector<Vec3f> sphereNodes(double r) {
  std::vector<Vec3f> nodes;
  for (int i = 0; i <= 48; ++i)
    for (int j = 0; j < 96; ++j) {
      const double theta = std::numbers::pi * i / 48, phi = 2.0 * std::numbers::pi * j / 96;
      nodes.emplace_back(static_cast<float>(r * std::sin(theta) * std::cos(phi)),
                         static_cast<float>(r * std::sin(theta) * std::sin(phi)), static_cast<float>(r * std::cos(theta)));
    }
  return nodes;
}

Bounds3f boundsOf(const std::vector<Vec3f>& nodes) {
  Bounds3f b;
  for (const Vec3f& p : nodes) b.extend(p);
  return b;
}

/// The points' hull holds every node: in every direction the points reach at least as far as the
/// nodes (their support functions), and at most one grid-cell diagonal farther.
TEST(FramingPoints, TheirHullHoldsEveryNode) {
  const std::vector<Vec3f> nodes = sphereNodes(2.0f);
  const std::vector<Vec3d> points = framingPoints(framingOccupancy(nodes, boundsOf(nodes)));
  ASSERT_FALSE(points.empty());
  const Vec3d directions[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {1, -1, 1}, {-1, 2, 3}, {0.3, -0.7, 0.2}};
  for (const Vec3d& dir : directions)
    for (const double sign : {1.0, -1.0}) {
      const Vec3d d = sign * dir.normalized();
      double nodeMax = -1e300, pointMax = -1e300;
      for (const Vec3f& p : nodes) nodeMax = std::max(nodeMax, p.cast<double>().dot(d));
      for (const Vec3d& p : points) pointMax = std::max(pointMax, p.dot(d));
      EXPECT_GE(pointMax, nodeMax - 1e-6);
      // ... and overshoots by at most one cell diagonal (extent 4 over 32 cells).
      EXPECT_LE(pointMax, nodeMax + std::sqrt(3.0) * 4.0 / kFramingGridCells + 1e-6);
    }
}

/// An orthographic sphere of radius R seen along a diagonal of its bounding box fills the fraction
/// with its outline (R / fraction), not with the box's corners (sqrt(2) R / fraction), to within
/// one grid cell.
TEST(FramingPoints, ASphereIsFramedByItsOutlineNotItsBoundingBox) {
  const double r = 2.0;
  const std::vector<Vec3f> nodes = sphereNodes(r);
  const Bounds3f bounds = boundsOf(nodes);
  const std::vector<Vec3d> points = framingPoints(framingOccupancy(nodes, bounds));
  FramingView view;
  view.projection = Projection::Orthographic;
  view.viewDirection = Vec3d(1.0, 1.0, 0.0);
  view.hullPoints = points;
  const double scale = fitBounds(bounds, view).parallelScale;
  EXPECT_GE(scale, r / kFramingFraction * (1.0 - 1e-6));
  EXPECT_LE(scale, (r + std::sqrt(3.0) * 2.0 * r / kFramingGridCells) / kFramingFraction);
  view.hullPoints = {};
  EXPECT_NEAR(fitBounds(bounds, view).parallelScale, std::sqrt(2.0) * r / kFramingFraction, 1e-5);
}

/// A box-shaped mesh frames exactly as its bounds do, in both projections.
TEST(FramingPoints, ABoxFramesExactlyAsItsBounds) {
  std::vector<Vec3f> nodes;
  for (int i = 0; i <= 10; ++i)
    for (int j = 0; j <= 5; ++j)
      for (int k = 0; k <= 3; ++k) nodes.emplace_back(-1.0f + 0.3f * static_cast<float>(i), 0.5f + 0.1f * static_cast<float>(j),
                                                     2.0f + 0.7f * static_cast<float>(k));
  const Bounds3f bounds = boundsOf(nodes);
  const std::vector<Vec3d> points = framingPoints(framingOccupancy(nodes, bounds));
  for (const Projection projection : {Projection::Perspective, Projection::Orthographic}) {
    FramingView view;
    view.projection = projection;
    view.viewDirection = Vec3d(0.4, 1.0, -0.2);
    view.aspect = 1.5;
    const CameraDesc byCorners = fitBounds(bounds, view);
    view.hullPoints = points;
    const CameraDesc byPoints = fitBounds(bounds, view);
    EXPECT_EQ(byPoints.position, byCorners.position);
    EXPECT_EQ(byPoints.parallelScale, byCorners.parallelScale);
  }
}

/// Ranks that each hold part of the nodes agree, after merging, on the one-process points.
TEST(FramingPoints, MergedRanksGiveTheOneProcessPoints) {
  const std::vector<Vec3f> nodes = sphereNodes(1.0f);
  const Bounds3f bounds = boundsOf(nodes);
  const std::vector<Vec3d> serial = framingPoints(framingOccupancy(nodes, bounds));
  std::vector<std::vector<Vec3d>> perRank(3);
  parallel::LocalGroup::run(3, [&](parallel::Communicator& comm) {
    std::vector<Vec3f> mine;
    for (std::size_t n = static_cast<std::size_t>(comm.rank()); n < nodes.size(); n += 3) mine.push_back(nodes[n]);
    FramingOccupancy occupancy = framingOccupancy(mine, bounds);
    mergeFramingOccupancy(occupancy, comm);
    perRank[static_cast<std::size_t>(comm.rank())] = framingPoints(occupancy);
  });
  for (const std::vector<Vec3d>& points : perRank) EXPECT_EQ(points, serial);
}

TEST(FramingPoints, EmptyBoundsGiveNoPoints) {
  EXPECT_TRUE(framingPoints(framingOccupancy({}, Bounds3f{})).empty());
}

}  // namespace
}  // namespace vrf::render
