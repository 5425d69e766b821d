#include "vrf/render/render_job.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "support/run_command.h"
#include "vrf/core/error.h"
#include "vrf/gen/generator.h"
#include "vrf/image/exr.h"
#include "vrf/image/png.h"
#include "vrf/io/vtu_writer.h"

namespace vrf::render {
namespace {

namespace fs = std::filesystem;

TEST(RenderJob, WritesExrWithAttributesAndExtraChannelsAndAPngAtomically) {
  const fs::path dir = test::makeTempDirectory("job");
  SceneDesc scene = parseScene(R"({"input": {"generator": "taylor-vortex", "resolution": [4, 24, 8]},
                                   "image": {"width": 24, "height": 16, "depth": true, "sample_count": true,
                                             "exposure": 0}})",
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
  // The PNG is the preview of this very frame: every pixel is the sRGB encoding (IEC 61966-2-1,
  // written out here) of the EXR's colour at exposure 0, to within one 8-bit code.
  const image::Image png = image::readPng(dir / "frame.png");
  ASSERT_EQ(png.width(), 24);
  ASSERT_EQ(png.height(), 16);
  const auto srgb = [](double v) {
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  };
  double largestCodeError = 0.0, brightest = 0.0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 24; ++x)
      for (const char* name : {"R", "G", "B"}) {
        const double expected = srgb(img.at(x, y, img.channel(name)));
        const double stored = png.at(x, y, png.channel(name));
        largestCodeError = std::max(largestCodeError, std::abs(expected - stored) * 255.0);
        brightest = std::max(brightest, stored);
      }
  EXPECT_LE(largestCodeError, 0.51);
  EXPECT_GT(brightest, 0.1);  // not a blank image
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"frame.exr", "frame.png"}));  // no temporary files left behind
  fs::remove_all(dir);
}

/// The largest code difference between `png` and the sRGB encoding (IEC 61966-2-1, written out
/// here) of `exr`'s colour times 2^stops.
double largestPreviewCodeError(const image::Image& exr, const image::Image& png, double stops) {
  const auto srgb = [](double v) {
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  };
  double largest = 0.0;
  for (int y = 0; y < exr.height(); ++y)
    for (int x = 0; x < exr.width(); ++x)
      for (const char* name : {"R", "G", "B"})
        largest = std::max(largest, std::abs(srgb(static_cast<double>(exr.at(x, y, exr.channel(name))) * std::exp2(stops)) -
                                             static_cast<double>(png.at(x, y, png.channel(name)))) * 255.0);
  return largest;
}

TEST(RenderJob, TheAutomaticPreviewExposureFollowsTheDocumentedRuleAndIsRecorded) {
  const fs::path dir = test::makeTempDirectory("autoexposure");
  const SceneDesc scene = parseScene(R"({"input": {"generator": "taylor-vortex", "resolution": [4, 24, 8]},
                                         "image": {"width": 32, "height": 24}})",
                                     "test", {std::string("output=\"") + (dir / "f.exr").string() + "\""});
  RenderJobOptions options;
  options.quiet = true;
  runRenderJob(scene, options);
  image::ExrAttributes attributes;
  const image::Image exr = image::readExr(dir / "f.exr", &attributes);
  // The rule of docs/scene.md, computed here from the EXR's pixels: Rec. 709 luminance of the
  // covered pixels, 99th percentile by nearest rank, brought to linear 0.8.
  std::vector<double> covered;
  for (int y = 0; y < exr.height(); ++y)
    for (int x = 0; x < exr.width(); ++x)
      if (exr.at(x, y, exr.channel("A")) > 0.0f)
        covered.push_back(0.2126 * static_cast<double>(exr.at(x, y, exr.channel("R"))) +
                          0.7152 * static_cast<double>(exr.at(x, y, exr.channel("G"))) +
                          0.0722 * static_cast<double>(exr.at(x, y, exr.channel("B"))));
  ASSERT_GT(covered.size(), 100u);
  std::sort(covered.begin(), covered.end());
  const double p99 = covered[static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(covered.size()))) - 1];
  const double expected = std::log2(0.8 / p99);
  const double recorded = std::stod(attributes.at("vrf/preview_exposure"));
  EXPECT_NEAR(recorded, expected, 1e-6);
  EXPECT_NE(attributes.at("vrf/preview_exposure_rule").find("automatic"), std::string::npos);
  // The recorded value reproduces the preview.
  EXPECT_LE(largestPreviewCodeError(exr, image::readPng(dir / "f.png"), recorded), 0.51);
  fs::remove_all(dir);
}

TEST(RenderJob, AnExplicitExposureWinsAndNeverTouchesTheExr) {
  const fs::path dir = test::makeTempDirectory("explicitexposure");
  const std::string scene = R"({"input": {"generator": "taylor-vortex", "resolution": [4, 24, 8]},
                                "image": {"width": 32, "height": 24}})";
  RenderJobOptions options;
  options.quiet = true;
  runRenderJob(parseScene(scene, "test", {"output=\"" + (dir / "auto.exr").string() + "\""}), options);
  runRenderJob(parseScene(scene, "test", {"output=\"" + (dir / "set.exr").string() + "\"", "image.exposure=1.5"}),
               options);
  image::ExrAttributes automatic, set;
  const image::Image autoExr = image::readExr(dir / "auto.exr", &automatic);
  const image::Image setExr = image::readExr(dir / "set.exr", &set);
  EXPECT_TRUE(image::identical(autoExr, setExr)) << image::firstDifference(autoExr, setExr);
  EXPECT_EQ(set.at("vrf/preview_exposure"), "1.5");
  EXPECT_EQ(set.at("vrf/preview_exposure_rule"), "image.exposure");
  EXPECT_NE(automatic.at("vrf/preview_exposure"), "1.5");
  EXPECT_LE(largestPreviewCodeError(setExr, image::readPng(dir / "set.png"), 1.5), 0.51);
  fs::remove_all(dir);
}

TEST(RenderJob, AHugeSceneTextIsDigestedNotCopiedIntoTheHeader) {
  const fs::path dir = test::makeTempDirectory("bigscene");
  SceneDesc scene = parseScene(R"({"input": {"generator": "abc", "resolution": [4, 4, 4]},
                                   "image": {"width": 8, "height": 8, "png": false}})",
                               "test", {std::string("output=\"") + (dir / "f.exr").string() + "\""});
  // As a 5 M-entry transfer function makes it: a scene text of 4 MB.
  scene.sourceText = std::string(4'000'000, ' ');
  RenderJobOptions options;
  options.quiet = true;
  runRenderJob(scene, options);
  image::ExrAttributes attributes;
  image::readExr(dir / "f.exr", &attributes);
  EXPECT_EQ(attributes.count("vrf/scene"), 0u);
  EXPECT_EQ(attributes.at("vrf/scene_bytes"), "4000000");
  EXPECT_EQ(attributes.at("vrf/scene_digest").rfind("fnv1a64:", 0), 0u);
  EXPECT_LT(fs::file_size(dir / "f.exr"), 64u * 1024u);  // 8 x 8 RGBA float is 1 KiB of pixels
  fs::remove_all(dir);
}

TEST(RenderJob, AFailureAfterTheFirstFrameKeepsItAndSaysSo) {
  const fs::path dir = test::makeTempDirectory("laterfail");
  gen::GenerateOptions g;
  g.flow = "linear";
  g.resolution = std::array<int, 3>{4, 4, 4};
  io::writeVtu(gen::generateMesh(g), dir / "t0.vtu");
  // The same counts (the pre-flight header check passes) but moved nodes: found only when the
  // second timestep loads, after the first frame is written.
  g.jitter = 0.1;
  io::writeVtu(gen::generateMesh(g), dir / "t1.vtu");
  SceneDesc scene = parseScene(R"({"input": {"file": "t0.vtu", "timesteps": ["t1.vtu"]},
                                   "image": {"width": 12, "height": 12, "png": false}})",
                               "test", {std::string("output=\"") + (dir / "s.exr").string() + "\""});
  RenderJobOptions options;
  options.quiet = true;
  options.sceneDirectory = dir;
  try {
    runRenderJob(scene, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(1 of 2 frames were written before the failure, up to "), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(image::readExr(dir / "s_0000.exr").width(), 12);
  EXPECT_FALSE(fs::exists(dir / "s_0001.exr"));
  fs::remove_all(dir);
}

TEST(RenderJob, APlannedOutputIsRefusedBeforeTheRender) {
  const fs::path dir = test::makeTempDirectory("refuse");
  gen::GenerateOptions g;
  g.flow = "linear";
  g.resolution = std::array<int, 3>{4, 4, 4};
  io::writeVtu(gen::generateMesh(g), dir / "m.vtu");
  fs::create_directory(dir / "o_0001.png");
  SceneDesc scene = parseScene(R"({"input": {"file": "m.vtu"}, "image": {"width": 8, "height": 8},
                                   "frames": {"orbit": 2}})",
                               "test", {std::string("output=\"") + (dir / "o.exr").string() + "\""});
  RenderJobOptions options;
  options.quiet = true;
  options.sceneDirectory = dir;
  EXPECT_THROW(runRenderJob(scene, options), InputError);
  EXPECT_FALSE(fs::exists(dir / "o_0000.exr"));  // the second frame's bad path stops the run before the first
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
  g.jitter = 0.1;
  io::writeVtu(gen::generateMesh(g), dir / "moved.vtu");
  g.resolution = std::array<int, 3>{5, 4, 4};
  io::writeVtu(gen::generateMesh(g), dir / "other.vtu");
  SceneDesc scene = parseScene(R"({"input": {"file": "t0.vtu", "timesteps": ["t1.vtu"]},
                                   "image": {"width": 12, "height": 12, "png": false}})",
                               "test", {std::string("output=\"") + (dir / "s.exr").string() + "\""});
  RenderJobOptions options;
  options.quiet = true;
  options.sceneDirectory = dir;
  EXPECT_EQ(runRenderJob(scene, options).exrFiles.size(), 2u);
  // Other counts: refused by the pre-flight header check, before any frame renders.
  scene.input.timesteps = {"other.vtu"};
  try {
    runRenderJob(scene, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("other.vtu: input.timesteps: the timestep has 150 nodes, the first file "),
              std::string::npos)
        << e.what();
  }
  // The same counts, other node positions: refused when the timestep loads.
  scene.input.timesteps = {"moved.vtu"};
  try {
    runRenderJob(scene, options);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("moved.vtu: mesh: differs from the first timestep"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vrf::render
