#include "vrf/render/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "vrf/core/error.h"

namespace vrf::render {
namespace {

TEST(Camera, PerspectiveCentreRayLooksAtFocalPointAndEdgesMatchViewAngle) {
  CameraDesc d;
  d.position = {0, -4, 0};
  d.focalPoint = {0, 0, 0};
  d.viewUp = {0, 0, 1};
  d.viewAngle = 60.0;
  const Camera cam(d, 200, 100);
  const CameraRay centre = cam.ray(100, 50);
  EXPECT_NEAR((centre.direction - Vec3d(0, 1, 0)).norm(), 0.0, 1e-15);
  EXPECT_EQ(centre.origin, d.position);
  // Top edge of the image: 30 degrees above the axis; right edge: atan(2 tan 30°) to the right.
  const CameraRay top = cam.ray(100, 0);
  EXPECT_NEAR(std::atan2(top.direction.z(), top.direction.y()), std::numbers::pi / 6, 1e-12);
  const CameraRay right = cam.ray(200, 50);
  EXPECT_NEAR(std::atan2(right.direction.x(), right.direction.y()), std::atan(2 * std::tan(std::numbers::pi / 6)), 1e-12);
  EXPECT_NEAR(right.direction.norm(), 1.0, 1e-15);
}

TEST(Camera, OrthographicRaysAreParallelAndSpanTwiceTheParallelScale) {
  CameraDesc d;
  d.position = {0, 0, 10};
  d.focalPoint = {0, 0, 0};
  d.viewUp = {0, 1, 0};
  d.parallelScale = 3.0;
  d.projection = Projection::Orthographic;
  const Camera cam(d, 64, 64);
  const CameraRay top = cam.ray(32, 0), bottom = cam.ray(32, 64);
  EXPECT_EQ(top.direction, Vec3d(0, 0, -1));
  EXPECT_EQ(bottom.direction, Vec3d(0, 0, -1));
  EXPECT_NEAR(top.origin.y() - bottom.origin.y(), 6.0, 1e-12);
  EXPECT_NEAR(top.origin.z(), 10.0, 1e-12);
}

TEST(Camera, RejectsDegenerateFrames) {
  CameraDesc d;
  d.position = d.focalPoint = {1, 1, 1};
  EXPECT_THROW(Camera(d, 8, 8), InputError);
  d.position = {0, 0, 5};
  d.focalPoint = {0, 0, 0};
  d.viewUp = {0, 0, 1};
  EXPECT_THROW(Camera(d, 8, 8), InputError);
}

TEST(Camera, FrameBoundsFitsTheBoundingSphereAndOrbitKeepsDistance) {
  Bounds3f b;
  b.extend(Vec3f(-1, -1, -1));
  b.extend(Vec3f(1, 1, 1));
  const CameraDesc d = frameBounds(b, Vec3d(0, 1, 0), Vec3d(0, 0, 1), 30.0, Projection::Perspective);
  EXPECT_NEAR((d.position - d.focalPoint).norm(), std::sqrt(3.0) / std::sin(std::numbers::pi / 12), 1e-12);
  const CameraDesc o = orbit(d, 90.0);
  EXPECT_NEAR((o.position - o.focalPoint).norm(), (d.position - d.focalPoint).norm(), 1e-12);
  EXPECT_NEAR(o.position.z(), d.position.z(), 1e-12);
  EXPECT_NEAR(o.position.dot(d.position), 0.0, 1e-9);
}

}  // namespace
}  // namespace vrf::render
