// `vrf render` on time series (issue 14): a .pvd or .series renders one frame per file in time
// order (out_0000.exr ...), each EXR header holding the frame's time; the traversal is built once
// while the mesh stays the same; `--frames` picks a range; hostile entries are refused with one
// line before any frame renders. The series are files ParaView and foamToVTK wrote
// (tests/data/real/pvd, tests/data/openfoam/vtk) or written here.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "support/exr_attribute.h"
#include "support/json_file.h"
#include "support/run_command.h"
#include "support/temp_directory.h"
#include "vrf/image/exr.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::runVrf;
const fs::path kData = fs::path(VRF_TEST_SOURCE_DIR) / "data";

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::vector<std::string> renderArgs(const fs::path& input, const fs::path& output) {
  return {"render", "--input", input.string(), "-o", output.string(), "--set", "image.width=16", "--set",
          "image.height=16", "--set", "image.png=false", "--threads", "1", "--quiet"};
}

TEST(SeriesCli, RendersTheParaViewPvdFrameByFrameWithItsTimes) {
  test::TemporaryDirectory dir("series-pvd");
  std::vector<std::string> args = renderArgs(kData / "real/pvd/box_series.pvd", dir / "out.exr");
  args.insert(args.end(), {"--timings", (dir / "t.json").string()});
  const auto result = runVrf(args);
  ASSERT_EQ(result.exitCode, 0) << result.err;
  EXPECT_EQ(test::exrAttribute(dir / "out_0000.exr", "vrf/time"), "0");
  EXPECT_EQ(test::exrAttribute(dir / "out_0001.exr", "vrf/time"), "0.5");
  EXPECT_EQ(test::exrAttribute(dir / "out_0002.exr", "vrf/time"), "1.25");
  EXPECT_FALSE(fs::exists(dir / "out_0003.exr"));
  const nlohmann::json timings = test::readJsonFile(dir / "t.json");
  EXPECT_EQ(timings["frames"], 3);
  EXPECT_EQ(timings["traversal_builds"], 1);  // the three files share one mesh
}

TEST(SeriesCli, FramesSelectsARangeAndOutputsKeepTheirNumbers) {
  test::TemporaryDirectory dir("series-frames");
  std::vector<std::string> args = renderArgs(kData / "real/pvd/box_series.pvd", dir / "out.exr");
  args.insert(args.end(), {"--frames", "1:", "--timings", (dir / "t.json").string()});
  const auto result = runVrf(args);
  ASSERT_EQ(result.exitCode, 0) << result.err;
  EXPECT_FALSE(fs::exists(dir / "out_0000.exr"));
  EXPECT_EQ(test::exrAttribute(dir / "out_0001.exr", "vrf/time"), "0.5");
  EXPECT_EQ(test::exrAttribute(dir / "out_0002.exr", "vrf/time"), "1.25");
  EXPECT_EQ(test::readJsonFile(dir / "t.json")["frames"], 2);
  // One frame of the sequence still carries its number; a step picks every S-th frame.
  args = renderArgs(kData / "real/pvd/box_series.pvd", dir / "one.exr");
  args.insert(args.end(), {"--frames", "-1"});
  ASSERT_EQ(runVrf(args).exitCode, 0);
  EXPECT_EQ(test::exrAttribute(dir / "one_0002.exr", "vrf/time"), "1.25");
  EXPECT_FALSE(fs::exists(dir / "one.exr"));
  args = renderArgs(kData / "real/pvd/box_series.pvd", dir / "step.exr");
  args.insert(args.end(), {"--frames", "::2"});
  ASSERT_EQ(runVrf(args).exitCode, 0);
  EXPECT_TRUE(fs::exists(dir / "step_0000.exr"));
  EXPECT_FALSE(fs::exists(dir / "step_0001.exr"));
  EXPECT_TRUE(fs::exists(dir / "step_0002.exr"));
  // A range past the end: one line, nothing written.
  args = renderArgs(kData / "real/pvd/box_series.pvd", dir / "none.exr");
  args.insert(args.end(), {"--frames", "3:9"});
  const auto none = runVrf(args);
  EXPECT_EQ(none.exitCode, 1);
  EXPECT_EQ(none.err, "vrf: error: scene: frames.select: selects no frame of the sequence's 3 (frames 0 to 2; B is exclusive)\n");
}

TEST(SeriesCli, FramesAlsoSelectsTimestepsAndOrbits) {
  test::TemporaryDirectory dir("series-orbit");
  const auto result = runVrf({"render", "--default-scene", "-o", (dir / "o.exr").string(), "--set", "input.resolution=4",
                              "--set", "image.width=8", "--set", "image.height=8", "--set", "frames.orbit=4",
                              "--frames", "1:3", "--quiet", "--threads", "1"});
  ASSERT_EQ(result.exitCode, 0) << result.err;
  EXPECT_FALSE(fs::exists(dir / "o_0000.exr"));
  EXPECT_TRUE(fs::exists(dir / "o_0001.exr"));
  EXPECT_TRUE(fs::exists(dir / "o_0002.exr"));
  EXPECT_FALSE(fs::exists(dir / "o_0003.exr"));
  EXPECT_EQ(test::exrAttribute(dir / "o_0001.exr", "vrf/time"), "<none>");  // only a time series has times
}

TEST(SeriesCli, RendersFoamToVtkVtmSeries) {
  test::TemporaryDirectory dir("series-vtm");
  std::vector<std::string> args = renderArgs(kData / "openfoam/vtk/cavity432.vtm.series", dir / "cavity.exr");
  args.insert(args.end(), {"--set", "input.velocity_array=U", "--timings", (dir / "t.json").string()});
  const auto result = runVrf(args);
  ASSERT_EQ(result.exitCode, 0) << result.err;
  EXPECT_EQ(test::exrAttribute(dir / "cavity_0000.exr", "vrf/time"), "0");
  EXPECT_EQ(test::exrAttribute(dir / "cavity_0001.exr", "vrf/time"), "0.01");
  EXPECT_EQ(test::exrAttribute(dir / "cavity_0002.exr", "vrf/time"), "0.02");
  EXPECT_EQ(test::readJsonFile(dir / "t.json")["traversal_builds"], 1);
}

TEST(SeriesCli, TheTraversalIsRebuiltOnlyWhenTheMeshChanges) {
  test::TemporaryDirectory dir("series-moving");
  for (const auto& [name, resolution] : {std::pair{"a.vtu", "4,4,4"}, {"b.vtu", "4,4,4"}, {"c.vtu", "5,4,4"}, {"d.vtu", "5,4,4"}})
    ASSERT_EQ(runVrf({"generate", "abc", "--resolution", resolution, "-o", (dir / name).string()}).exitCode, 0);
  // Listed out of time order: rendered a, b (one mesh), c, d (another).
  writeText(dir / "m.vtu.series", R"({"file-series-version": "1.0", "files": [
      {"name": "c.vtu", "time": 3}, {"name": "a.vtu", "time": 1}, {"name": "d.vtu", "time": 4}, {"name": "b.vtu", "time": 2}]})");
  std::vector<std::string> args = renderArgs(dir / "m.vtu.series", dir / "out.exr");
  args.insert(args.end(), {"--timings", (dir / "t.json").string()});
  const auto result = runVrf(args);
  ASSERT_EQ(result.exitCode, 0) << result.err;
  const nlohmann::json timings = test::readJsonFile(dir / "t.json");
  EXPECT_EQ(timings["frames"], 4);
  EXPECT_EQ(timings["traversal_builds"], 2);
  EXPECT_EQ(timings["cells"], 80);  // the last frame's mesh: 5 x 4 x 4
  for (int i = 0; i < 4; ++i) EXPECT_EQ(test::exrAttribute(dir / ("out_000" + std::to_string(i) + ".exr"), "vrf/time"), std::to_string(i + 1));
}

TEST(SeriesCli, HostileEntriesAreOneLineErrorsBeforeAnyFrame) {
  test::TemporaryDirectory dir("series-hostile");
  fs::create_directories(dir / "case");
  fs::copy_file(kData / "real/pvd/box_series/box_series_0_0.vtu", dir / "case/a.vtu");
  ASSERT_EQ(::mkfifo((dir / "case/pipe.vtu").c_str(), 0600), 0);
  fs::copy_file(kData / "real/pvd/box_series/box_series_0_1.vtu", dir / "outside.vtu");
  const fs::path pvd = dir / "case/c.pvd";
  const auto run = [&](const std::string& second) {
    writeText(pvd, "<VTKFile type=\"Collection\">\n<Collection>\n<DataSet timestep=\"0\" file=\"a.vtu\"/>\n"
                   "<DataSet timestep=\"1\" file=\"" + second + "\"/>\n</Collection>\n</VTKFile>\n");
    return runVrf(renderArgs(pvd, dir / "out.exr"));
  };
  const std::string prefix = "vrf: error: " + pvd.string() + ": DataSet 1 (line 4): ";
  const std::string outside = "leaves the folder of the collection; its files must lie in it or below it "
                              "(--allow-outside-pieces follows such paths)\n";
  struct Case {
    std::string name, message;
  };
  for (const Case& c : {Case{"../outside.vtu", "file '../outside.vtu': " + outside},
                        Case{(dir / "outside.vtu").string(), "file '" + (dir / "outside.vtu").string() + "': " + outside},
                        Case{"missing.vtu", "file 'missing.vtu': not found\n"},
                        Case{"pipe.vtu", "file 'pipe.vtu': not a regular file; inputs must be regular files\n"},
                        Case{"c.pvd", "file 'c.pvd': is itself a time series; a collection must name mesh files\n"}}) {
    const auto result = run(c.name);
    EXPECT_EQ(result.exitCode, 1) << c.name;
    EXPECT_EQ(result.err, prefix + c.message);
    EXPECT_FALSE(fs::exists(dir / "out_0000.exr")) << c.name;
  }
  // The .pvtu policy: --allow-outside-pieces follows the file outside.
  std::vector<std::string> args = renderArgs(pvd, dir / "out.exr");
  args.push_back("--allow-outside-pieces");
  run("../outside.vtu");
  const auto allowed = runVrf(args);
  EXPECT_EQ(allowed.exitCode, 0) << allowed.err;
  EXPECT_TRUE(fs::exists(dir / "out_0001.exr"));
  // A time series combined with an orbit.
  args = renderArgs(pvd, dir / "orbit.exr");
  args.insert(args.end(), {"--set", "frames.orbit=3"});
  const auto orbit = runVrf(args);
  EXPECT_EQ(orbit.exitCode, 1);
  EXPECT_EQ(orbit.err, "vrf: error: scene: frames.orbit: an orbit and a time series cannot be combined\n");
}

}  // namespace
}  // namespace vrf
