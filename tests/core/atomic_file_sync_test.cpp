// AtomicOutputFile::commit() must make the bytes durable before they become visible: fsync on
// the temporary file, then the rename. A crash between an unsynced rename and the write-back
// would leave an empty or partial file under the final name, which no functional test can see.
// So this test interposes fsync (the executable's definition wins over libc's for every call
// in the process, the vrf libraries included), records which file each call synced and whether
// the target existed at that moment, and forwards to libc's fsync.
#include "vrf/core/atomic_file.h"

#include <dlfcn.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "support/temp_directory.h"

namespace {

struct FsyncCall {
  std::string path;      ///< The file the descriptor refers to.
  bool targetExisted;    ///< Whether the watched target path existed when fsync ran.
};

std::vector<FsyncCall>* recordedCalls = nullptr;
std::filesystem::path watchedTarget;

std::string descriptorPath(int fd) {
  std::array<char, 4096> buffer{};
  const std::string link = "/proc/self/fd/" + std::to_string(fd);
  const ssize_t length = ::readlink(link.c_str(), buffer.data(), buffer.size() - 1);
  return length > 0 ? std::string(buffer.data(), static_cast<std::size_t>(length)) : std::string();
}

}  // namespace

extern "C" int fsync(int fd) {
  using Fsync = int (*)(int);
  static const auto libcFsync = reinterpret_cast<Fsync>(::dlsym(RTLD_NEXT, "fsync"));
  if (recordedCalls != nullptr) recordedCalls->push_back({descriptorPath(fd), std::filesystem::exists(watchedTarget)});
  return libcFsync != nullptr ? libcFsync(fd) : 0;
}

namespace vrf {
namespace {

TEST(AtomicOutputFile, CommitSyncsTheTemporaryFileBeforeTheRename) {
  const test::TemporaryDirectory directory("atomic-fsync");
  const std::filesystem::path target = directory / "frame.ppm";
  std::vector<FsyncCall> calls;
  watchedTarget = target;
  recordedCalls = &calls;
  {
    AtomicOutputFile out(target);
    out.write(std::string_view("P6 1 1 255\n\x01\x02\x03", 14));
    const std::string temporary = std::filesystem::absolute(out.temporaryPath()).string();
    out.commit();
    recordedCalls = nullptr;
    bool syncedTemporary = false;
    for (const FsyncCall& call : calls)
      if (call.path == temporary) {
        syncedTemporary = true;
        EXPECT_FALSE(call.targetExisted) << "fsync ran after the rename";
      }
    EXPECT_TRUE(syncedTemporary) << calls.size() << " fsync call(s), none on " << temporary;
  }
  recordedCalls = nullptr;
  EXPECT_EQ(readWholeFile(target), std::string("P6 1 1 255\n\x01\x02\x03", 14));
}

TEST(AtomicOutputFile, TargetAppearsOnlyAtCommit) {
  const test::TemporaryDirectory directory("atomic-commit");
  const std::filesystem::path target = directory / "mesh.vtu";
  AtomicOutputFile out(target);
  out.write(std::string_view("<VTKFile/>"));
  EXPECT_FALSE(std::filesystem::exists(target));
  out.commit();
  EXPECT_EQ(readWholeFile(target), "<VTKFile/>");
  EXPECT_EQ(directory.entryCount(), 1u);  // the temporary file is gone, renamed onto the target
}

}  // namespace
}  // namespace vrf
