#pragma once
/// \file The piece files a parallel VTK file (".pvtu", ".pvts", ".pvtr", ".pvti") names, checked
/// as they are listed: a piece path comes from the file and is hostile until shown otherwise.

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace vrf::io {

/// Collects the Source paths of a parallel file's pieces, resolved against its folder.
class PiecePathList {
 public:
  /// `parallelFile` is the .pvtu (or .pvts, ...) whose pieces are listed; `allowOutsidePieces`
  /// is ReadLimits::allowOutsidePieces (--allow-outside-pieces).
  PiecePathList(std::filesystem::path parallelFile, bool allowOutsidePieces);

  /// Adds the piece named `name` (a Source attribute) and returns its resolved path. InputError
  /// "<parallel file>: <place>: ..." for an empty name, unless allowed a path that is absolute or
  /// climbs out of the parallel file's folder with "..", and a file named twice (after lexical
  /// normalisation: a file listing one piece 100,000 times would read it for minutes).
  const std::filesystem::path& add(std::string_view name, const std::string& place);

  const std::vector<std::filesystem::path>& paths() const { return paths_; }

 private:
  std::filesystem::path parallelFile_;
  bool allowOutsidePieces_;
  std::vector<std::filesystem::path> paths_;
  std::unordered_map<std::string, std::size_t> seen_;  ///< Normal path -> piece index.
};

}  // namespace vrf::io
