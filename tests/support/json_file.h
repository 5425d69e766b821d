#pragma once
/// \file A JSON file a test reads back (a `--timings` report, `vrf info --json` output).

#include <filesystem>
#include <nlohmann/json.hpp>

namespace vrf::test {

/// The parsed content of `path` (nlohmann's parse_error when it is not JSON).
nlohmann::json readJsonFile(const std::filesystem::path& path);

}  // namespace vrf::test
