#pragma once
/// \file The work a scene may ask for. A step of 1e-30 world units hangs a render and 1e-6 takes
/// seconds for a 32 x 32 image: the step and the frame's estimated sample count are checked once
/// the mesh statistics are known, before any ray is cast.

#include <cstdint>

#include "vrf/render/volume_renderer.h"

namespace vrf::render {

/// The step may not be shorter than this fraction of the mesh's default step (half the mean
/// shortest cell edge): 1/1000 of it is already 2000 samples across a typical cell.
inline constexpr double kMinStepFraction = 1e-3;

/// A frame may not need more samples than this estimate (hours of one core at a few million
/// samples per second); the standard 1024 x 1024 scene takes 2.9e7 samples, estimated 1.3e9.
inline constexpr double kMaxSamplesPerFrame = 1e11;

/// Upper bound of the samples of one frame: every pixel's ray crossing the whole bounds
/// diagonal at `parameters.step`.
double estimatedSamplesPerFrame(const RenderParameters& parameters, const PreparedField& field, int width, int height);

/// InputError "scene: sampling.step: ..." for a step that is not finite and positive, shorter than
/// kMinStepFraction of field.defaultStep, or a frame whose estimate passes kMaxSamplesPerFrame
/// (the estimate is in the message).
void checkWorkBudget(const RenderParameters& parameters, const PreparedField& field, int width, int height);

}  // namespace vrf::render
