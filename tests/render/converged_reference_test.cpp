// Image quality per scene: every scene of scenes/ rendered with its default settings at 96 x 96
// stays within a PSNR and a max-error bound of its converged reference, and the top octave of
// the difference (the Laplacian energy, image_quality.h) stays below a bound that contours or
// speckles would break. The references (tests/data/converged/<scene>.exr, README there) are the
// same scenes at one eighth of the step with the all-hits traversal, written by
// tools/make-converged-references.py; this test only reads them.
//
// Two counts: pixels the reference covers that the render leaves empty (grazing rays whose
// stretch inside the mesh is shorter than Δs and holds no lattice point: 28 on abc-scalar's box
// edges, 4 on stokes-sphere, none elsewhere), and isolated dark pixels beyond the reference's.
//
// The fourth figure, the error's correlation, is what tells lattice rings from noise (the Laplacian
// energy cannot: a per-pixel lattice offset turns the rings into noise of the same energy). With
// the fixed lattice t_k = (k + 1/2)Δs every scene breaks its correlation bound (0.15 to 0.78
// against bounds of 0.11 to 0.36; docs/quality.md).
//
// The bounds are the figures measured on 2026-12-17 (table in docs/quality.md) with a margin
// (PSNR 0.5 dB, max and Laplacian 15 %, correlation 0.05): a kernel that keeps the picture keeps
// them, one that loses accuracy (a coarser inverse map, a wrong segment length, a lost interval)
// does not.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "support/file_text.h"
#include "support/image_quality.h"
#include "support/scene_render.h"
#include "vrf/image/exr.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;

constexpr int kImageSize = 96;  // tools/make-converged-references.py's SIZE

struct SceneCase {
  const char* scene;     ///< scenes/<scene>.json
  double minPsnr;        ///< dB, against the converged reference
  double maxError;       ///< largest |difference| over R, G, B
  double maxLaplacian;   ///< RMS Laplacian of the difference (image_quality.h laplacianEnergy)
  double maxCorrelation; ///< structure of the difference (image_quality.h errorCorrelation, 16 px windows)
  std::size_t maxLost;   ///< pixels the reference covers that the render leaves empty (countLostPixels)
  std::size_t maxSpeckles;  ///< dark dots (countDarkSpeckles below 0.85 of all 8 neighbours) beyond the reference's
};

image::Image renderScene(const std::string& name, const std::vector<std::string>& extra = {}) {
  const fs::path sceneFile = fs::path(VRF_TEST_SOURCE_DIR) / ".." / "scenes" / (name + ".json");
  std::vector<std::string> overrides{"image.width=" + std::to_string(kImageSize),
                                     "image.height=" + std::to_string(kImageSize)};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return test::renderSceneText(test::readFileText(sceneFile), sceneFile.string(), overrides);
}

image::Image reference(const std::string& name) {
  const fs::path file = fs::path(VRF_TEST_SOURCE_DIR) / "data" / "converged" / (name + ".exr");
  if (!fs::exists(file)) throw std::runtime_error(file.string() + " missing: run tools/make-converged-references.py");
  return image::readExr(file);
}

class ConvergedReference : public ::testing::TestWithParam<SceneCase> {};

TEST_P(ConvergedReference, DefaultSettingsStayWithinTheBounds) {
  const SceneCase& c = GetParam();
  const image::Image expected = reference(c.scene);
  const image::Image rendered = renderScene(c.scene);
  const double psnr = test::psnrRgb(rendered, expected), error = test::maxAbsRgb(rendered, expected),
               laplacian = test::laplacianEnergy(rendered, expected),
               correlation = test::errorCorrelation(rendered, expected, 16);
  const std::size_t lost = test::countLostPixels(rendered, expected, 0.01);
  const std::size_t speckles = test::countDarkSpeckles(rendered, 0.85, 0.02),
                    referenceSpeckles = test::countDarkSpeckles(expected, 0.85, 0.02);
  std::cout << c.scene << ": psnr " << psnr << " dB, max " << error << ", laplacian " << laplacian
            << ", correlation " << correlation << ", lost " << lost << ", speckles " << speckles << " (reference "
            << referenceSpeckles << ")\n";
  // VRF_QUALITY_FIXED=1 also prints the figures of the fixed lattice (the table's "old" column).
  if (std::getenv("VRF_QUALITY_FIXED")) {
    const image::Image fixed = renderScene(c.scene, {"sampling.lattice=\"fixed\""});
    std::cout << c.scene << " fixed: psnr " << test::psnrRgb(fixed, expected) << " dB, max "
              << test::maxAbsRgb(fixed, expected) << ", laplacian " << test::laplacianEnergy(fixed, expected)
              << ", correlation " << test::errorCorrelation(fixed, expected, 16) << "\n";
  }
  EXPECT_GE(psnr, c.minPsnr);
  EXPECT_LE(error, c.maxError);
  EXPECT_LE(laplacian, c.maxLaplacian);
  EXPECT_LE(correlation, c.maxCorrelation) << "the error has structure (contours, rings): a lattice artifact";
  EXPECT_LE(lost, c.maxLost) << "rays that lost the mesh";
  EXPECT_LE(speckles, referenceSpeckles + c.maxSpeckles) << "isolated dark pixels";
}

INSTANTIATE_TEST_SUITE_P(
    Scenes, ConvergedReference,
    ::testing::Values(
        // Measured (per-pixel lattice): PSNR, max, Laplacian, correlation, lost pixels; the bounds
        // add 0.5 dB, 15 %, 15 %, 0.05 and 10 % (at least one) lost pixel; one dark speckle beyond
        // the reference's (0 today).
        SceneCase{"abc-scalar", 54.2, 0.124, 0.0094, 0.11, 31, 1},          // 54.72, 0.1078, 0.00816, 0.063, lost 28
        SceneCase{"default", 85.2, 9.1e-4, 2.35e-4, 0.36, 1, 1},           // 85.72, 7.91e-4, 2.04e-4, 0.313, lost 0
        SceneCase{"hill", 63.3, 0.0158, 0.0033, 0.16, 1, 1},               // 63.79, 0.01374, 0.00288, 0.107, lost 0
        SceneCase{"paraview-compare", 86.0, 1.02e-3, 2.5e-4, 0.19, 1, 1},  // 86.52, 8.84e-4, 2.16e-4, 0.140, lost 0
        SceneCase{"stokes-sphere", 58.0, 0.0422, 0.0063, 0.34, 5, 1},      // 58.54, 0.0367, 0.00547, 0.293, lost 4
        SceneCase{"taylor-couette-eigen", 62.4, 0.0087, 0.0037, 0.17, 1, 1},  // 62.95, 0.00760, 0.00321, 0.116, lost 0
        SceneCase{"taylor-couette-tensor", 83.9, 1.08e-3, 2.8e-4, 0.30, 1, 1},  // 84.43, 9.36e-4, 2.43e-4, 0.246, lost 0
        SceneCase{"toy-cases-eigen", 63.1, 0.0222, 0.0035, 0.31, 1, 1}),    // 63.61, 0.0193, 0.00304, 0.264, lost 0
    [](const ::testing::TestParamInfo<SceneCase>& instance) {
      std::string name = instance.param.scene;
      for (char& ch : name)
        if (ch == '-') ch = '_';
      return name;
    });

}  // namespace
}  // namespace vrf::render
