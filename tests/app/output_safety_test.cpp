// The output rules of every `vrf` command (docs/reliability.md, "Outputs"): an existing
// non-regular file is never replaced, an output is never an input, two outputs of a run never
// share a path, a failed run leaves the previous outputs as they were, and interrupted runs
// leave no temporaries.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "support/run_command.h"
#include "vrf/core/atomic_file.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::runVrf;

// "R" of issue 13: a small, single-threaded render.
const std::vector<std::string> kSmallRender{"--threads", "1", "--set", "image.width=32", "--set", "image.height=32", "--quiet"};

std::string readText(const fs::path& path) { return readWholeFile(path); }

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

/// Names in `dir` that start with '.': the temporaries and spools a run must not leave.
std::vector<std::string> hiddenFilesIn(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.path().filename().string().front() == '.') names.push_back(entry.path().filename().string());
  return names;
}

std::vector<std::string> concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

class OutputSafety : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::makeTempDirectory("outputs");
    mesh_ = dir_ / "mesh.vtu";
    const auto generated = runVrf({"generate", "taylor-vortex", "--resolution", "4,24,8", "-o", mesh_.string()});
    ASSERT_EQ(generated.exitCode, 0) << generated.err;
    meshBytes_ = readText(mesh_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  test::CommandResult render(const fs::path& output, std::vector<std::string> extra = {}) {
    return runVrf(concat(concat({"render", "--input", mesh_.string(), "-o", output.string()}, kSmallRender), extra));
  }

  fs::path dir_, mesh_;
  std::string meshBytes_;
};

TEST_F(OutputSafety, RenderDeriveCompareAndTimingsNeverReplaceADeviceNode) {
  if (::geteuid() != 0) GTEST_SKIP() << "mknod of a character device needs root";
  const fs::path node = dir_ / "null.vtu";  // .vtu: generate insists on the extension
  ASSERT_EQ(::mknod(node.c_str(), S_IFCHR | 0666, ::makedev(1, 3)), 0);  // the null device's numbers
  ASSERT_EQ(render(dir_ / "ok.exr").exitCode, 0);
  const std::vector<test::CommandResult> runs{
      render(node),
      render(dir_ / "t.exr", {"--timings", node.string()}),
      runVrf({"derive", mesh_.string(), "-o", node.string()}),
      runVrf({"compare", (dir_ / "ok.exr").string(), (dir_ / "ok.png").string(), "--diff", node.string()}),
      runVrf({"partition", mesh_.string(), "-o", node.string(), "--pieces", "2"}),
      runVrf({"generate", "abc", "--resolution", "2,2,2", "-o", node.string()})};
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].exitCode, 1) << i << ": " << runs[i].err;
    EXPECT_NE(runs[i].err.find("null.vtu: output: is a character device, not a regular file"), std::string::npos)
        << i << ": " << runs[i].err;
    struct stat info {};
    ASSERT_EQ(::stat(node.c_str(), &info), 0);
    EXPECT_TRUE(S_ISCHR(info.st_mode)) << "run " << i << " replaced the device node";
    EXPECT_EQ(info.st_rdev, ::makedev(1, 3));
  }
  EXPECT_FALSE(fs::exists(dir_ / "t.exr"));  // refused before rendering: nothing written
  EXPECT_TRUE(hiddenFilesIn(dir_).empty());
}

TEST_F(OutputSafety, AFifoOutputIsRefusedAndSurvives) {
  const fs::path fifo = dir_ / "pipe.vtu";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto derived = runVrf({"derive", mesh_.string(), "-o", fifo.string()});
  EXPECT_EQ(derived.exitCode, 1);
  EXPECT_NE(derived.err.find("pipe.vtu: output: is a FIFO"), std::string::npos) << derived.err;
  const auto generated = runVrf({"generate", "abc", "--resolution", "2,2,2", "-o", fifo.string()});
  EXPECT_EQ(generated.exitCode, 1) << generated.err;
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_TRUE(hiddenFilesIn(dir_).empty());
}

TEST_F(OutputSafety, AnOutputThatIsAnInputIsRefusedAndTheInputKept) {
  const auto same = render(mesh_);
  EXPECT_EQ(same.exitCode, 1);
  EXPECT_NE(same.err.find("refusing to overwrite an input"), std::string::npos) << same.err;
  // A hard link to the mesh is the same file under another name.
  fs::create_hard_link(mesh_, dir_ / "link.exr");
  EXPECT_EQ(render(dir_ / "link.exr").exitCode, 1);
  EXPECT_EQ(runVrf({"derive", mesh_.string(), "-o", (dir_ / "link.exr").string()}).exitCode, 1);
  EXPECT_EQ(readText(mesh_), meshBytes_);
  // The scene file is an input too.
  const fs::path scene = dir_ / "scene.json";
  writeText(scene, R"({"input": "mesh.vtu"})");
  const auto sceneRun = runVrf(concat({"render", scene.string(), "-o", scene.string()}, kSmallRender));
  EXPECT_EQ(sceneRun.exitCode, 1) << sceneRun.err;
  EXPECT_EQ(readText(scene), R"({"input": "mesh.vtu"})");
  // compare --diff onto one of the compared images.
  ASSERT_EQ(render(dir_ / "a.exr").exitCode, 0);
  const std::string png = readText(dir_ / "a.png");
  const auto diff = runVrf({"compare", (dir_ / "a.exr").string(), (dir_ / "a.png").string(), "--diff",
                            (dir_ / "a.png").string()});
  EXPECT_EQ(diff.exitCode, 1) << diff.err;
  EXPECT_EQ(readText(dir_ / "a.png"), png);
}

TEST_F(OutputSafety, APngOutputPathIsRefusedRatherThanOverwrittenByThePreview) {
  const auto result = render(dir_ / "out.png");
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.err.find("out.png: output: names a PNG"), std::string::npos) << result.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.png"));
}

TEST_F(OutputSafety, AFailedRunLeavesThePreviousOutputsAsTheyWere) {
  writeText(dir_ / "out.exr", "previous EXR");
  fs::create_directory(dir_ / "out.png");  // the preview cannot be written
  const auto result = render(dir_ / "out.exr");
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.err.find("out.png: output: is a directory"), std::string::npos) << result.err;
  EXPECT_EQ(readText(dir_ / "out.exr"), "previous EXR");
  EXPECT_TRUE(hiddenFilesIn(dir_).empty());
}

TEST_F(OutputSafety, AMissingTimestepIsFoundBeforeTheFirstFrame) {
  const fs::path scene = dir_ / "steps.json";
  writeText(scene, R"({"input": {"file": "mesh.vtu", "timesteps": ["missing.vtu"]}})");
  const auto result = runVrf(concat({"render", scene.string(), "-o", (dir_ / "out.exr").string()}, kSmallRender));
  EXPECT_EQ(result.exitCode, 1);
  EXPECT_NE(result.err.find("missing.vtu"), std::string::npos) << result.err;
  EXPECT_FALSE(fs::exists(dir_ / "out_0000.exr"));
  EXPECT_FALSE(fs::exists(dir_ / "out_0000.png"));
}

TEST_F(OutputSafety, AFailedPartitionLeavesNoPieces) {
  fs::create_directory(dir_ / "parts.pvtu");  // the .pvtu cannot be written after the pieces
  const auto result = runVrf({"partition", mesh_.string(), "-o", (dir_ / "parts.pvtu").string(), "--pieces", "3"});
  EXPECT_EQ(result.exitCode, 1);
  for (int i = 0; i < 3; ++i) EXPECT_FALSE(fs::exists(dir_ / ("parts_" + std::to_string(i) + ".vtu"))) << i;
  // A piece path that is taken by a directory: nothing is written either, not even piece 0.
  fs::create_directory(dir_ / "p_1.vtu");
  EXPECT_EQ(runVrf({"partition", mesh_.string(), "-o", (dir_ / "p.pvtu").string(), "--pieces", "3"}).exitCode, 1);
  EXPECT_FALSE(fs::exists(dir_ / "p_0.vtu"));
  EXPECT_FALSE(fs::exists(dir_ / "p.pvtu"));
  EXPECT_TRUE(hiddenFilesIn(dir_).empty());
}

TEST_F(OutputSafety, ARunRemovesTheStaleTemporariesOfAKilledRun) {
  const pid_t dead = ::fork();
  if (dead == 0) ::_exit(0);
  int status = 0;
  ::waitpid(dead, &status, 0);
  const std::string pid = std::to_string(dead);
  writeText(dir_ / (".out.exr.tmp." + pid + ".41"), "partial EXR of a killed run");
  writeText(dir_ / (".out.png.tmp." + pid + ".42"), "partial PNG of a killed run");
  ASSERT_EQ(render(dir_ / "out.exr").exitCode, 0);
  EXPECT_TRUE(hiddenFilesIn(dir_).empty());
}

TEST_F(OutputSafety, SigtermDuringGenerateRemovesTheSpoolAndExitsWith143) {
  const fs::path output = dir_ / "big.vtu";
  const pid_t child = ::fork();
  if (child == 0) {
    const int null = ::open("/dev/null", O_RDWR);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execl(VRF_EXECUTABLE, VRF_EXECUTABLE, "generate", "taylor-vortex", "--resolution", "64,768,128", "--gradient",
            "-o", output.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until the run is writing (a hidden spool or temporary exists), then interrupt it.
  bool writing = false;
  for (int i = 0; i < 3000 && !writing; ++i) {
    writing = !hiddenFilesIn(dir_).empty();
    if (!writing) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(child, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(writing) << "the generator never started writing";
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_TRUE(hiddenFilesIn(dir_).empty());
  EXPECT_FALSE(fs::exists(output));
}

}  // namespace
}  // namespace vrf
