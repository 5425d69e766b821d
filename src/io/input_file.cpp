#include "vrf/io/input_file.h"

#include "vrf/core/atomic_file.h"

namespace vrf::io {

void requireRegularFile(const std::filesystem::path& path) { vrf::requireRegularInputFile(path); }

std::string readInputFile(const std::filesystem::path& path) { return readWholeFile(path); }

}  // namespace vrf::io
