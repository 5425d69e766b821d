#pragma once
/// \file One header attribute of an EXR file vrf wrote (`vrf/time`, `vrf/preview_exposure`, ...).

#include <filesystem>
#include <string>

namespace vrf::test {

/// The value of attribute `name` in the header of `exr`, or "<none>" when it has none.
std::string exrAttribute(const std::filesystem::path& exr, const std::string& name);

}  // namespace vrf::test
