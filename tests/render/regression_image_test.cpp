// Regression images: small renders (64 px) per model, stored by vrf itself, that catch
// unintended changes of the picture. They prove nothing about correctness (the analytic images
// in analytic_image_test.cpp do that); they only say the picture has not moved.
//
// This test only reads the stored images. After an intended change, regenerate them with
//   tools/update-regression-images.sh build/release/vrf
// (it renders tests/data/regression/<name>.json with vrf) and look at them before committing.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/file_text.h"
#include "support/run_command.h"
#include "vrf/image/exr.h"
#include "vrf/render/render_job.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;

/// Not "float round-off across compilers": the images were stored on 2026-12-14 and the renderer
/// has changed since (float node block, chord-refined inverse map, the integrator split), each
/// moving some pixels by an ulp or a few. Measured, fresh render vs stored image, max |difference|:
/// tensor_taylor_vortex 6.0e-8, eigen_sample_toy 6.0e-8, eigen_node_toy 0, paper2012_hill 4.5e-7,
/// scalar_abc 0. The bound sits just above the largest (the old 2e-4 was 450 times looser): any
/// real change of the picture moves pixels by far more, and one that moves them by less than
/// this is a change in round-off order, not in what is drawn.
constexpr double kRegressionTolerance = 1e-6;

const fs::path& regressionDirectory() {
  static const fs::path dir = fs::path(VRF_TEST_SOURCE_DIR) / "data" / "regression";
  return dir;
}

class RegressionImage : public ::testing::TestWithParam<const char*> {};

TEST_P(RegressionImage, MatchesStoredImage) {
  const std::string name = GetParam();
  const fs::path sceneFile = regressionDirectory() / (name + ".json");
  const fs::path stored = regressionDirectory() / (name + ".exr");
  ASSERT_TRUE(fs::exists(sceneFile)) << sceneFile;
  ASSERT_TRUE(fs::exists(stored)) << stored << " missing: run tools/update-regression-images.sh";
  const fs::path dir = test::makeTempDirectory("regression");
  const fs::path out = dir / (name + ".exr");
  // The same overrides as tools/update-regression-images.sh passes to vrf render.
  SceneDesc scene = parseScene(test::readFileText(sceneFile), sceneFile.string(),
                               {"output=\"" + out.string() + "\"", "image.png=false", "image.width=64",
                                "image.height=64"});
  RenderJobOptions options;
  options.quiet = true;
  runRenderJob(scene, options);
  const image::Image rendered = image::readExr(out);
  const image::Image expected = image::readExr(stored);
  EXPECT_LE(image::maxAbsDifference(rendered, expected), kRegressionTolerance)
      << image::firstDifference(rendered, expected);
  // The pictures are not blank: some pixel is covered.
  const auto alpha = rendered.plane(rendered.channel("A"));
  EXPECT_GT(*std::max_element(alpha.begin(), alpha.end()), 0.2f);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Models, RegressionImage,
                         ::testing::Values("tensor_taylor_vortex", "eigen_sample_toy", "eigen_node_toy",
                                           "paper2012_hill", "scalar_abc"),
                         [](const ::testing::TestParamInfo<const char*>& instance) {
                           return std::string(instance.param);
                         });

}  // namespace
}  // namespace vrf::render
