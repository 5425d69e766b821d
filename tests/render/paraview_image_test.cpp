// An independent whole-image check (issue 16): vrf's render of scenes/paraview-compare.json
// against a picture of the same scene made by another renderer, ParaView's projected-tetrahedra
// unstructured-grid volume mapper (tools/compare-paraview.sh, see tests/data/paraview/README.md).
// The expected image does not come from vrf, so a wrong integral, camera or transfer function in
// vrf moves the figures below the thresholds whatever vrf's own regression images say.
//
// The comparison is `vrf compare`'s default: display space (both sides sRGB-encoded from linear),
// colour composited over black. ParaView's picture is 8-bit linear codes / 255, and projected
// tetrahedra differ from vrf's ray integral in how they split the hexahedra and interpolate along
// a ray, so the images agree closely but not exactly.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/file_text.h"
#include "support/temp_directory.h"
#include "vrf/gen/generator.h"
#include "vrf/image/exr.h"
#include "vrf/image/image_compare.h"
#include "vrf/image/image_file.h"
#include "vrf/render/render_job.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;

// Measured on 2026-12-17, ParaView 5.11.0 (Debian 12 package) vs vrf at 80c2a6a, display space:
// PSNR 40.720 dB, SSIM 0.999412 (RMSE 0.0092; in linear space 37.34 dB, 0.998739), the same as
// before the reference scripts asked vrf for the camera. The thresholds sit just under them: a
// change of vrf's picture that ParaView does not share costs far more than 0.2 dB; measured, vrf
// with view_angle 30.5 instead of 30: 25.3 dB, SSIM 0.9487; unit_distance 0.23 instead of 0.25:
// 35.0 dB, 0.99901; the camera moved 0.05 along x: 37.5 dB, 0.99545.
constexpr double kMinPsnr = 40.5;
constexpr double kMinSsim = 0.9993;

image::Image prepared(const fs::path& path) {
  return image::prepareForComparison(image::readImageFile(path), image::fileSampleEncoding(path),
                                     image::CompareSpace::Display, image::AlphaMode::CompositeBlack,
                                     path.string());
}

TEST(ParaViewImage, ProjectedTetraMatchesVrfRender) {
  const fs::path source = fs::path(VRF_TEST_SOURCE_DIR);
  const fs::path sceneFile = source.parent_path() / "scenes" / "paraview-compare.json";
  const fs::path stored = source / "data" / "paraview" / "hill_projected_tetra.tif";
  ASSERT_TRUE(fs::exists(sceneFile)) << sceneFile;
  ASSERT_TRUE(fs::exists(stored)) << stored;
  const fs::path dir = test::makeTempDirectory("paraview");

  // The mesh ParaView rendered: `vrf generate hill --resolution 12,12,8`.
  gen::GenerateOptions generate;
  generate.flow = "hill";
  generate.resolution = std::array<int, 3>{12, 12, 8};
  const fs::path mesh = dir / "hill.vtu";
  gen::generateVtu(generate, mesh);

  const fs::path out = dir / "vrf.exr";
  SceneDesc scene = parseScene(test::readFileText(sceneFile), sceneFile.string(),
                               {"output=\"" + out.string() + "\"", "image.png=false"});
  scene.input = InputDesc{};
  scene.input.file = mesh.string();
  RenderJobOptions options;
  options.quiet = true;
  runRenderJob(scene, options);

  const image::Image rendered = prepared(out);
  const image::Image expected = prepared(stored);
  ASSERT_EQ(rendered.width(), 400);
  ASSERT_EQ(expected.width(), rendered.width());
  ASSERT_EQ(expected.height(), rendered.height());
  const image::CompareMetrics m = image::compareImages(rendered, expected);
  EXPECT_GE(m.psnr, kMinPsnr) << "SSIM " << m.ssim;
  EXPECT_GE(m.ssim, kMinSsim) << "PSNR " << m.psnr << " dB";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vrf::render
