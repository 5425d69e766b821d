#pragma once
/// \file The files a mesh path stands for: itself, and for a ".pvtu" (".pvts", ".pvtr", ".pvti")
/// the pieces it lists. A run
/// registers them all as inputs so that no output of the run can overwrite one (output_plan.h).

#include <filesystem>
#include <vector>

namespace vrf::io {

/// `path`, then the pieces of a readable .pvtu or the block files of a .vtm (resolved against its
/// directory). A .pvtu or .vtm that
/// cannot be read or parsed yields only itself: the reader reports the problem when it loads.
std::vector<std::filesystem::path> meshFiles(const std::filesystem::path& path);

}  // namespace vrf::io
