// The work budget of a render (issue 13): the step and the estimated samples of a frame.
#include "vrf/render/work_budget.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "support/error_capture.h"

#include "vrf/core/error.h"

namespace vrf::render {
namespace {

/// A field over the box [0, 3] x [0, 4] x [0, 12] (diagonal 13) with default step 0.05.
PreparedField box() {
  PreparedField field;
  field.bounds.lower = Vec3f(0, 0, 0);
  field.bounds.upper = Vec3f(3, 4, 12);
  field.defaultStep = 0.05;
  return field;
}

std::string messageOf(double step, int width, int height) {
  RenderParameters parameters = resolveParameters(SceneDesc{}, box());
  parameters.step = step;
  const std::string error = test::inputErrorOf([&] { checkWorkBudget(parameters, box(), width, height); });
  return error == test::kNoInputError ? std::string() : error;
}

TEST(WorkBudget, EstimateIsPixelsTimesDiagonalOverStep) {
  RenderParameters parameters = resolveParameters(SceneDesc{}, box());
  parameters.step = 0.5;
  // 13 / 0.5 = 26 steps, 27 lattice points per ray at most.
  EXPECT_EQ(estimatedSamplesPerFrame(parameters, box(), 32, 16), 32.0 * 16.0 * 27.0);
}

TEST(WorkBudget, OrdinaryStepsPass) {
  EXPECT_EQ(messageOf(0.05, 1024, 1024), "");
  EXPECT_EQ(messageOf(0.05 * 1e-3, 32, 32), "");  // exactly the smallest allowed step
}

TEST(WorkBudget, TinyStepsAreRefused) {
  EXPECT_EQ(messageOf(1e-30, 32, 32),
            "scene: sampling.step: 1e-30 is shorter than 0.001 of the mesh's default step 0.05 (half the mean "
            "shortest cell edge): the minimum is 5e-05");
  EXPECT_EQ(messageOf(1e-6, 32, 32).rfind("scene: sampling.step: 1e-06 is shorter than ", 0), 0u);
}

TEST(WorkBudget, NonFiniteOrNonPositiveStepsAreRefused) {
  for (double step : {0.0, -1.0, std::nan(""), HUGE_VAL}) {
    SCOPED_TRACE(step);
    EXPECT_NE(messageOf(step, 32, 32).find("is not a positive finite length"), std::string::npos);
  }
}

TEST(WorkBudget, AbsurdFramesAreRefusedWithTheEstimate) {
  // 65536^2 pixels x (13 / 5e-5 + 1) points: 1.1e15 samples.
  const std::string message = messageOf(5e-5, 65536, 65536);
  EXPECT_EQ(message,
            "scene: sampling.step: a frame of 65536 x 65536 pixels at step 5e-05 needs an estimated 1.12e+15 samples, "
            "more than the limit of 1e+11");
}

}  // namespace
}  // namespace vrf::render
