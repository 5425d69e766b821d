// Renders with the mesh in spatial order (mesh.reorder spatial, mesh/spatial_order.h) against the
// file's order: the same picture up to float round-off (the gradient's and the calibration's sums
// run in another order), bitwise the same for 1 and 2 threads, the same for every timestep of a
// sequence (each step's arrays renumbered like the first mesh), and errors that name the file's
// cells.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "support/file_text.h"
#include "support/scene_render.h"
#include "support/temp_directory.h"
#include "vrf/core/error.h"
#include "vrf/gen/generator.h"
#include "vrf/image/image.h"
#include "vrf/image/exr.h"
#include "vrf/io/vtu_writer.h"
#include "vrf/render/render_job.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;

/// Float round-off, measured: reordering changes the summation order of the nodal gradient (a
/// corner-weighted sum over each node's cells) and of the calibration's reductions, which moves
/// pixels by ulps. Measured at 64 x 64 (the test prints it): 2.98e-8 on tensor_taylor_vortex, 0 on
/// the other four scenes; the bound is the regression images' (tests/render/regression_image_test.cpp).
constexpr double kReorderTolerance = 1e-6;

class ReorderedRegressionScene : public ::testing::TestWithParam<const char*> {};

TEST_P(ReorderedRegressionScene, ImageEqualsTheFileOrdersToRoundOff) {
  const fs::path sceneFile = fs::path(VRF_TEST_SOURCE_DIR) / "data" / "regression" / (std::string(GetParam()) + ".json");
  const std::string text = test::readFileText(sceneFile);
  const std::vector<std::string> size{"image.width=64", "image.height=64"};
  auto with = [&](const char* order) {
    std::vector<std::string> o = size;
    o.push_back(std::string("mesh.reorder=") + order);
    return o;
  };
  const image::Image none = test::renderSceneText(text, sceneFile.string(), with("none"));
  const image::Image spatial = test::renderSceneText(text, sceneFile.string(), with("spatial"));
  const double diff = image::maxAbsDifference(spatial, none);
  std::printf("%s: max |spatial - none| = %.3g\n", GetParam(), diff);
  EXPECT_LE(diff, kReorderTolerance) << image::firstDifference(spatial, none);
}

INSTANTIATE_TEST_SUITE_P(Models, ReorderedRegressionScene,
                         ::testing::Values("tensor_taylor_vortex", "eigen_sample_toy", "eigen_node_toy",
                                           "paper2012_hill", "scalar_abc"),
                         [](const ::testing::TestParamInfo<const char*>& instance) {
                           return std::string(instance.param);
                         });

TEST(ReorderedRender, IsBitwiseTheSameForOneAndTwoThreads) {
  const std::string text = R"({"input": {"generator": "taylor-vortex", "resolution": [6, 48, 16], "jitter": 0.1},
                               "mesh": {"reorder": "spatial"}, "model": "eigen",
                               "image": {"width": 48, "height": 48}})";
  const image::Image one = test::renderSceneText(text, "test", {"threads=1"});
  const image::Image two = test::renderSceneText(text, "test", {"threads=2"});
  EXPECT_EQ(image::maxAbsDifference(one, two), 0.0) << image::firstDifference(one, two);
}

TEST(ReorderedRender, EveryTimestepsArraysFollowTheFirstMeshsOrder) {
  const fs::path dir = test::makeTempDirectory("reorder-steps");
  gen::GenerateOptions g;
  g.flow = "taylor-vortex";
  g.resolution = std::array<int, 3>{6, 48, 16};
  g.jitter = 0.1;
  io::writeVtu(gen::generateMesh(g), dir / "t0.vtu");
  // The same mesh carrying another field: the velocity's components rotated, (u, v, w) -> (v, w, u).
  mesh::HexMesh second = gen::generateMesh(g);
  mesh::DataArray* velocity = second.pointData.find("velocity");
  ASSERT_NE(velocity, nullptr);
  for (std::size_t n = 0; n < velocity->tuples(); ++n) std::rotate(&velocity->values[3 * n], &velocity->values[3 * n + 1], &velocity->values[3 * n + 3]);
  io::writeVtu(second, dir / "t1.vtu");
  const auto render = [&](const char* order) {
    SceneDesc scene = parseScene(R"({"input": {"file": "t0.vtu", "timesteps": ["t1.vtu"]},
                                     "image": {"width": 48, "height": 48, "png": false}})",
                                 "test",
                                 {std::string("output=\"") + (dir / order).string() + ".exr\"",
                                  std::string("mesh.reorder=") + order});
    RenderJobOptions options;
    options.quiet = true;
    options.sceneDirectory = dir;
    const RenderReport report = runRenderJob(scene, options);
    EXPECT_EQ(report.traversalBuilds, 1);  // the second step kept the mesh
    return report.exrFiles;
  };
  const auto none = render("none"), spatial = render("spatial");
  ASSERT_EQ(none.size(), 2u);
  ASSERT_EQ(spatial.size(), 2u);
  for (std::size_t f = 0; f < 2; ++f) {
    const image::Image a = image::readExr(none[f]), b = image::readExr(spatial[f]);
    EXPECT_LE(image::maxAbsDifference(a, b), kReorderTolerance) << "frame " << f << ": " << image::firstDifference(a, b);
  }
  // The second frame shows the other flow (so it did not keep the first step's arrays).
  EXPECT_GT(image::maxAbsDifference(image::readExr(spatial[0]), image::readExr(spatial[1])), 1e-2);
  fs::remove_all(dir);
}

TEST(ReorderedRender, AFaceErrorNamesTheFilesCell) {
  // A 4 x 4 x 1 grid with two more cells stacked on cell 5: its top face is shared by three
  // cells (5 and the stacked 16 and 17), found while matching faces on the reordered mesh.
  gen::GenerateOptions g;
  g.flow = "linear";
  g.resolution = std::array<int, 3>{4, 4, 1};
  mesh::HexMesh m = gen::generateMesh(g);
  ASSERT_EQ(m.cellCount(), 16u);
  const mesh::Hex base = m.cells[5];
  for (int layer = 1; layer <= 2; ++layer) {
    mesh::Hex stacked;
    for (std::size_t k = 0; k < 4; ++k) {
      stacked[k] = base[k + 4];
      Vec3f p = m.points[base[k + 4]];
      p.z() += 0.5f * static_cast<float>(layer);
      stacked[k + 4] = static_cast<mesh::NodeId>(m.points.size());
      m.points.push_back(p);
      for (mesh::DataArray& a : m.pointData.arrays())
        for (int c = 0; c < a.components; ++c) a.values.push_back(a.at(base[k + 4], c));
    }
    m.cells.push_back(stacked);
  }
  m.cellData = {};
  const fs::path dir = test::makeTempDirectory("reorder-error");
  io::writeVtu(m, dir / "stacked.vtu");
  const auto message = [&](const char* order) {
    SceneDesc scene = parseScene(R"({"input": {"file": "stacked.vtu"}, "image": {"width": 8, "height": 8}})", "test",
                                 {std::string("output=\"") + (dir / "o.exr").string() + "\"",
                                  std::string("mesh.reorder=") + order});
    RenderJobOptions options;
    options.quiet = true;
    options.sceneDirectory = dir;
    try {
      runRenderJob(scene, options);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string none = message("none"), spatial = message("spatial");
  std::printf("none: %s\nspatial: %s\n", none.c_str(), spatial.c_str());
  // Either run may name any of the three cells (the first over-shared face in its numbering),
  // but both name one of them with the face it shares, in the file's numbers.
  for (const std::string& text : {none, spatial}) {
    const bool named = text.find("cell 5 face 5:") != std::string::npos ||
                       text.find("cell 16 face 4:") != std::string::npos ||
                       text.find("cell 17 face 4:") != std::string::npos;
    EXPECT_TRUE(named) << text;
    EXPECT_NE(text.find("face shared by more than two cells"), std::string::npos) << text;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vrf::render
