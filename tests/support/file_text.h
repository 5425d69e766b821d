#pragma once
/// \file The whole content of a file as a string, for tests that read fixtures and outputs.

#include <filesystem>
#include <string>

namespace vrf::test {

/// The bytes of `path` (empty if it cannot be opened: the caller's assertion says what was expected).
std::string readFileText(const std::filesystem::path& path);

}  // namespace vrf::test
