#include "support/temp_directory.h"

#include <unistd.h>

#include <iterator>
#include <stdexcept>
#include <system_error>

namespace vrf::test {

std::string makeTempDirectory(const std::string& tag) {
  std::string pattern = (std::filesystem::temp_directory_path() / ("vrf-" + tag + "-XXXXXX")).string();
  if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
  return pattern;
}

TemporaryDirectory::TemporaryDirectory(const std::string& tag) : path_(makeTempDirectory(tag)) {}

TemporaryDirectory::~TemporaryDirectory() {
  std::error_code ignored;  // a destructor must not throw; a leftover temp directory is harmless
  std::filesystem::remove_all(path_, ignored);
}

std::size_t TemporaryDirectory::entryCount() const {
  return static_cast<std::size_t>(
      std::distance(std::filesystem::directory_iterator(path_), std::filesystem::directory_iterator()));
}

}  // namespace vrf::test
