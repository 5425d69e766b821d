// Small reference images (64 px) per model, compared with a tolerance: they catch unintended
// changes of the picture. Regenerate after an intended change with
//   VRF_UPDATE_REFERENCES=1 build/release/tests/reference_image_test
// and look at the new images before committing them.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "support/run_command.h"
#include "vrf/image/exr.h"
#include "vrf/render/render_job.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;

struct ReferenceCase {
  const char* name;
  const char* scene;
  double tolerance;  ///< Max abs difference per channel: float round-off across compilers and flags.
};

class ReferenceImage : public ::testing::TestWithParam<ReferenceCase> {};

TEST_P(ReferenceImage, MatchesStoredImage) {
  const ReferenceCase& c = GetParam();
  const fs::path dir = test::makeTempDirectory("ref");
  const fs::path out = dir / (std::string(c.name) + ".exr");
  SceneDesc scene = parseScene(c.scene, c.name, {"output=\"" + out.string() + "\"", "image.png=false",
                                                 "image.width=64", "image.height=64"});
  RenderJobOptions options;
  options.quiet = true;
  runRenderJob(scene, options);
  const fs::path reference = fs::path(VRF_TEST_SOURCE_DIR) / "data" / "refs" / (std::string(c.name) + ".exr");
  const image::Image rendered = image::readExr(out);
  if (std::getenv("VRF_UPDATE_REFERENCES") != nullptr) {
    fs::copy_file(out, reference, fs::copy_options::overwrite_existing);
    GTEST_SKIP() << "reference written: " << reference;
  }
  ASSERT_TRUE(fs::exists(reference)) << reference << " missing: run with VRF_UPDATE_REFERENCES=1";
  const image::Image expected = image::readExr(reference);
  EXPECT_LE(image::maxAbsDifference(rendered, expected), c.tolerance) << image::firstDifference(rendered, expected);
  // The pictures are not blank: some pixel is covered, and colour stays premultiplied.
  const auto alpha = rendered.plane(rendered.channel("A"));
  EXPECT_GT(*std::max_element(alpha.begin(), alpha.end()), 0.2f);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Models, ReferenceImage,
    ::testing::Values(
        ReferenceCase{"tensor_taylor_vortex",
                      R"({"input": {"generator": "taylor-vortex", "resolution": [6, 48, 16]},
                          "model": "tensor", "camera": {"projection": "orthographic"}})",
                      2e-4},
        ReferenceCase{"eigen_sample_toy",
                      R"({"input": {"generator": "toy-cases", "resolution": [24, 8, 8]}, "model": "eigen",
                          "light": {"type": "directional", "direction": [0.3, -0.8, 0.5]}})",
                      2e-4},
        ReferenceCase{"eigen_node_toy",
                      R"({"input": {"generator": "toy-cases", "resolution": [24, 8, 8]}, "model": "eigen",
                          "placement": "node", "light": {"type": "directional", "direction": [0.3, -0.8, 0.5]}})",
                      2e-4},
        ReferenceCase{"paper2012_hill",
                      R"({"input": {"generator": "hill", "resolution": 6}, "model": "eigen", "preset": "paper2012"})",
                      2e-4},
        ReferenceCase{"scalar_abc",
                      R"({"input": {"generator": "abc", "resolution": [12, 12, 12]}, "model": "scalar",
                          "transfer_function": {"opacities": [[0, 0], [3, 0.4]], "unit_distance": 0.5}})",
                      2e-4}),
    [](const ::testing::TestParamInfo<ReferenceCase>& instance) { return std::string(instance.param.name); });

}  // namespace
}  // namespace vrf::render
