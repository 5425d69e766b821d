// `vrf render` of one file storing several time steps (issue 14): an Exodus II file, a CGNS file
// (BaseIterativeData, FlowSolutionPointers) and an EnSight Gold case with a time set render one
// frame per step, out_0000.exr ..., each EXR header holding the step's time, the traversal built
// once; frame k is pixel-equal to a render of step k read through the API
// (io::ReadOptions::timeStep) and rendered on its own (render::MeshFrames); `--frames` picks
// steps; a missing or truncated later step is refused before any frame is written. The files are
// written by libexodusii and the CGNS library, and by hand to the EnSight Gold format
// (tests/fixtures/stored_step_files.h); the C Binary case is foamToEnsight's (tests/data/openfoam).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "fixtures/stored_step_files.h"
#include "support/exr_attribute.h"
#include "support/json_file.h"
#include "support/file_text.h"
#include "support/run_command.h"
#include "support/temp_directory.h"
#include "vrf/image/exr.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/render/mesh_frames.h"
#include "vrf/render/scene.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::runVrf;

const std::vector<double> kTimes{0.0, 0.5, 1.25, 2.0};
constexpr int kWidth = 24, kHeight = 20;

std::vector<std::string> renderArgs(const fs::path& input, const fs::path& output) {
  return {"render", "--input", input.string(), "-o", output.string(), "--set", "image.width=" + std::to_string(kWidth),
          "--set", "image.height=" + std::to_string(kHeight), "--set", "image.png=false", "--threads", "1", "--quiet"};
}

/// Step `step` of `path` read through the reader's API and rendered alone, with the scene
/// `vrf render --input path` builds from renderArgs' keys; seen through the camera recorded in
/// `cameraOf`'s header when given (a sequence keeps its first frame's camera).
image::Image renderStepAlone(const fs::path& path, std::size_t step, const fs::path& cameraOf = {}) {
  const io::LoadedMesh loaded =
      io::readMesh(path, io::ReadOptions{mesh::ValidationPolicy::Error, io::defaultReadLimits(), step});
  std::vector<std::string> overrides{"image.width=" + std::to_string(kWidth), "image.height=" + std::to_string(kHeight)};
  if (!cameraOf.empty()) {
    image::ExrAttributes attributes;
    image::readExr(cameraOf, &attributes);
    const nlohmann::json camera = nlohmann::json::parse(attributes.at("vrf/camera"));
    for (const auto& [key, value] : camera.items())
      overrides.push_back("camera." + key + "=" + value.dump());
  }
  const render::SceneDesc scene = render::parseScene(nlohmann::json{{"input", path.string()}}.dump(), "test", overrides);
  const render::MeshFrames frames(loaded.mesh, scene, path.string());
  render::FrameStats stats;
  return frames.render(0, stats);
}

/// Pixels (all channels) that differ between two images of the same size.
int differingPixels(const image::Image& a, const image::Image& b) {
  EXPECT_EQ(a.channelNames(), b.channelNames());
  EXPECT_EQ(a.width(), b.width());
  EXPECT_EQ(a.height(), b.height());
  int differing = 0;
  for (int y = 0; y < a.height(); ++y)
    for (int x = 0; x < a.width(); ++x)
      for (int c = 0; c < a.channelCount(); ++c)
        if (a.at(x, y, c) != b.at(x, y, c)) {
          ++differing;
          break;
        }
  return differing;
}

float maxAlpha(const image::Image& img) {
  float alpha = 0.0f;
  for (int y = 0; y < img.height(); ++y)
    for (int x = 0; x < img.width(); ++x) alpha = std::max(alpha, img.at(x, y, img.channel("A")));
  return alpha;
}

struct Fixture {
  std::string name;
  fs::path file;
};

std::vector<Fixture> writeFixtures(const test::TemporaryDirectory& dir) {
  test::writeExodusSteps(dir / "box.exo", kTimes);
  test::writeCgnsSteps(dir / "box.cgns", kTimes);
  return {{"exodus", dir / "box.exo"}, {"cgns", dir / "box.cgns"},
          {"ensight", test::writeEnsightSteps(dir / "ensight", kTimes)}};
}

TEST(StoredStepsRender, EachStepIsAFrameEqualToThatStepRenderedAlone) {
  test::TemporaryDirectory dir("stored-steps");
  for (const Fixture& fixture : writeFixtures(dir)) {
    SCOPED_TRACE(fixture.name);
    // The listing the sequence follows: the times written.
    ASSERT_EQ(io::meshTimeValues(fixture.file), kTimes);
    const fs::path out = dir / (fixture.name + ".exr");
    std::vector<std::string> args = renderArgs(fixture.file, out);
    args.insert(args.end(), {"--timings", (dir / (fixture.name + ".json")).string()});
    const auto result = runVrf(args);
    ASSERT_EQ(result.exitCode, 0) << result.err;
    EXPECT_FALSE(fs::exists(out));  // a sequence numbers its frames
    const nlohmann::json timings = test::readJsonFile(dir / (fixture.name + ".json"));
    EXPECT_EQ(timings["frames"], 4);
    EXPECT_EQ(timings["traversal_builds"], 1);  // one geometry for every step
    const std::vector<std::string> times{"0", "0.5", "1.25", "2"};
    std::vector<image::Image> frames;
    for (std::size_t k = 0; k < kTimes.size(); ++k) {
      SCOPED_TRACE(k);
      const fs::path frame = dir / (fixture.name + "_000" + std::to_string(k) + ".exr");
      EXPECT_EQ(test::exrAttribute(frame, "vrf/time"), times[k]);
      frames.push_back(image::readExr(frame));
      EXPECT_GT(maxAlpha(frames.back()), 0.05f) << "the box covers part of the frame";
      EXPECT_EQ(differingPixels(frames.back(), renderStepAlone(fixture.file, k)), 0);
    }
    EXPECT_FALSE(fs::exists(dir / (fixture.name + "_0004.exr")));
    // The steps hold different flows: the frames are not one picture four times.
    for (std::size_t k = 1; k < frames.size(); ++k) EXPECT_GT(differingPixels(frames[0], frames[k]), 10) << k;
  }
}

TEST(StoredStepsRender, FramesPicksStepsAndTheFramesKeepTheirNumbers) {
  test::TemporaryDirectory dir("stored-steps-frames");
  for (const Fixture& fixture : writeFixtures(dir)) {
    SCOPED_TRACE(fixture.name);
    const fs::path out = dir / (fixture.name + ".exr");
    std::vector<std::string> args = renderArgs(fixture.file, out);
    args.insert(args.end(), {"--frames", "1:3"});
    const auto result = runVrf(args);
    ASSERT_EQ(result.exitCode, 0) << result.err;
    EXPECT_FALSE(fs::exists(dir / (fixture.name + "_0000.exr")));
    EXPECT_FALSE(fs::exists(dir / (fixture.name + "_0003.exr")));
    for (std::size_t k : {1u, 2u}) {
      const fs::path frame = dir / (fixture.name + "_000" + std::to_string(k) + ".exr");
      EXPECT_EQ(test::exrAttribute(frame, "vrf/time"), k == 1 ? "0.5" : "1.25");
      EXPECT_EQ(differingPixels(image::readExr(frame), renderStepAlone(fixture.file, k)), 0) << k;
    }
  }
}

TEST(StoredStepsRender, AOneStepFileRendersOnePlainFrame) {
  test::TemporaryDirectory dir("stored-steps-one");
  test::writeExodusSteps(dir / "one.exo", {0.75});
  test::writeCgnsSteps(dir / "one.cgns", {0.75});
  const fs::path ensight = test::writeEnsightSteps(dir / "ensight", {0.75});
  for (const fs::path& file : {dir / "one.exo", dir / "one.cgns", ensight}) {
    SCOPED_TRACE(file);
    const fs::path out = dir / (file.extension().string().substr(1) + ".exr");
    const auto result = runVrf(renderArgs(file, out));
    ASSERT_EQ(result.exitCode, 0) << result.err;
    EXPECT_EQ(test::exrAttribute(out, "vrf/time"), "<none>");  // as before: the plain name, no time
    EXPECT_FALSE(fs::exists(dir / (out.stem().string() + "_0000.exr")));
  }
}

TEST(StoredStepsRender, AMissingOrTruncatedLaterStepIsRefusedBeforeTheFirstFrame) {
  test::TemporaryDirectory dir("stored-steps-broken");
  const auto expectRefused = [&](const fs::path& input, const std::string& message, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = renderArgs(input, dir / "out.exr");
    args.insert(args.end(), extra.begin(), extra.end());
    const auto result = runVrf(args);
    EXPECT_EQ(result.exitCode, 1);
    EXPECT_EQ(result.err, "vrf: error: " + message + "\n");
    for (const auto& entry : fs::directory_iterator(dir.path()))
      EXPECT_NE(entry.path().extension(), ".exr") << "nothing is written: " << entry.path();
  };
  // EnSight: the last step's variable file is missing (file numbers 1, 3, 5, 7).
  const fs::path ascii = test::writeEnsightSteps(dir / "ascii", kTimes);
  fs::remove(dir / "ascii/vel.0007");
  expectRefused(ascii, ascii.string() + ": step 3 (time 2): file 'vel.0007': not found");
  // ... unless the selection stops before it.
  {
    const auto result = runVrf([&] {
      auto args = renderArgs(ascii, dir / "ascii/kept.exr");
      args.insert(args.end(), {"--frames", ":3"});
      return args;
    }());
    EXPECT_EQ(result.exitCode, 0) << result.err;
    EXPECT_TRUE(fs::exists(dir / "ascii/kept_0002.exr"));
    fs::remove(dir / "ascii/kept_0000.exr");
    fs::remove(dir / "ascii/kept_0001.exr");
    fs::remove(dir / "ascii/kept_0002.exr");
  }
  // A step's file that is a folder.
  fs::create_directory(dir / "ascii/vel.0007");
  expectRefused(ascii, ascii.string() + ": step 3 (time 2): file 'vel.0007': not a regular file; inputs must be regular files");

  // foamToEnsight's C Binary case with its last step's U cut short: the same geometry makes every
  // step's file as long as the first's.
  fs::copy(fs::path(VRF_TEST_SOURCE_DIR) / "data/openfoam/ensight", dir / "binary", fs::copy_options::recursive);
  const fs::path lastU = dir / "binary/data/00000002/U";
  const std::uintmax_t fullSize = fs::file_size(lastU);
  fs::resize_file(lastU, fullSize - 4);
  const fs::path binary = dir / "binary/cavity432.case";
  expectRefused(binary,
                binary.string() + ": step 2 (time 0.02): file 'data/00000002/U' has " + std::to_string(fullSize - 4) +
                    " bytes, that of step 0 " + std::to_string(fullSize) +
                    ": with one geometry every step's 'U' file has the same length (truncated or corrupt)",
                {"--set", "input.velocity_array=U"});

  // Exodus II: one file holds every step; cut short, its netCDF header's declared size refuses it.
  test::writeExodusSteps(dir / "cut.exo", kTimes);
  const std::uintmax_t exoSize = fs::file_size(dir / "cut.exo");
  fs::resize_file(dir / "cut.exo", exoSize - 8);
  const auto cut = runVrf(renderArgs(dir / "cut.exo", dir / "out.exr"));
  EXPECT_EQ(cut.exitCode, 1);
  EXPECT_TRUE(test::isOneLine(cut.err)) << cut.err;
  EXPECT_NE(cut.err.find("truncated: the netCDF header declares " + std::to_string(exoSize)), std::string::npos) << cut.err;
  EXPECT_FALSE(fs::exists(dir / "out_0000.exr"));
}

TEST(StoredStepsRender, AnOrbitOrTimestepFilesWithStoredStepsAreRefused) {
  test::TemporaryDirectory dir("stored-steps-orbit");
  test::writeExodusSteps(dir / "box.exo", kTimes);
  std::vector<std::string> args = renderArgs(dir / "box.exo", dir / "out.exr");
  args.insert(args.end(), {"--set", "frames.orbit=3"});
  const auto orbit = runVrf(args);
  EXPECT_EQ(orbit.exitCode, 1);
  EXPECT_EQ(orbit.err, "vrf: error: scene: frames.orbit: an orbit and an input's time steps cannot be combined (" +
                           (dir / "box.exo").string() + " has 4)\n");
  args = renderArgs(dir / "box.exo", dir / "out.exr");
  args.insert(args.end(), {"--set", "input.timesteps=[\"more.exo\"]"});
  const auto timesteps = runVrf(args);
  EXPECT_EQ(timesteps.exitCode, 1);
  EXPECT_EQ(timesteps.err, "vrf: error: scene: input.timesteps: cannot be combined with an input that stores time "
                           "steps (" + (dir / "box.exo").string() + " has 4)\n");
}

TEST(StoredStepsRender, AnEnsightGeometryOnTheTimeSetRebuildsTheTraversalWhenItChanges) {
  test::TemporaryDirectory dir("stored-steps-moving");
  const fs::path casePath = test::writeEnsightSteps(dir.path(), kTimes);
  // Geometry files geo.0001 ... geo.0007: the first three the fixture's, the last with node 1
  // moved from x = 0 to x = -0.1 (a valid hexahedron still).
  const std::string geometry = test::readFileText(dir / "box.geo");
  for (const char* number : {"0001", "0003", "0005"}) fs::copy_file(dir / "box.geo", dir / ("geo." + std::string(number)));
  const std::size_t count = geometry.find("coordinates\n");
  ASSERT_NE(count, std::string::npos);
  const std::size_t firstX = geometry.find('\n', count + 12) + 1;
  ASSERT_EQ(geometry.substr(firstX, 13), " 0.00000e+00\n");
  std::ofstream(dir / "geo.0007", std::ios::binary) << geometry.substr(0, firstX) + "-1.00000e-01" + geometry.substr(firstX + 12);
  std::string caseText = test::readFileText(casePath);
  const std::size_t model = caseText.find("model: box.geo");
  ASSERT_NE(model, std::string::npos);
  caseText.replace(model, 14, "model: 1 geo.****");
  std::ofstream(casePath, std::ios::binary) << caseText;

  std::vector<std::string> args = renderArgs(casePath, dir / "out.exr");
  args.insert(args.end(), {"--timings", (dir / "t.json").string()});
  const auto result = runVrf(args);
  ASSERT_EQ(result.exitCode, 0) << result.err;
  const nlohmann::json timings = test::readJsonFile(dir / "t.json");
  EXPECT_EQ(timings["frames"], 4);
  EXPECT_EQ(timings["traversal_builds"], 2);  // steps 0-2 share a geometry, step 3 brings its own
  for (std::size_t k = 0; k < kTimes.size(); ++k) {
    const fs::path frame = dir / ("out_000" + std::to_string(k) + ".exr");
    EXPECT_EQ(differingPixels(image::readExr(frame), renderStepAlone(casePath, k, frame)), 0) << k;
  }
  // The moved node shows: the last step alone, framed by its own bounds, is another picture.
  EXPECT_GT(differingPixels(image::readExr(dir / "out_0003.exr"), renderStepAlone(casePath, 3)), 10);
}

TEST(StoredStepsRender, TwoRanksWriteTheOneProcessFrames) {
  test::TemporaryDirectory dir("stored-steps-mpi");
  test::writeExodusSteps(dir / "box.exo", kTimes);
  std::vector<std::string> args = renderArgs(dir / "box.exo", dir / "mpi.exr");
  args.insert(args.end(), {"--timings", (dir / "t.json").string()});
  const auto result = test::runMpi(2, args);
  ASSERT_EQ(result.exitCode, 0) << result.err;
  EXPECT_EQ(test::readJsonFile(dir / "t.json")["traversal_builds"], 1);
  for (std::size_t k = 0; k < kTimes.size(); ++k) {
    const fs::path frame = dir / ("mpi_000" + std::to_string(k) + ".exr");
    EXPECT_EQ(test::exrAttribute(frame, "vrf/time"), k == 2 ? "1.25" : k == 3 ? "2" : k == 1 ? "0.5" : "0");
    EXPECT_EQ(differingPixels(image::readExr(frame), renderStepAlone(dir / "box.exo", k)), 0) << k;
  }
}

TEST(StoredStepsInfo, ListsTheTimeStepsInTextAndJson) {
  test::TemporaryDirectory dir("stored-steps-info");
  for (const Fixture& fixture : writeFixtures(dir)) {
    SCOPED_TRACE(fixture.name);
    const auto json = runVrf({"info", "--json", fixture.file.string()});
    ASSERT_EQ(json.exitCode, 0) << json.err;
    const nlohmann::json info = nlohmann::json::parse(json.out);
    EXPECT_EQ(info["time_steps"]["count"], 4);
    EXPECT_EQ(info["time_steps"]["values"].get<std::vector<double>>(), kTimes);
    const auto text = runVrf({"info", fixture.file.string()});
    ASSERT_EQ(text.exitCode, 0) << text.err;
    EXPECT_NE(text.out.find("  time steps: 4 (0, 0.5, 1.25, 2); vrf render renders one frame per step\n"),
              std::string::npos)
        << text.out;
  }
  // Formats without stored steps say so with null.
  ASSERT_EQ(runVrf({"generate", "abc", "--resolution", "3", "-o", (dir / "abc.vtu").string()}).exitCode, 0);
  const auto vtu = runVrf({"info", "--json", (dir / "abc.vtu").string()});
  ASSERT_EQ(vtu.exitCode, 0) << vtu.err;
  EXPECT_TRUE(nlohmann::json::parse(vtu.out)["time_steps"].is_null());
}

}  // namespace
}  // namespace vrf
