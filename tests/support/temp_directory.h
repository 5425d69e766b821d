#pragma once
// Fresh scratch directories for tests that write files. Each is unique (mkdtemp), so parallel
// ctest runs and repeated tests never see each other's files.
#include <cstddef>
#include <filesystem>
#include <string>

namespace vrf::test {

/// A fresh empty directory under the system temp directory, named vrf-<tag>-XXXXXX; the caller
/// removes it if wanted (TemporaryDirectory does so itself).
std::string makeTempDirectory(const std::string& tag);

/// A fresh empty directory that lives as long as the object: removed with its contents on
/// destruction, so a failing assertion does not leave files behind.
class TemporaryDirectory {
 public:
  explicit TemporaryDirectory(const std::string& tag);
  ~TemporaryDirectory();
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }
  /// The path of `name` inside the directory (nothing is created).
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  /// How many entries the directory holds now (to check that nothing stray was left).
  std::size_t entryCount() const;

 private:
  std::filesystem::path path_;
};

}  // namespace vrf::test
