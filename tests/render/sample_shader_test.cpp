// SampleShader::shadeOriented, the tensor method's float shading, against shade() of the same
// ORIENTED state built in double: the same optics to float precision, for a headlight and a
// directional light, whole and fractional glossy exponents and the 2012 paper's preset.

#include "vrf/render/sample_shader.h"

#include <gtest/gtest.h>

#include <random>

#include "vrf/orientation/orientation_state.h"

namespace vrf::render {
namespace {

RenderParameters parameters(LightKind light, double exponent, Preset preset) {
  return RenderParameters{.model = VisualModel::Tensor,
                          .preset = preset,
                          .step = 0.01,
                          .lattice = LatticeOffset::PerPixel,
                          .sigma0 = 40.0,
                          .earlyTermination = 0.99,
                          .light = light,
                          .lightDirection = Vec3d(0.3, 0.8, 0.52).normalized(),
                          .lightIntensity = 1.3,
                          .albedo = Vec3d(0.9, 0.8, 0.7),
                          .ambient = 0.15,
                          .diffuse = 0.6,
                          .specular = 0.4,
                          .lobe = orientation::GlossyLobe(exponent),
                          .eigenDirection = orientation::ReferenceDirection::Half,
                          .background = Vec3d::Zero(),
                          .depthChannel = false,
                          .depthThreshold = 0.5,
                          .sampleCountChannel = false,
                          .transferFunction = std::nullopt};
}

void expectSameOptics(const RenderParameters& p) {
  std::mt19937 rng(4);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const SampleShader shader(p, Vec3d(g(rng), g(rng), g(rng)).normalized());
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3f normal = Vec3d(g(rng), g(rng), g(rng)).normalized().cast<float>();
    const double confidence = trial == 0 ? 0.0 : u(rng);
    const SampleOptics fast = shader.shadeOriented(normal, confidence);
    const SampleOptics reference =
        shader.shade(orientation::OrientationState::oriented(normal.cast<double>(), confidence));
    // Facings formed in float: relative 1e-7 of each term.
    EXPECT_NEAR(fast.sigma, reference.sigma, 1e-6 * p.sigma0) << trial;
    EXPECT_NEAR(fast.paperAlpha, reference.paperAlpha, 1e-6) << trial;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(fast.color[c], reference.color[c], 1e-6) << trial;
  }
}

TEST(SampleShader, ShadeOrientedMatchesShadeWithAHeadlight) {
  expectSameOptics(parameters(LightKind::Headlight, 20.0, Preset::Physical));
}

TEST(SampleShader, ShadeOrientedMatchesShadeWithADirectionalLightAndAFractionalLobe) {
  expectSameOptics(parameters(LightKind::Directional, 7.5, Preset::Physical));
}

TEST(SampleShader, ShadeOrientedMatchesShadeInThePaperPreset) {
  expectSameOptics(parameters(LightKind::Directional, 20.0, Preset::Paper2012));
}

}  // namespace
}  // namespace vrf::render
