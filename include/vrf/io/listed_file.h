#pragma once
/// \file Files named inside another file (the pieces of a .pvtu, the DataSets of a .pvd, the
/// entries of a .series, the blocks of a .vtm): where one lies, and whether it leaves the folder
/// of the file that names it. One rule for every such list, so that `--allow-outside-pieces`
/// means the same everywhere.

#include <filesystem>
#include <string_view>

namespace vrf::io {

struct ListedFile {
  /// The name resolved against the listing file's folder (kept as given when absolute), lexically
  /// normal.
  std::filesystem::path path;
  /// The name is absolute or climbs out of the listing file's folder with "..": followed only
  /// under `--allow-outside-pieces` (ReadLimits::allowOutsidePieces).
  bool outside = false;
};

/// Resolves `name`, as written in the file at `listing`.
ListedFile resolveListedFile(const std::filesystem::path& listing, std::string_view name);

}  // namespace vrf::io
