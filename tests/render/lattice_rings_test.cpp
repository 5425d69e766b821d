// Wood-grain rings of a fixed sample lattice, and their removal by the per-pixel lattice offset
// (render/sample_lattice.h pixelLatticeOffset). A thin opaque layer: circular Couette flow on an
// annulus (`vrf generate couette`), scalar model on the speed with an opacity peak only 0.08 of
// the speed range wide, so a cylindrical shell about as thick as the default step; perspective
// view. With t_k = (k + 1/2)Δs for every ray, the lattice points lie on spheres around the eye
// and whether one falls inside the shell changes along contours: concentric rings of period ~2
// pixels (the error correlated along them, anti-correlated across). With a per-pixel offset the
// same error is independent per pixel: noise, which falls as the step does.
//
// Measured against the converged reference (Δs/8, all-hits traversal, per-pixel lattice), 96²:
//   fixed lattice:     PSNR 40.51 dB, max 0.0641, Laplacian 0.0379, correlation (16 px) 0.433
//   per-pixel offset:  PSNR 40.37 dB, max 0.0711, Laplacian 0.0437, correlation (16 px) 0.125
// The Laplacian energy (the top octave) does not tell them apart, and says the noise is 15 %
// stronger; the correlation falls 3.5x. What the bounds hold: the fixed lattice shows rings
// (correlation above 0.35), the per-pixel one does not (below 0.16), at no real cost in PSNR.
#include <gtest/gtest.h>

#include "support/image_quality.h"
#include "support/scene_render.h"
#include "vrf/render/sample_lattice.h"

namespace vrf::render {
namespace {

constexpr const char* kThinShellScene = R"({
  "input": {"generator": "couette", "resolution": [8, 96, 16]}, "model": "scalar",
  "camera": {"projection": "perspective"},
  "transfer_function": {"colors": [[0, 1, 1, 1], [1, 1, 1, 1]],
    "opacities": [[0, 0], [0.36, 0], [0.4, 0.2], [0.44, 0], [1, 0]], "unit_distance": 0.01},
  "image": {"width": 96, "height": 96}})";

// The default step of this mesh (`vrf info --json`, default_step 0.0078125) over 8.
constexpr const char* kReferenceStep = "sampling.step=0.0009765625";

TEST(LatticeRings, PerPixelOffsetTurnsTheRingsOfAFixedLatticeIntoNoise) {
  const image::Image reference =
      test::renderSceneText(kThinShellScene, "thin-shell", {kReferenceStep, "sampling.traversal=\"all-hits\""});
  const image::Image fixed = test::renderSceneText(kThinShellScene, "thin-shell", {"sampling.lattice=\"fixed\""});
  const image::Image perPixel = test::renderSceneText(kThinShellScene, "thin-shell", {});

  EXPECT_GT(test::errorCorrelation(fixed, reference, 16), 0.35) << "the fixed lattice's rings";
  EXPECT_LT(test::errorCorrelation(perPixel, reference, 16), 0.16) << "rings left with the per-pixel offset";
  EXPECT_GE(test::psnrRgb(perPixel, reference), test::psnrRgb(fixed, reference) - 0.3);
  EXPECT_LE(test::laplacianEnergy(perPixel, reference), 1.25 * test::laplacianEnergy(fixed, reference));
}

TEST(LatticeRings, TheOffsetDependsOnlyOnThePixelAndFillsTheUnitInterval) {
  // Same pixel, same offset; a spread over [0, 1) (a hash, not a pattern): 64 × 64 offsets fill
  // each of 16 bins with 256 ± 4 sqrt(256) of them.
  EXPECT_EQ(pixelLatticeOffset(17, 5), pixelLatticeOffset(17, 5));
  EXPECT_NE(pixelLatticeOffset(17, 5), pixelLatticeOffset(5, 17));
  int bins[16] = {};
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const double o = pixelLatticeOffset(x, y);
      ASSERT_GE(o, 0.0);
      ASSERT_LT(o, 1.0);
      ++bins[static_cast<int>(o * 16.0)];
    }
  for (int count : bins) EXPECT_NEAR(count, 256, 64);
}

}  // namespace
}  // namespace vrf::render
