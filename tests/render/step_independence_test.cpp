// "The image does not depend on the step" (volume_renderer.h: a segment's opacity is per unit
// length) tested where it is claimed: at the default step Δs (half the mean shortest cell edge)
// against Δs/2, on the scenes of volume_renderer_test (the ABC box, tensor and eigen flakes) and
// a scalar transfer function on the same box. volume_renderer_test's
// HalvingTheStepChangesTheImageByLessThan1e3 works at 0.002 vs 0.001, about 1/45 of the default.
//
// Measured (Δs = 0.0895 here): the image is NOT step-independent at the default step. The
// per-length opacity makes a uniform medium exact (analytic_image_test.cpp), but a field that
// varies within a step is sampled more finely at Δs/2: max |Δ| 0.19 (tensor), 0.15 (eigen),
// 0.074 (scalar), RMSE 0.011, 0.0067, 0.0032. What holds is convergence: the next halving
// (Δs/2 vs Δs/4) shrinks the RMSE about 3x (3.1, 2.7, 3.2), so the bounds below are the measured
// figures rounded up, and the ratio is asserted at 2. (The per-pixel lattice offset of 2026-12-17 took
// the scalar max |Δ| from 0.074 to 0.0816: the error is noise per pixel now, no longer rings.)
#include <gtest/gtest.h>

#include <numbers>

#include "support/test_meshes.h"

#include "vrf/accel/cell_traversal.h"
#include "vrf/gen/generator.h"
#include "vrf/image/image_compare.h"
#include "vrf/render/volume_renderer.h"

namespace vrf::render {
namespace {

using test::abcBox;  // the ABC flow on a jittered box scaled to [-1, 1]^3

image::Image renderAt(const mesh::HexMesh& m, const SceneDesc& scene, double step) {
  const auto traversal = accel::makeCellTraversal(m);
  const PreparedField field = prepareField(m, scene, "test");
  RenderParameters p = resolveParameters(scene, field);
  p.step = step;
  const VolumeRenderer renderer(field, *traversal, p);
  CameraDesc d;
  d.position = {0.3, -4.0, 0.6};
  d.viewAngle = 35.0;
  FrameStats stats;
  return renderer.render(Camera(d, 64, 48), stats);
}

struct StepCase {
  const char* name;
  const char* scene;
  double maxDifference;  ///< Measured max |image(Δs) - image(Δs/2)|, rounded up.
  double rmse;           ///< Measured RMSE over R, G, B, A of image(Δs) - image(Δs/2), rounded up.
};

class StepIndependence : public ::testing::TestWithParam<StepCase> {};

TEST_P(StepIndependence, DefaultStepAgainstHalfOfIt) {
  const StepCase& c = GetParam();
  const mesh::HexMesh m = abcBox();
  SceneDesc scene = parseScene(c.scene, c.name);
  const double step = defaultStep(m);
  EXPECT_NEAR(step, 0.1, 0.02);  // half the ~0.2 edge of the 10^3 box over [-1, 1]^3
  const image::Image coarse = renderAt(m, scene, step), fine = renderAt(m, scene, 0.5 * step);
  const image::CompareMetrics metrics = image::compareImages(coarse, fine);
  const image::Image finer = renderAt(m, scene, 0.25 * step);
  const image::CompareMetrics next = image::compareImages(fine, finer);
  EXPECT_LE(metrics.maxAbsDifference, c.maxDifference);
  EXPECT_LE(metrics.rmse, c.rmse);
  EXPECT_GT(metrics.rmse, 0.0);  // the images do differ at this step: the claim is convergence
  EXPECT_LT(next.rmse, 0.5 * metrics.rmse) << "halving again must at least halve the change";
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, StepIndependence,
    ::testing::Values(
        StepCase{"tensor", R"({"input": "unused.vtu", "model": "tensor", "optics": {"sigma0": 4}})", 0.21, 0.0125},
        StepCase{"eigen", R"({"input": "unused.vtu", "model": "eigen", "optics": {"sigma0": 4}})", 0.17, 0.0075},
        StepCase{"scalar", R"({"input": "unused.vtu", "model": "scalar",
                               "transfer_function": {"opacities": [[0, 0], [3, 0.4]], "unit_distance": 0.5}})",
                 0.09, 0.0035}),  // per-pixel lattice (sampling.lattice default): max 0.0816, was 0.074
    [](const ::testing::TestParamInfo<StepCase>& instance) { return std::string(instance.param.name); });

}  // namespace
}  // namespace vrf::render
