// The hardened scene and camera-file readers seen from the command line: hostile input is exit 1
// with one line "vrf: error: <file>: <place>: <what>", never a crash or an internal error; and
// `vrf info --json` reports the camera and step a render would resolve.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "support/run_command.h"

namespace vrf {
namespace {

using test::runVrf;

class SceneCli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = test::makeTempDirectory("scene_cli"); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string path = dir_ + "/" + name;
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  /// Exit 1 and exactly one line on stderr, starting "vrf: error: <path>: ".
  void expectOneLineError(const test::CommandResult& r, const std::string& path, const std::string& rest) {
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_EQ(r.err.rfind("vrf: error: " + path + ": ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(rest), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
    EXPECT_EQ(r.err.find('\0'), std::string::npos);
  }
  std::string dir_;
};

TEST_F(SceneCli, DeeplyNestedSceneIsExitOneNotACrash) {
  // Used to segfault (exit 139) in the recursive dump of a 100,000-deep document.
  const std::string scene = write("deep.json", R"({"input": "m.vtu", "x": )" + std::string(100000, '[') +
                                                   std::string(100000, ']') + "}");
  expectOneLineError(runVrf({"render", scene, "-o", dir_ + "/o.exr"}), scene, "nested deeper than 64 levels");
}

TEST_F(SceneCli, NumberOverflowIsExitOneNotAnInternalError) {
  // Used to exit 2 with "internal error: number overflow".
  const std::string scene = write("big.json", R"({"input": "m.vtu", "sampling": {"step": 1e400}})");
  expectOneLineError(runVrf({"render", scene}), scene, "sampling.step: number out of range: 1e400");
  const std::string base = write("ok.json", R"({"input": "m.vtu"})");
  expectOneLineError(runVrf({"render", base, "--set", "optics.sigma0=-1e999"}), base, "number out of range");
}

TEST_F(SceneCli, DuplicateKeysAndNulPathsAreRefused) {
  const std::string dup = write("dup.json", "{\"input\": \"a.vtu\",\n \"input\": \"b.vtu\"}");
  expectOneLineError(runVrf({"render", dup}), dup, "input: duplicate key (at line 1, column 2 and at line 2, column 2)");
  const std::string nul = write("nul.json", R"({"input": "mesh\u0000.vtu"})");
  expectOneLineError(runVrf({"render", nul}), nul, "mesh\\u0000.vtu");
}

TEST_F(SceneCli, PathsThatAreNotUtf8AreRefusedByTheirOption) {
  // A Linux name may be any bytes, but the scene (and the EXR header's copy) is JSON: this used
  // to exit 2 with nlohmann's "invalid UTF-8 byte" as an internal error.
  const std::string output = dir_ + "/o\xa1.exr";
  const auto r = runVrf({"render", "--default-scene", "-o", output, "--quiet"});
  expectOneLineError(r, "vrf render", "-o: byte " + std::to_string(dir_.size() + 3) + " of the path is not UTF-8");
  EXPECT_FALSE(std::filesystem::exists(output));
  expectOneLineError(runVrf({"render", "--input", dir_ + "/m\xff.vtu"}), "vrf render", "--input: byte");
}

TEST_F(SceneCli, EmptyPvccProxyIsRefused) {
  // Used to exit 0 with vtkCamera's default camera.
  const std::string pvcc = write("empty.pvcc", "<PVCameraConfiguration><Proxy/></PVCameraConfiguration>");
  expectOneLineError(runVrf({"camera", "convert", pvcc, "--from", "paraview", "--to", "vrf"}), pvcc,
                     "CameraPosition: missing");
  const std::string deep = write("deep.json", std::string(1000, '[') + std::string(1000, ']'));
  expectOneLineError(runVrf({"camera", "convert", deep, "--from", "visit", "--to", "vrf"}), deep,
                     "nested deeper than 64 levels");
}

TEST_F(SceneCli, InfoReportsTheResolvedCameraAndStep) {
  const std::string mesh = std::string(VRF_TEST_SOURCE_DIR) + "/data/vtu/hex_ascii.vtu";  // the 2 x 1 x 1 box of unit cubes
  const test::CommandResult r = runVrf({"info", "--json", mesh});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json info = nlohmann::json::parse(r.out);
  // The box's corners fitted at 0.9 of the half-width, looking along +y: the near face (half a
  // unit before the centre, half-width 1) limits the 30-degree view; tan 15° = 2 - sqrt(3).
  const double distance = 1.0 / (0.9 * (2.0 - std::sqrt(3.0))) + 0.5;
  EXPECT_TRUE(info["camera_automatic"].get<bool>());
  EXPECT_EQ(info["camera"]["focal_point"], nlohmann::json::parse("[1.0, 0.5, 0.5]"));
  EXPECT_NEAR(info["camera"]["position"][1].get<double>(), 0.5 - distance, 1e-12);
  EXPECT_EQ(info["camera"]["projection"], "perspective");
  EXPECT_DOUBLE_EQ(info["default_step"].get<double>(), 0.5);  // half the unit shortest edge
  EXPECT_DOUBLE_EQ(info["default_unit_distance"].get<double>(), 1.0);

  // With a scene: its orthographic 200 x 100 framing fits the box's 2 x 1 side view at 0.9.
  const std::string scene = write("s.json", R"({"input": "x.vtu", "camera": {"projection": "orthographic"},
      "image": {"width": 200, "height": 100}})");
  const test::CommandResult s = runVrf({"info", "--json", mesh, "--scene", scene});
  ASSERT_EQ(s.exitCode, 0) << s.err;
  const nlohmann::json withScene = nlohmann::json::parse(s.out);
  EXPECT_EQ(withScene["camera"]["projection"], "orthographic");
  EXPECT_NEAR(withScene["camera"]["parallel_scale"].get<double>(), 0.5 / 0.9, 1e-12);
  EXPECT_EQ(withScene["image"], nlohmann::json::parse("[200, 100]"));
}

}  // namespace
}  // namespace vrf
