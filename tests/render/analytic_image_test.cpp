// Whole images checked against closed-form Beer–Lambert colours, not against anything vrf wrote.
//
// A constant transfer function (one colour c, one opacity a per unit distance u) gives every
// sample the same extinction sigma = -ln(1 - a)/u and colour c, whatever the field, so the
// emission–absorption integral along a ray is exact: premultiplied colour c·(1 - exp(-sigma·L)),
// alpha 1 - exp(-sigma·L), with L the ray's chord through the mesh. For a box the chord comes from
// a slab test written here; the camera rays from the ParaView camera convention written out here
// too (pixel centres, y down, vertical view angle, parallel scale = half the view height), so
// neither the camera nor the traversal under test supplies its own expectation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "support/box_chord.h"

#include "vrf/accel/cell_traversal.h"
#include "vrf/gen/generator.h"
#include "vrf/render/sample_lattice.h"
#include "vrf/render/volume_renderer.h"

namespace vrf::render {
namespace {

constexpr double kOpacity = 0.5, kUnitDistance = 1.0;  // sigma = ln 2 per unit length
const Vec3d kColour(0.9, 0.5, 0.2);
/// The image stores float: rounding a value in [0, 1) to float errs by at most 2^-25 (half an ulp
/// below 1), and that is what is measured (2.97e-8 orthographic, 2.98e-8 perspective, both
/// channels). The double-precision integration itself adds less than 1e-10 (the segments
/// partition the chord, so their optical depths sum to sigma·L up to double round-off).
constexpr double kBeerLambertImageBound = 0x1p-25 + 1e-10;

/// The box [-1, 1]^3 as an 8 x 6 x 5 mesh, interior nodes jittered (the boundary stays flat),
/// so rays cross many cells of different shapes and the chord is the box's.
mesh::HexMesh jitteredBox() {
  gen::GenerateOptions g;
  g.flow = "linear";
  g.parameters["J0"] = "0,1,0,0,0,0,0,0,0";
  g.resolution = std::array<int, 3>{8, 6, 5};
  g.jitter = 0.12;
  g.seed = 11;
  return gen::generateMesh(g);
}

SceneDesc uniformScene() {
  SceneDesc s = parseScene(R"({"input": "unused.vtu", "model": "scalar"})", "test");
  s.transferFunction.colors = {{-1e9, kColour.x(), kColour.y(), kColour.z()},
                               {1e9, kColour.x(), kColour.y(), kColour.z()}};
  s.transferFunction.opacities = {{-1e9, kOpacity}, {1e9, kOpacity}};
  s.transferFunction.unitDistance = kUnitDistance;
  s.optics.background = {0.0, 0.0, 0.0};
  return s;
}

struct Ray {
  Vec3d origin, direction;
};

/// The ray through the centre of pixel (x, y) by the ParaView convention, derived here.
Ray pixelRay(const CameraDesc& d, int width, int height, int x, int y) {
  const Vec3d forward = (d.focalPoint - d.position).normalized();
  const Vec3d right = forward.cross(d.viewUp).normalized();
  const Vec3d up = right.cross(forward);
  const double sx = (2.0 * (x + 0.5) / width - 1.0) * double(width) / double(height);
  const double sy = 1.0 - 2.0 * (y + 0.5) / height;
  if (d.projection == Projection::Orthographic)
    return {d.position + d.parallelScale * (sx * right + sy * up), forward};
  const double h = std::tan(d.viewAngle * std::numbers::pi / 360.0);
  return {d.position, (forward + h * (sx * right + sy * up)).normalized()};
}

using Chord = test::BoxChord;

/// The part of the ray (t >= 0) inside [-1, 1]^3: the slab test (tests/support/box_chord.h).
Chord chordThroughBox(const Ray& ray) { return test::chordThroughUnitBox(ray.origin, ray.direction); }

/// Whether [enter, exit] holds a point of the pixel's sample lattice t_k = (k + o)·step, o the
/// pixel's offset (sample_lattice.h pixelLatticeOffset, the scene default `per-pixel`):
/// the renderer documents that a stretch shorter than the step without one contributes nothing
/// (stretch_segments.h, the grazing-ray limitation), so such a pixel is expected empty.
/// `ambiguous` is set when a lattice point lies within round-off of an end.
bool holdsLatticePoint(const Chord& chord, double step, double offset, bool& ambiguous) {
  const double k = std::ceil(chord.enter / step - offset);  // first lattice index at or after enter
  const double first = (k + offset) * step;
  const double slack = 1e-9 * std::max(1.0, chord.exit);
  ambiguous = std::abs(first - chord.exit) <= slack || std::abs(first - chord.enter) <= slack ||
              std::abs(first - step - chord.enter) <= slack;
  return first <= chord.exit;
}

struct ImageError {
  double colour = 0.0, alpha = 0.0;  ///< Max |rendered - closed form| over the pixels.
  int covered = 0, empty = 0;        ///< Pixels with a chord, and without.
  int grazing = 0;    ///< Pixels with a chord that holds no lattice point (expected empty).
  int ambiguous = 0;  ///< Pixels with a lattice point within round-off of the chord's end (skipped).
};

/// The uniform medium on `m` rendered at the mesh's default step, which `step` receives.
image::Image renderUniform(const mesh::HexMesh& m, const CameraDesc& desc, int width, int height, double& step) {
  const auto traversal = accel::makeCellTraversal(m);
  const SceneDesc scene = uniformScene();
  const PreparedField field = prepareField(m, scene, "test");
  RenderParameters p = resolveParameters(scene, field);  // the mesh's default step
  p.earlyTermination = 1.0;  // integrate every ray to the end
  step = p.step;
  const VolumeRenderer renderer(field, *traversal, p);
  FrameStats stats;
  return renderer.render(Camera(desc, width, height), stats);
}

ImageError compareWithBeerLambert(const CameraDesc& desc, int width, int height) {
  double step = 0.0;
  const image::Image img = renderUniform(jitteredBox(), desc, width, height, step);
  const double sigma = -std::log(1.0 - kOpacity) / kUnitDistance;
  ImageError e;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Chord chord = chordThroughBox(pixelRay(desc, width, height, x, y));
      const double length = std::max(0.0, chord.exit - chord.enter);
      bool ambiguous = false;
      const bool sampled = length > 0.0 && holdsLatticePoint(chord, step, pixelLatticeOffset(x, y), ambiguous);
      if (ambiguous) {
        ++e.ambiguous;
        continue;
      }
      (length > 0.0 ? e.covered : e.empty) += 1;
      e.grazing += length > 0.0 && !sampled;
      const double alpha = sampled ? 1.0 - std::exp(-sigma * length) : 0.0;
      e.alpha = std::max(e.alpha, std::abs(double(img.at(x, y, 3)) - alpha));
      for (int c = 0; c < 3; ++c)
        e.colour = std::max(e.colour, std::abs(double(img.at(x, y, c)) - kColour[c] * alpha));
    }
  return e;
}

TEST(AnalyticImage, OrthographicBoxIsBeerLambertAtEveryPixel) {
  CameraDesc d;
  d.position = {2.2, -4.0, 1.5};
  d.focalPoint = {0.05, 0.0, -0.1};
  d.viewUp = {0.1, 0.0, 1.0};
  d.projection = Projection::Orthographic;
  d.parallelScale = 1.9;
  const ImageError e = compareWithBeerLambert(d, 72, 56);
  EXPECT_GT(e.covered, 72 * 56 / 3);  // the box fills much of the view, and the corners are empty
  EXPECT_GT(e.empty, 0);
  EXPECT_LT(e.ambiguous, 3);
  EXPECT_LT(e.grazing, e.covered / 20);  // only silhouette pixels
  EXPECT_LE(e.alpha, kBeerLambertImageBound) << "colour error " << e.colour << ", " << e.grazing
                                             << " grazing and " << e.ambiguous << " ambiguous pixels";
  EXPECT_LE(e.colour, kBeerLambertImageBound);
}

TEST(AnalyticImage, PerspectiveBoxIsBeerLambertAtEveryPixel) {
  CameraDesc d;
  d.position = {-2.6, -3.4, 2.1};
  d.focalPoint = {0.0, 0.1, 0.0};
  d.viewUp = {0.0, 0.0, 1.0};
  d.viewAngle = 48.0;
  const ImageError e = compareWithBeerLambert(d, 64, 80);
  EXPECT_GT(e.covered, 64 * 80 / 3);
  EXPECT_GT(e.empty, 0);
  EXPECT_LT(e.ambiguous, 3);
  EXPECT_LT(e.grazing, e.covered / 20);  // only silhouette pixels
  EXPECT_LE(e.alpha, kBeerLambertImageBound) << "colour error " << e.colour << ", " << e.grazing
                                             << " grazing and " << e.ambiguous << " ambiguous pixels";
  EXPECT_LE(e.colour, kBeerLambertImageBound);
}

// The ball: gen's cubed-sphere ball (radius 2, hill flow's domain) has its boundary nodes on the
// sphere and bilinear faces between them, so its chord is known only up to the facets. Every
// point of a boundary face is a convex combination of its corners, so it lies in the half-space
// x·d >= R·cos(a) of the face's corner directions (d their normalised mean, a the largest angle
// from d to a corner): the mesh lies between the spheres of radius R_in = R·min cos(a) and R,
// and a pixel's alpha between the Beer–Lambert values of the two chords.
constexpr double kBallRadius = 2.0;

/// Chord of the ray through the sphere |x| = radius about the origin (0 when it misses).
double chordThroughSphere(const Ray& ray, double radius) {
  const double b = ray.origin.dot(ray.direction);
  const double disc = b * b - (ray.origin.squaredNorm() - radius * radius);
  if (disc <= 0.0) return 0.0;
  const double root = std::sqrt(disc);
  return std::max(0.0, -b + root) - std::max(0.0, -b - root);
}

/// R·min over boundary faces of cos(largest angle from the face's mean direction to a corner).
double innerRadiusOfFacets(const mesh::HexMesh& m) {
  constexpr int kFaces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  double smallest = 1.0;
  int boundaryFaces = 0;
  for (const mesh::Hex& cell : m.cells)
    for (const auto& face : kFaces) {
      Vec3d corners[4], mean = Vec3d::Zero();
      bool onSphere = true;
      for (int k = 0; k < 4; ++k) {
        corners[k] = m.points[cell[static_cast<std::size_t>(face[k])]].cast<double>();
        onSphere = onSphere && std::abs(corners[k].norm() - kBallRadius) <= 1e-6 * kBallRadius;
        mean += corners[k].normalized();
      }
      if (!onSphere) continue;
      ++boundaryFaces;
      for (const Vec3d& c : corners) smallest = std::min(smallest, c.normalized().dot(mean.normalized()));
    }
  EXPECT_GT(boundaryFaces, 6 * 6 * 6 - 1);  // 6 patches of n x n faces, n = 6
  return kBallRadius * smallest * (1.0 - 1e-6);  // float node positions
}

TEST(AnalyticImage, PerspectiveBallIsBeerLambertBetweenTheInscribedAndTheCircumscribedSphere) {
  gen::GenerateOptions g;
  g.flow = "hill";
  g.resolution = std::array<int, 3>{6, 6, 4};
  const mesh::HexMesh m = gen::generateMesh(g);
  const double inner = innerRadiusOfFacets(m);
  ASSERT_GT(inner, 0.95 * kBallRadius);
  CameraDesc d;
  d.position = {1.5, -6.5, 2.5};
  d.viewAngle = 42.0;
  const int width = 64, height = 64;
  double step = 0.0;
  const image::Image img = renderUniform(m, d, width, height, step);
  const double sigma = -std::log(1.0 - kOpacity) / kUnitDistance;
  int covered = 0;
  double widestBand = 0.0;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Ray ray = pixelRay(d, width, height, x, y);
      const double lower = chordThroughSphere(ray, inner), upper = chordThroughSphere(ray, kBallRadius);
      // A ray through the mesh for less than a step may hold no lattice point (stretch_segments.h).
      const double lo = lower > step ? 1.0 - std::exp(-sigma * lower) : 0.0;
      const double hi = 1.0 - std::exp(-sigma * upper);
      covered += lower > 0.0;
      widestBand = std::max(widestBand, hi - lo);
      const double alpha = img.at(x, y, 3);
      EXPECT_GE(alpha, lo - kBeerLambertImageBound) << "pixel " << x << ", " << y;
      EXPECT_LE(alpha, hi + kBeerLambertImageBound) << "pixel " << x << ", " << y;
      for (int c = 0; c < 3; ++c)  // colour is c·alpha wherever alpha is
        EXPECT_NEAR(img.at(x, y, c), kColour[c] * alpha, 2 * kBeerLambertImageBound) << "pixel " << x << ", " << y;
    }
  EXPECT_GT(covered, width * height / 4);
  // Measured: R_in = 1.9612 (R = 2); the band is widest (0.40) on the silhouette, where the
  // inscribed sphere's chord is 0 and the circumscribed one's is not.
  EXPECT_LT(widestBand, 0.45);
}

}  // namespace
}  // namespace vrf::render
