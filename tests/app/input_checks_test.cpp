// Inputs checked before any work (issue 13): every timestep of a frame sequence declares the
// first file's node and cell counts before the first frame renders, and a FIFO given where a
// file is read is refused before it is opened (opening it would block until a writer appears).
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "support/run_command.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;
using test::runVrf;

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

TEST(InputChecks, ATimestepWithAnotherCellCountIsRefusedBeforeTheFirstFrame) {
  test::TemporaryDirectory dir("timestep-counts");
  // 4x4x4 cells = 64 cells on 5^3 = 125 nodes; 4x4x5 = 80 cells on 150 nodes.
  ASSERT_EQ(runVrf({"generate", "abc", "--resolution", "4,4,4", "-o", (dir / "a.vtu").string()}).exitCode, 0);
  ASSERT_EQ(runVrf({"generate", "abc", "--resolution", "4,4,4", "-o", (dir / "b.vtu").string()}).exitCode, 0);
  ASSERT_EQ(runVrf({"generate", "abc", "--resolution", "4,4,5", "-o", (dir / "c.vtu").string()}).exitCode, 0);
  const fs::path scene = dir / "steps.json";
  writeText(scene, R"({"input": {"file": "a.vtu", "timesteps": ["b.vtu", "c.vtu"]}})");
  const auto result = runVrf({"render", scene.string(), "-o", (dir / "out.exr").string(), "--threads", "1", "--set",
                              "image.width=16", "--set", "image.height=16", "--quiet"});
  EXPECT_EQ(result.exitCode, 1) << result.err;
  const std::string expected = "vrf: error: " + (dir / "c.vtu").string() +
                               ": input.timesteps: the timestep has 150 nodes, the first file " +
                               (dir / "a.vtu").string() + " has 125";
  EXPECT_EQ(result.err.rfind(expected, 0), 0u) << result.err;
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  for (const char* name : {"out_0000.exr", "out_0000.png", "out_0001.exr", "out_0002.exr"})
    EXPECT_FALSE(fs::exists(dir / name)) << name;

  // The same node count but other cells (a 4x4x4 box has 125 nodes; these counts are only
  // declared, the peek reads the head): the cell count is checked too.
  writeText(dir / "d.vtu", "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\">\n<UnstructuredGrid>\n"
                           "<Piece NumberOfPoints=\"125\" NumberOfCells=\"63\">\n");
  writeText(scene, R"({"input": {"file": "a.vtu", "timesteps": ["d.vtu"]}})");
  const auto cells = runVrf({"render", scene.string(), "-o", (dir / "out.exr").string(), "--quiet"});
  EXPECT_EQ(cells.exitCode, 1);
  EXPECT_NE(cells.err.find("d.vtu: input.timesteps: the timestep has 63 cells, the first file " +
                           (dir / "a.vtu").string() + " has 64"),
            std::string::npos)
      << cells.err;
  EXPECT_FALSE(fs::exists(dir / "out_0000.exr"));
}

TEST(InputChecks, CompareRefusesAFifoInsteadOfWaitingForAWriter) {
  test::TemporaryDirectory dir("compare-fifo");
  const fs::path fifo = dir / "image.png";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  // Watchdog: should vrf open the FIFO and block, a writer appears after 10 s and closes at once,
  // so the test ends (and fails) instead of hanging. Non-blocking opens fail while no reader is.
  std::atomic<bool> done{false};
  std::thread watchdog([&] {
    const auto start = std::chrono::steady_clock::now();
    while (!done) {
      if (std::chrono::steady_clock::now() - start > std::chrono::seconds(10)) {
        const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
        if (fd >= 0) ::close(fd);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  const auto started = std::chrono::steady_clock::now();
  const auto result = runVrf({"compare", fifo.string(), fifo.string()});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  done = true;
  watchdog.join();
  EXPECT_EQ(result.exitCode, 1) << result.err;
  EXPECT_EQ(result.err, "vrf: error: " + fifo.string() + ": not a regular file (a FIFO); inputs must be regular files\n");
  EXPECT_LT(seconds, 10.0);
}

}  // namespace
}  // namespace vrf
