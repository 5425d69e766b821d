#include "vrf/render/volume_renderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "support/box_chord.h"
#include "support/test_meshes.h"

#include "vrf/accel/cell_traversal.h"
#include "vrf/core/parallel.h"
#include "vrf/gen/generator.h"
#include "vrf/field/hex_shape.h"

namespace vrf::render {
namespace {

/// A jittered box [-1,1]^3 with a linear velocity field (its speed is the scalar of scalar mode).
mesh::HexMesh jitteredBox(int n, double jitter) { return test::jitteredShearBox(n, jitter, 3); }

SceneDesc scalarScene(double opacity, double unitDistance) {
  SceneDesc s = parseScene(R"({"input": "unused.vtu", "model": "scalar"})", "test");
  s.transferFunction.colors = {{-1e9, 1, 1, 1}, {1e9, 1, 1, 1}};
  s.transferFunction.opacities = {{-1e9, opacity}, {1e9, opacity}};
  s.transferFunction.unitDistance = unitDistance;
  return s;
}

TEST(VolumeRenderer, UniformExtinctionMatchesBeerLambertOnAJitteredMesh) {
  const mesh::HexMesh m = jitteredBox(6, 0.12);
  const auto traversal = accel::makeCellTraversal(m);
  const double opacity = 0.3, unit = 0.25;  // sigma = -ln(0.7)/0.25
  const SceneDesc scene = scalarScene(opacity, unit);
  const PreparedField field = prepareField(m, scene, "test");
  RenderParameters p = resolveParameters(scene, field);
  p.step = 0.037;  // not commensurate with the cells: segments are clipped at the boundary
  p.earlyTermination = 2.0;  // never stop
  const VolumeRenderer renderer(field, *traversal, p);
  const double sigma = -std::log(1.0 - opacity) / unit;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.9, 0.9);
  for (int trial = 0; trial < 200; ++trial) {
    // Rays from outside through the box in random directions; chord from the slab test.
    const Vec3d target(u(rng), u(rng), u(rng));
    const Vec3d dir = Vec3d(u(rng), u(rng), u(rng)).normalized();
    const Vec3d origin = target - 5.0 * dir;
    const test::BoxChord chord = test::chordThroughUnitBox(origin, dir);
    const double t0 = chord.enter, t1 = chord.exit;
    accel::TraversalStats stats;
    const RayResult r = renderer.traceRay({origin, dir}, stats);
    EXPECT_NEAR(r.alpha, 1.0 - std::exp(-sigma * (t1 - t0)), 1e-9) << "trial " << trial;
    EXPECT_NEAR(r.color.x(), r.alpha, 1e-9);  // white emission-absorption: C = alpha
  }
}

TEST(VolumeRenderer, EarlyTerminationStopsOpaqueRaysAndCutsSamples) {
  const mesh::HexMesh m = jitteredBox(8, 0.0);
  const auto traversal = accel::makeCellTraversal(m);
  const SceneDesc scene = scalarScene(0.9, 0.05);
  const PreparedField field = prepareField(m, scene, "test");
  RenderParameters p = resolveParameters(scene, field);
  p.step = 0.01;
  const VolumeRenderer stopping(field, *traversal, p);
  p.earlyTermination = 2.0;  // never stop
  const VolumeRenderer full(field, *traversal, p);
  accel::TraversalStats a, b;
  const CameraRay ray{Vec3d(0.1, -3, 0.05), Vec3d(0, 1, 0)};
  const RayResult early = stopping.traceRay(ray, a), all = full.traceRay(ray, b);
  EXPECT_GE(early.alpha, 0.995);
  EXPECT_LT(early.samples, 20u);
  EXPECT_EQ(all.samples, 200u);  // 2 / 0.01 samples through the whole box
  EXPECT_LT(a.cellVisits, 3u);
  EXPECT_EQ(b.cellVisits, 8u);
}

SceneDesc flakeScene(const char* model) {
  SceneDesc s = parseScene(std::string(R"({"input": "unused.vtu", "model": ")") + model + "\"}", "test");
  s.optics.sigma0 = 4.0;
  // The headlight these images and their tolerances were measured with (the default before issue 14).
  s.light.kind = LightKind::Headlight;
  return s;
}

image::Image renderImage(const mesh::HexMesh& m, const SceneDesc& scene, double step,
                         accel::TraversalKind kind = accel::TraversalKind::FaceWalk, int threads = 0) {
  ThreadLimit limit(threads);
  const auto traversal = accel::makeCellTraversal(m, kind);
  const PreparedField field = prepareField(m, scene, "test");
  RenderParameters p = resolveParameters(scene, field);
  p.step = step;
  p.earlyTermination = 2.0;  // never stop
  const VolumeRenderer renderer(field, *traversal, p);
  CameraDesc d;
  d.position = {0.3, -4.0, 0.6};
  d.focalPoint = {0, 0, 0};
  d.viewUp = {0, 0, 1};
  d.viewAngle = 35.0;
  FrameStats stats;
  return renderer.render(Camera(d, 40, 32), stats);
}

// The ABC flow on a jittered box scaled to [-1, 1]^3, so the camera above frames it.
using test::abcBox;

TEST(VolumeRenderer, HalvingTheStepChangesTheImageByLessThan1e3) {
  const mesh::HexMesh m = abcBox();
  for (const char* model : {"tensor", "eigen"}) {
    const SceneDesc scene = flakeScene(model);
    const image::Image coarse = renderImage(m, scene, 0.002), fine = renderImage(m, scene, 0.001);
    EXPECT_LT(image::maxAbsDifference(coarse, fine), 1e-3) << model;
  }
}

TEST(VolumeRenderer, ImageIsBitwiseIdenticalForAnyThreadCount) {
  const mesh::HexMesh m = abcBox();
  const SceneDesc scene = flakeScene("eigen");
  const image::Image one = renderImage(m, scene, 0.02, accel::TraversalKind::FaceWalk, 1);
  const image::Image two = renderImage(m, scene, 0.02, accel::TraversalKind::FaceWalk, 2);
  EXPECT_TRUE(image::identical(one, two)) << image::firstDifference(one, two);
}

TEST(VolumeRenderer, FaceWalkAndAllHitsGiveTheSameImage) {
  const mesh::HexMesh m = abcBox();
  const SceneDesc scene = flakeScene("tensor");
  const image::Image walk = renderImage(m, scene, 0.02, accel::TraversalKind::FaceWalk);
  const image::Image all = renderImage(m, scene, 0.02, accel::TraversalKind::AllHits);
  EXPECT_LT(image::maxAbsDifference(walk, all), 1e-6);
}

TEST(VolumeRenderer, FaceWalkImageMatchesTheBruteForceReferenceOnATinyMesh) {
  // The brute-force traversal tests every cell against every ray (no BVH, no walk).
  const mesh::HexMesh m = abcBox(4, 0.12);
  for (const char* model : {"tensor", "eigen"}) {
    const SceneDesc scene = flakeScene(model);
    const image::Image walk = renderImage(m, scene, 0.02, accel::TraversalKind::FaceWalk);
    const image::Image brute = renderImage(m, scene, 0.02, accel::TraversalKind::BruteForce);
    EXPECT_LT(image::maxAbsDifference(walk, brute), 1e-6) << model;
  }
}

}  // namespace
}  // namespace vrf::render
