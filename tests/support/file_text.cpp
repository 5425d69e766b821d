#include "support/file_text.h"

#include <fstream>
#include <sstream>

namespace vrf::test {

std::string readFileText(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace vrf::test
