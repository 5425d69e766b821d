#include "support/json_file.h"

#include "support/file_text.h"

namespace vrf::test {

nlohmann::json readJsonFile(const std::filesystem::path& path) { return nlohmann::json::parse(readFileText(path)); }

}  // namespace vrf::test
