#include "vrf/render/work_budget.h"

#include <cmath>
#include <cstdio>
#include <string>

#include "vrf/core/error.h"

namespace vrf::render {
namespace {

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

}  // namespace

double estimatedSamplesPerFrame(const RenderParameters& parameters, const PreparedField& field, int width, int height) {
  const double diagonal =
      field.bounds.empty() ? 0.0 : static_cast<double>((field.bounds.upper - field.bounds.lower).norm());
  const double perRay = parameters.step > 0.0 ? std::ceil(diagonal / parameters.step) + 1.0 : HUGE_VAL;
  return static_cast<double>(width) * static_cast<double>(height) * perRay;
}

void checkWorkBudget(const RenderParameters& parameters, const PreparedField& field, int width, int height) {
  const double step = parameters.step;
  if (!std::isfinite(step) || step <= 0.0)
    throwInputError("scene", "sampling.step", number(step) + " is not a positive finite length");
  const double minStep = kMinStepFraction * field.defaultStep;
  if (step < minStep)
    throwInputError("scene", "sampling.step",
                    number(step) + " is shorter than " + number(kMinStepFraction) +
                        " of the mesh's default step " + number(field.defaultStep) + " (half the mean shortest cell edge): the minimum is " +
                        number(minStep));
  const double samples = estimatedSamplesPerFrame(parameters, field, width, height);
  if (samples > kMaxSamplesPerFrame)
    throwInputError("scene", "sampling.step",
                    "a frame of " + std::to_string(width) + " x " + std::to_string(height) + " pixels at step " +
                        number(step) + " needs an estimated " + number(samples) + " samples, more than the limit of " +
                        number(kMaxSamplesPerFrame));
}

}  // namespace vrf::render
