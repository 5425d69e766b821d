#include "vrf/render/camera_framing.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "support/temp_directory.h"
#include "vrf/image/exr.h"
#include "vrf/render/render_job.h"
#include "vrf/render/scene.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;

Bounds3f box(const Vec3f& lower, const Vec3f& upper) {
  Bounds3f b;
  b.extend(lower);
  b.extend(upper);
  return b;
}

/// The largest |screen x| and |screen y| (in units of the image's half-width and half-height) of
/// the eight corners of `b` as the camera `desc` projects them for an image of `aspect`.
std::pair<double, double> projectedHalfExtents(const CameraDesc& desc, const Bounds3f& b, double aspect) {
  const Vec3d forward = (desc.focalPoint - desc.position).normalized();
  const Vec3d right = forward.cross(desc.viewUp).normalized(), up = right.cross(forward);
  const double tanHalf = std::tan(desc.viewAngle * std::numbers::pi / 360.0);
  double x = 0.0, y = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3d p((corner & 1) ? b.upper.x() : b.lower.x(), (corner & 2) ? b.upper.y() : b.lower.y(),
                  (corner & 4) ? b.upper.z() : b.lower.z());
    const Vec3d q = p - desc.position;
    if (desc.projection == Projection::Perspective) {
      x = std::max(x, std::abs(q.dot(right)) / q.dot(forward) / (aspect * tanHalf));
      y = std::max(y, std::abs(q.dot(up)) / q.dot(forward) / tanHalf);
    } else {
      x = std::max(x, std::abs(q.dot(right)) / (aspect * desc.parallelScale));
      y = std::max(y, std::abs(q.dot(up)) / desc.parallelScale);
    }
  }
  return {x, y};
}

TEST(CameraFraming, APerspectiveBoxSeenSideOnReachesTheFractionAcrossItsLongSide) {
  // The channel395 box, 4 x 2 x 2, looked at along +y from its long side, square image: the near
  // face's corners (2 either side of the centre, 1 nearer than it) limit the view, so
  // distance = 2 / (0.9 tan 15°) + 1, with tan 15° = 2 - sqrt(3).
  const Bounds3f b = box({0, 0, 0}, {4, 2, 2});
  FramingView view;
  const CameraDesc d = fitBounds(b, view);
  const double expected = 2.0 / (0.9 * (2.0 - std::sqrt(3.0))) + 1.0;
  EXPECT_NEAR((d.position - d.focalPoint).norm(), expected, 1e-9);
  EXPECT_NEAR(d.position.y(), 1.0 - expected, 1e-9);
  EXPECT_NEAR(d.focalPoint.x(), 2.0, 1e-12);
  const auto [x, y] = projectedHalfExtents(d, b, 1.0);
  EXPECT_NEAR(x, kFramingFraction, 1e-9);
  EXPECT_NEAR(y, 1.0 / ((expected - 1.0) * (2.0 - std::sqrt(3.0))), 1e-9);  // the near face's half height 1
  EXPECT_LT(y, x);
}

TEST(CameraFraming, OrthographicFitsTheLimitingDimensionForAnyAspect) {
  const Bounds3f b = box({0, 0, 0}, {4, 2, 2});
  FramingView view;
  view.projection = Projection::Orthographic;
  // Square: the 4-wide side limits (half 2), parallel scale 2 / 0.9.
  EXPECT_NEAR(fitBounds(b, view).parallelScale, 2.0 / 0.9, 1e-12);
  // 3:1 wide: half-width 3 s >= 2 / 0.9 and half-height s >= 1 / 0.9: the height limits.
  view.aspect = 3.0;
  const CameraDesc wide = fitBounds(b, view);
  EXPECT_NEAR(wide.parallelScale, 1.0 / 0.9, 1e-12);
  const auto [x, y] = projectedHalfExtents(wide, b, 3.0);
  EXPECT_NEAR(y, kFramingFraction, 1e-12);
  EXPECT_NEAR(x, 2.0 / 3.0 * kFramingFraction, 1e-12);
  // The camera stands outside the box whatever the scale.
  EXPECT_LT(wide.position.y(), 0.0);
}

TEST(CameraFraming, AnOrbitIsFittedFromEveryFrameDirection) {
  // Long along the view (4 deep, 2 wide): side-on after a quarter turn, so an orbit needs the
  // scale of the long side, a single view only that of the short one.
  const Bounds3f b = box({0, 0, 0}, {2, 4, 2});
  FramingView view;
  view.projection = Projection::Orthographic;
  EXPECT_NEAR(fitBounds(b, view).parallelScale, 1.0 / 0.9, 1e-12);
  const std::vector<double> quarterTurns{0.0, 90.0, 180.0, 270.0};
  view.orbitDegrees = quarterTurns;
  const CameraDesc d = fitBounds(b, view);
  EXPECT_NEAR(d.parallelScale, 2.0 / 0.9, 1e-12);
  const auto [x, y] = projectedHalfExtents(orbit(d, 90.0), b, 1.0);
  EXPECT_NEAR(x, kFramingFraction, 1e-9);
  EXPECT_NEAR(y, 0.45, 1e-9);
}

TEST(CameraFraming, AVeryWideAngleKeepsTheEyeOutsideTheBox) {
  const Bounds3f b = box({-1, -1, -1}, {1, 1, 1});
  FramingView view;
  view.viewAngle = 178.0;
  const CameraDesc d = fitBounds(b, view);
  EXPECT_GT((d.focalPoint - d.position).norm(), 1.0);  // beyond the near face at distance 1
}

/// Columns and rows that hold any covered pixel (A > 0) of a rendered frame.
std::pair<int, int> coveredExtent(const image::Image& img) {
  const int a = img.channel("A");
  int x0 = img.width(), x1 = -1, y0 = img.height(), y1 = -1;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x)
      if (img.at(x, y, a) > 0.0f) {
        x0 = std::min(x0, x), x1 = std::max(x1, x);
        y0 = std::min(y0, y), y1 = std::max(y1, y);
      }
  return {x1 - x0 + 1, y1 - y0 + 1};
}

TEST(CameraFraming, TheAutomaticCameraPutsTheRenderedBoxAtTheFraction) {
  // toy-cases meshes the box [0,3] x [0,1]^2, seen in scalar mode with one opacity everywhere (so
  // every ray through the box covers its pixel; a fine step, so that the short chords past a
  // perspective silhouette hold a sample too); a 90 x 60 image (aspect 1.5) seen along +y. The
  // expected extents follow from the geometry alone. Orthographic: scale = max(0.5, 1.5 / 1.5) / 0.9
  // = 10/9, so the box spans 3 / (2 · 1.5 · 10/9) = 0.9 of the width and 1 / (2 · 10/9) = 0.45 of
  // the height. Perspective: the near face (y = 0, half a unit before the centre) limits, at
  // distance D = 1.5 / (0.9 · 1.5 · tan 15°) + 0.5; it spans 0.9 of the width and
  // 0.5 / ((D - 0.5) tan 15°) of the half-height.
  const double tan15 = 2.0 - std::sqrt(3.0);
  const double distance = 1.5 / (0.9 * 1.5 * tan15) + 0.5;
  const struct {
    const char* projection;
    double width, height;
  } cases[] = {{"orthographic", 0.9, 0.45}, {"perspective", 0.9, 0.5 / ((distance - 0.5) * tan15)}};
  for (const auto& c : cases) {
    const fs::path dir = test::makeTempDirectory("framing");
    const SceneDesc scene = parseScene(R"({"input": {"generator": "toy-cases", "resolution": [6, 2, 2]},
                                           "model": "scalar", "image": {"width": 90, "height": 60, "png": false},
                                           "sampling": {"step": 0.01},
                                           "transfer_function": {"opacities": [[-1e9, 0.5], [1e9, 0.5]]}})",
                                       "test",
                                       {std::string("camera.projection=") + c.projection,
                                        std::string("output=\"") + (dir / "f.exr").string() + "\""});
    RenderJobOptions options;
    options.quiet = true;
    runRenderJob(scene, options);
    const auto [columns, rows] = coveredExtent(image::readExr(dir / "f.exr"));
    // One ray per pixel centre: the count is the extent in pixels to within a pixel at each edge.
    EXPECT_NEAR(columns, c.width * 90, 2.0) << c.projection;
    EXPECT_NEAR(rows, c.height * 60, 2.0) << c.projection;
    fs::remove_all(dir);
  }
}

}  // namespace
}  // namespace vrf::render
