#include "vrf/render/render_job.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "support/run_command.h"
#include "vrf/core/error.h"
#include "vrf/gen/generator.h"
#include "vrf/image/exr.h"
#include "vrf/image/png.h"
#include "vrf/io/vtu_writer.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;

std::size_t filesIn(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(RenderJob, WritesExrWithAttributesAndExtraChannelsAndAPngAtomically) {
  const fs::path dir = test::makeTempDirectory("job");
  SceneDesc scene = parseScene(R"({"input": {"generator": "taylor-vortex", "resolution": [4, 24, 8]},
                                   "image": {"width": 24, "height": 16, "depth": true, "sample_count": true}})",
                               "test", {std::string("output=\"") + (dir / "frame.exr").string() + "\""});
  RenderJobOptions options;
  options.quiet = true;
  const RenderReport report = runRenderJob(scene, options);
  ASSERT_EQ(report.exrFiles.size(), 1u);
  image::ExrAttributes attributes;
  const image::Image img = image::readExr(dir / "frame.exr", &attributes);
  EXPECT_EQ(img.width(), 24);
  EXPECT_EQ(img.height(), 16);
  EXPECT_TRUE(img.hasChannel("depth"));
  EXPECT_TRUE(img.hasChannel("samples"));
  EXPECT_NE(attributes.at("vrf/scene").find("taylor-vortex"), std::string::npos);
  EXPECT_NE(attributes.at("vrf/camera").find("focal_point"), std::string::npos);
  // The centre pixel looks at the annulus: opaque enough, finite, premultiplied (C <= A).
  const int a = img.channel("A"), r = img.channel("R");
  EXPECT_GT(img.at(12, 8, a), 0.5f);
  EXPECT_LE(img.at(12, 8, r), img.at(12, 8, a) * 1.0001f);
  const image::Image png = image::readPng(dir / "frame.png");
  EXPECT_EQ(png.width(), 24);
  EXPECT_EQ(filesIn(dir), 2u);  // no temporary files left behind
  fs::remove_all(dir);
}

TEST(RenderJob, OrbitWritesNumberedFramesThatDiffer) {
  const fs::path dir = test::makeTempDirectory("orbit");
  SceneDesc scene = parseScene(R"({"input": {"generator": "abc", "resolution": [6, 6, 6]},
                                   "image": {"width": 16, "height": 16, "png": false},
                                   "frames": {"orbit": 3}})",
                               "test", {std::string("output=\"") + (dir / "o.exr").string() + "\""});
  RenderJobOptions options;
  options.quiet = true;
  const RenderReport report = runRenderJob(scene, options);
  ASSERT_EQ(report.exrFiles.size(), 3u);
  EXPECT_EQ(report.exrFiles[2].filename(), "o_0002.exr");
  const image::Image f0 = image::readExr(report.exrFiles[0]), f1 = image::readExr(report.exrFiles[1]);
  EXPECT_GT(image::maxAbsDifference(f0, f1), 1e-3);
  fs::remove_all(dir);
}

TEST(RenderJob, TimestepsReuseTheMeshAndRejectADifferentOne) {
  const fs::path dir = test::makeTempDirectory("steps");
  gen::GenerateOptions g;
  g.flow = "linear";
  g.resolution = std::array<int, 3>{4, 4, 4};
  const mesh::HexMesh first = gen::generateMesh(g);
  io::writeVtu(first, dir / "t0.vtu");
  g.parameters["J0"] = "0,2,0,0,0,0,0,0,0";
  io::writeVtu(gen::generateMesh(g), dir / "t1.vtu");
  g.resolution = std::array<int, 3>{5, 4, 4};
  io::writeVtu(gen::generateMesh(g), dir / "other.vtu");
  SceneDesc scene = parseScene(R"({"input": {"file": "t0.vtu", "timesteps": ["t1.vtu"]},
                                   "image": {"width": 12, "height": 12, "png": false}})",
                               "test", {std::string("output=\"") + (dir / "s.exr").string() + "\""});
  RenderJobOptions options;
  options.quiet = true;
  options.sceneDirectory = dir;
  EXPECT_EQ(runRenderJob(scene, options).exrFiles.size(), 2u);
  scene.input.timesteps = {"other.vtu"};
  try {
    runRenderJob(scene, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("other.vtu: mesh: differs from the first timestep"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vrf::render
