#pragma once
/// \file Reading a named input (mesh, .pvtu piece, timestep, scene): only regular files. A FIFO,
/// a character device or a directory is refused before it is opened, since opening a FIFO for
/// reading blocks until a writer appears and a device may never end.

#include <filesystem>
#include <string>

namespace vrf::io {

/// InputError "<path>: not a regular file (...)" unless `path` is a regular file (symbolic links
/// followed), or "<path>: cannot open: <reason>" when it does not exist.
void requireRegularFile(const std::filesystem::path& path);

/// requireRegularFile, then the whole file's bytes (vrf::readWholeFile).
std::string readInputFile(const std::filesystem::path& path);

}  // namespace vrf::io
