// `vrf prepare` and `vrf render --input X.vrfcache` (issue 15): the cached render's pixels are
// bitwise the source render's for every model; a stale, orphaned, corrupt or mismatched cache
// is refused with one line, exit 1.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "support/json_file.h"
#include "support/run_command.h"
#include "support/temp_directory.h"
#include "vrf/core/atomic_file.h"
#include "vrf/image/exr.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::runVrf;

class PrepareCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto generated = runVrf({"generate", "wavy-vortex", "--resolution", "4,32,8", "-o", source_.string()});
    ASSERT_EQ(generated.exitCode, 0) << generated.err;
    const auto prepared = runVrf({"prepare", source_.string(), "-o", cache_.string(), "--threads", "2"});
    ASSERT_EQ(prepared.exitCode, 0) << prepared.err;
    EXPECT_NE(prepared.err.find("vrf: prepared 1024 cells"), std::string::npos) << prepared.err;  // 4 x 32 x 8
  }

  test::CommandResult render(const fs::path& input, const std::string& name, std::vector<std::string> extra = {}) {
    std::vector<std::string> arguments{"render", "--input", input.string(), "-o", (dir_ / (name + ".exr")).string(),
                                       "--set", "image.width=24", "--set", "image.height=20", "--set",
                                       "image.png=false", "--threads", "2", "--quiet"};
    arguments.insert(arguments.end(), extra.begin(), extra.end());
    return runVrf(arguments);
  }

  test::TemporaryDirectory dir_{"prepare-cli"};
  fs::path source_ = dir_ / "annulus.vtu";
  fs::path cache_ = dir_ / "annulus.vrfcache";
};

/// Whether two EXR frames hold the same channels with bitwise equal samples.
void expectSamePixels(const fs::path& a, const fs::path& b) {
  const image::Image x = image::readExr(a), y = image::readExr(b);
  ASSERT_EQ(x.width(), y.width());
  ASSERT_EQ(x.height(), y.height());
  ASSERT_EQ(x.channelNames(), y.channelNames());
  bool covered = false;
  for (int c = 0; c < x.channelCount(); ++c) {
    const auto px = x.plane(c), py = y.plane(c);
    EXPECT_EQ(std::memcmp(px.data(), py.data(), px.size_bytes()), 0) << "channel " << x.channelNames()[c];
    for (const float v : px) covered = covered || v != 0.0f;
  }
  EXPECT_TRUE(covered) << "an empty frame proves nothing";
}

TEST_F(PrepareCli, TheCachedRenderIsBitwiseTheSourceRenderForEveryModel) {
  for (const std::string model : {"tensor", "eigen", "scalar"}) {
    const auto direct = render(source_, "direct-" + model, {"--set", "model=" + model});
    ASSERT_EQ(direct.exitCode, 0) << direct.err;
    const fs::path timings = dir_ / ("cached-" + model + ".json");
    const auto cached = render(cache_, "cached-" + model, {"--set", "model=" + model, "--timings", timings.string()});
    ASSERT_EQ(cached.exitCode, 0) << cached.err;
    expectSamePixels(dir_ / ("direct-" + model + ".exr"), dir_ / ("cached-" + model + ".exr"));
    const nlohmann::json json = test::readJsonFile(timings);
    EXPECT_TRUE(json["input_cache"].get<bool>());
    EXPECT_GT(json["seconds_to_first_render"].get<double>(), 0.0);
    EXPECT_LE(json["seconds_to_first_render"].get<double>(), json["times"]["total"].get<double>());
    EXPECT_GT(json["bvh_steps"]["boundary_bvh"].get<double>(), 0.0);
  }
  // The all-hits traversal does not use the face table, and still gets the same image.
  const auto direct = render(source_, "direct-all", {"--set", "sampling.traversal=all-hits"});
  ASSERT_EQ(direct.exitCode, 0) << direct.err;
  const auto cached = render(cache_, "cached-all", {"--set", "sampling.traversal=all-hits"});
  ASSERT_EQ(cached.exitCode, 0) << cached.err;
  expectSamePixels(dir_ / "direct-all.exr", dir_ / "cached-all.exr");
}

TEST_F(PrepareCli, ASceneWhoseInputFileNamesTheCacheUsesIt) {
  fs::create_directory(dir_ / "scenes");
  // Relative to the scene file's directory, as any input.file.
  std::ofstream(dir_ / "scenes" / "cached.json")
      << R"({"input": {"file": "../annulus.vrfcache"}, "model": "eigen",
             "image": {"width": 24, "height": 20, "png": false}})";
  const auto cached = runVrf({"render", (dir_ / "scenes" / "cached.json").string(), "-o",
                              (dir_ / "scene-cached.exr").string(), "--threads", "2", "--quiet"});
  ASSERT_EQ(cached.exitCode, 0) << cached.err;
  const auto direct = render(source_, "scene-direct", {"--set", "model=eigen"});
  ASSERT_EQ(direct.exitCode, 0) << direct.err;
  expectSamePixels(dir_ / "scene-direct.exr", dir_ / "scene-cached.exr");
}

TEST_F(PrepareCli, ATouchedSourceMakesTheCacheStale) {
  fs::last_write_time(source_, fs::last_write_time(source_) + std::chrono::seconds(5));
  const auto result = render(cache_, "stale");
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_TRUE(test::isOneLine(result.err)) << result.err;
  EXPECT_EQ(result.err.rfind("vrf: error: " + cache_.string() + ": source: stale: ", 0), 0u) << result.err;
  EXPECT_FALSE(fs::exists(dir_ / "stale.exr"));
}

TEST_F(PrepareCli, ACacheWhoseSourceIsGoneIsRefused) {
  fs::remove(source_);
  const auto result = render(cache_, "orphan");
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_TRUE(test::isOneLine(result.err)) << result.err;
  EXPECT_NE(result.err.find("is gone"), std::string::npos) << result.err;
}

TEST_F(PrepareCli, ACorruptCacheIsRefused) {
  std::string bytes = readWholeFile(cache_);
  bytes[bytes.size() - 7] = static_cast<char>(bytes[bytes.size() - 7] ^ 0x10);  // inside the last array
  std::ofstream(cache_, std::ios::binary | std::ios::trunc) << bytes;
  // Rewriting changed the cache, not the source: the cache is fresh, but its checksum fails.
  const auto result = render(cache_, "corrupt");
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_TRUE(test::isOneLine(result.err)) << result.err;
  EXPECT_NE(result.err.find("checksum mismatch (the cache is corrupt)"), std::string::npos) << result.err;
}

TEST_F(PrepareCli, DataTheCacheDoesNotHoldIsRefusedWithTheKeyToPrepareWith) {
  auto result = render(cache_, "other-velocity", {"--set", "input.velocity_array=U"});
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.err.find("input.velocity_array: the cache holds the velocity 'velocity'"), std::string::npos)
      << result.err;
  result = render(cache_, "other-array", {"--set", "model=scalar", "--set", "transfer_function.array=pressure"});
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.err.find("run vrf prepare with --set transfer_function.array=pressure"), std::string::npos)
      << result.err;
}

TEST_F(PrepareCli, PrepareRefusesBadTargetsAndInputs) {
  auto result = runVrf({"prepare", source_.string(), "-o", (dir_ / "x.bin").string()});
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.err.find("NAME.vrfcache"), std::string::npos) << result.err;
  result = runVrf({"prepare", cache_.string(), "-o", (dir_ / "again.vrfcache").string()});
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.err.find("is a prepared cache already"), std::string::npos) << result.err;
  // vrf info reads a cache like any mesh.
  result = runVrf({"info", "--json", cache_.string()});
  ASSERT_EQ(result.exitCode, 0) << result.err;
  const nlohmann::json info = nlohmann::json::parse(result.out);
  EXPECT_EQ(info["cells"].get<int>(), 1024);
  EXPECT_EQ(info["format"].get<std::string>(), "vrfcache");
}

}  // namespace
}  // namespace vrf
