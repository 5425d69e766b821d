// AtomicOutputFile and OutputPlan: a failed, interrupted or killed writer leaves the previous
// target as it was; non-regular targets and outputs that are inputs are refused.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "support/run_command.h"
#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/core/output_plan.h"
#include "vrf/core/signal_cleanup.h"

namespace vrf {
namespace {

namespace fs = std::filesystem;

void writeText(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

std::vector<std::string> namesIn(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// A PID that belonged to a process that has exited and been reaped.
pid_t deadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

TEST(AtomicOutputFile, CommitReplacesTheTargetAndLeavesNoTemporary) {
  const fs::path dir = test::makeTempDirectory("atomic_commit");
  writeText(dir / "out.txt", "old");
  const int registeredBefore = registeredTemporaryCount();
  {
    AtomicOutputFile file(dir / "out.txt");
    EXPECT_EQ(registeredTemporaryCount(), registeredBefore + 1);
    file.write("new contents");
    EXPECT_EQ(readWholeFile(dir / "out.txt"), "old");  // invisible until commit
    file.commit();
  }
  EXPECT_EQ(registeredTemporaryCount(), registeredBefore);
  EXPECT_EQ(readWholeFile(dir / "out.txt"), "new contents");
  EXPECT_EQ(namesIn(dir), std::vector<std::string>{"out.txt"});
  fs::remove_all(dir);
}

TEST(AtomicOutputFile, ProducerThatThrowsMidWriteLeavesThePreviousTargetIntact) {
  const fs::path dir = test::makeTempDirectory("atomic_throw");
  writeText(dir / "frame.exr", "previous frame");
  const int registeredBefore = registeredTemporaryCount();
  EXPECT_THROW(
      {
        AtomicOutputFile file(dir / "frame.exr");
        file.write(std::string(100000, 'x'));
        throw std::runtime_error("producer failed half way");
      },
      std::runtime_error);
  EXPECT_EQ(readWholeFile(dir / "frame.exr"), "previous frame");
  EXPECT_EQ(namesIn(dir), std::vector<std::string>{"frame.exr"});
  EXPECT_EQ(registeredTemporaryCount(), registeredBefore);
  fs::remove_all(dir);
}

TEST(AtomicOutputFile, FullFileSystemIsAnInputErrorAndLeavesThePreviousTargetIntact) {
  const fs::path dir = test::makeTempDirectory("atomic_full");
  writeText(dir / "mesh.vtu", "previous mesh");
  // RLIMIT_FSIZE makes writes past 64 KiB fail with EFBIG, as a full disk fails them with ENOSPC.
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto savedHandler = ::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 64 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    AtomicOutputFile file(dir / "mesh.vtu");
    for (int i = 0; i < 64; ++i) file.write(std::string(4096, 'y'));
    file.commit();
  } catch (const InputError& e) {
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  ::signal(SIGXFSZ, savedHandler);
  EXPECT_NE(message.find("mesh.vtu"), std::string::npos) << message;
  EXPECT_NE(message.find("failed"), std::string::npos) << message;
  EXPECT_EQ(readWholeFile(dir / "mesh.vtu"), "previous mesh");
  EXPECT_EQ(namesIn(dir), std::vector<std::string>{"mesh.vtu"});
  fs::remove_all(dir);
}

TEST(AtomicOutputFile, KilledWriterLeavesTheTargetIntactAndTheNextWriterRemovesItsTemporary) {
  const fs::path dir = test::makeTempDirectory("atomic_kill");
  writeText(dir / "out.exr", "previous");
  const pid_t child = ::fork();
  if (child == 0) {
    AtomicOutputFile file(dir / "out.exr");
    file.write(std::string(10000, 'k'));
    file.finish();
    ::raise(SIGKILL);  // no destructor, no handler: the temporary stays
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  const std::string stalePrefix = ".out.exr.tmp." + std::to_string(child) + ".";
  std::vector<std::string> names = namesIn(dir);
  ASSERT_EQ(names.size(), 2u);
  EXPECT_EQ(names[0].rfind(stalePrefix, 0), 0u) << names[0];
  EXPECT_EQ(readWholeFile(dir / "out.exr"), "previous");

  AtomicOutputFile next(dir / "out.exr");
  next.write("next run");
  next.commit();
  EXPECT_EQ(namesIn(dir), std::vector<std::string>{"out.exr"});
  EXPECT_EQ(readWholeFile(dir / "out.exr"), "next run");
  fs::remove_all(dir);
}

TEST(AtomicOutputFile, SweepKeepsTemporariesOfLiveProcessesAndIgnoresOtherNames) {
  const fs::path dir = test::makeTempDirectory("atomic_sweep");
  const std::string live = ".a.exr.tmp." + std::to_string(::getppid()) + ".12";
  const std::string dead = ".a.exr.spool." + std::to_string(deadPid()) + ".7";
  const std::string other = ".b.exr.tmp." + std::to_string(deadPid()) + ".7";
  const std::string notScratch = ".a.exr.tmp.notapid.7";
  for (const std::string& name : {live, dead, other, notScratch}) writeText(dir / name, "x");
  EXPECT_EQ(removeStaleScratchFiles(dir / "a.exr"), 1);
  std::vector<std::string> expected{live, other, notScratch};
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(namesIn(dir), expected);
  fs::remove_all(dir);
}

TEST(AtomicOutputFile, SigtermRemovesTheTemporaryAndExitsWith143) {
  const fs::path dir = test::makeTempDirectory("atomic_term");
  writeText(dir / "out.exr", "previous");
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  if (child == 0) {
    installSignalCleanup();
    AtomicOutputFile file(dir / "out.exr");
    file.write(std::string(10000, 't'));
    file.finish();
    const char byte = 1;
    if (::write(ready[1], &byte, 1) != 1) ::_exit(3);
    for (;;) ::pause();
  }
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1);
  EXPECT_EQ(namesIn(dir).size(), 2u);  // the temporary exists while the writer runs
  ::kill(child, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ::close(ready[0]);
  ::close(ready[1]);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM);
  EXPECT_EQ(namesIn(dir), std::vector<std::string>{"out.exr"});
  EXPECT_EQ(readWholeFile(dir / "out.exr"), "previous");
  fs::remove_all(dir);
}

TEST(AtomicOutputFile, RefusesAFifoOrADirectoryAtTheTargetAndLeavesIt) {
  const fs::path dir = test::makeTempDirectory("atomic_fifo");
  ASSERT_EQ(::mkfifo((dir / "pipe.exr").c_str(), 0600), 0);
  fs::create_directory(dir / "folder.png");
  try {
    AtomicOutputFile file(dir / "pipe.exr");
    FAIL() << "a FIFO target was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pipe.exr: output: is a FIFO"), std::string::npos) << e.what();
  }
  EXPECT_THROW(AtomicOutputFile(dir / "folder.png"), InputError);
  EXPECT_TRUE(fs::is_fifo(dir / "pipe.exr"));
  EXPECT_TRUE(fs::is_directory(dir / "folder.png"));
  EXPECT_EQ(namesIn(dir), (std::vector<std::string>{"folder.png", "pipe.exr"}));
  fs::remove_all(dir);
}

TEST(AtomicOutputFile, CommitRefusesATargetThatBecameADeviceNode) {
  if (::geteuid() != 0) GTEST_SKIP() << "mknod of a character device needs root";
  const fs::path dir = test::makeTempDirectory("atomic_mknod");
  AtomicOutputFile file(dir / "out.exr");
  file.write("frame");
  // The null device's numbers (1, 3): a node here must survive the commit.
  ASSERT_EQ(::mknod((dir / "out.exr").c_str(), S_IFCHR | 0600, ::makedev(1, 3)), 0);
  EXPECT_THROW(file.commit(), InputError);
  EXPECT_TRUE(fs::is_character_file(dir / "out.exr"));
  fs::remove_all(dir);
}

TEST(OutputPlan, RefusesAnOutputThatIsAnInputByPathOrByHardLink) {
  const fs::path dir = test::makeTempDirectory("plan_input");
  writeText(dir / "mesh.vtu", "mesh");
  fs::create_hard_link(dir / "mesh.vtu", dir / "link.exr");
  fs::create_directory(dir / "sub");
  OutputPlan plan;
  plan.addInput(dir / "mesh.vtu");
  try {
    plan.addOutput(dir / "sub" / ".." / "mesh.vtu", "-o");
    FAIL() << "the input was accepted as an output";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("refusing to overwrite an input"), std::string::npos) << e.what();
  }
  EXPECT_THROW(plan.addOutput(dir / "link.exr", "-o"), InputError);
  EXPECT_EQ(plan.outputCount(), 0u);
  EXPECT_EQ(readWholeFile(dir / "mesh.vtu"), "mesh");
  fs::remove_all(dir);
}

TEST(OutputPlan, RefusesTwoOutputsOnOnePathAndAParentThatIsAFile) {
  const fs::path dir = test::makeTempDirectory("plan_twice");
  writeText(dir / "file", "x");
  OutputPlan plan;
  plan.addOutput(dir / "out.exr", "output");
  EXPECT_THROW(plan.addOutput(dir / "." / "out.exr", "PNG preview"), InputError);
  EXPECT_THROW(plan.addOutput(dir / "file" / "out.exr", "output"), InputError);
  EXPECT_EQ(plan.outputCount(), 1u);
  fs::remove_all(dir);
}

TEST(OutputPlan, AFailingOutputLeavesEveryPreviousOutputAsItWas) {
  const fs::path dir = test::makeTempDirectory("plan_all");
  writeText(dir / "a.exr", "old a");
  OutputPlan plan;
  const std::size_t a = plan.addOutput(dir / "a.exr", "output");
  const std::size_t b = plan.addOutput(dir / "a.png", "PNG preview");
  plan.open(a).write("new a");
  plan.open(b).write("new b");
  fs::create_directory(dir / "a.png");  // appears after planning: the commit must fail before any rename
  EXPECT_THROW(plan.commit(), InputError);
  plan.discard();
  EXPECT_EQ(readWholeFile(dir / "a.exr"), "old a");
  EXPECT_EQ(namesIn(dir), (std::vector<std::string>{"a.exr", "a.png"}));
  fs::remove_all(dir);
}

TEST(OutputPlan, CommitsOnlyTheOpenedOutputs) {
  const fs::path dir = test::makeTempDirectory("plan_frames");
  OutputPlan plan;
  const std::size_t first = plan.addOutput(dir / "deep" / "f_0000.exr", "output");
  plan.addOutput(dir / "deep" / "f_0001.exr", "output");
  plan.open(first).write("frame 0");
  plan.commit();
  EXPECT_EQ(readWholeFile(dir / "deep" / "f_0000.exr"), "frame 0");
  EXPECT_EQ(namesIn(dir / "deep"), std::vector<std::string>{"f_0000.exr"});
  fs::remove_all(dir);
}

TEST(OutputPlan, CommitWaitsForAnotherRunsCommitInTheSameDirectory) {
  const fs::path dir = test::makeTempDirectory("plan_lock");
  // Another run committing into `dir` holds the directory's lock, as OutputPlan::commit does.
  const int other = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  ASSERT_GE(other, 0);
  ASSERT_EQ(::flock(other, LOCK_EX), 0);
  OutputPlan plan;
  const std::size_t exr = plan.addOutput(dir / "f.exr", "output");
  const std::size_t png = plan.addOutput(dir / "f.png", "PNG preview");
  plan.open(exr).write("exr");
  plan.open(png).write("png");
  std::thread committer([&] { plan.commit(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const bool renamedWhileLocked = fs::exists(dir / "f.exr") || fs::exists(dir / "f.png");
  ::close(other);  // releases the lock
  committer.join();
  EXPECT_FALSE(renamedWhileLocked);
  EXPECT_EQ(readWholeFile(dir / "f.exr"), "exr");
  EXPECT_EQ(readWholeFile(dir / "f.png"), "png");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vrf
