#include "vrf/io/piece_paths.h"

#include <utility>

#include "vrf/core/error.h"
#include "vrf/io/listed_file.h"

namespace vrf::io {

PiecePathList::PiecePathList(std::filesystem::path parallelFile, bool allowOutsidePieces)
    : parallelFile_(std::move(parallelFile)), allowOutsidePieces_(allowOutsidePieces) {}

const std::filesystem::path& PiecePathList::add(std::string_view name, const std::string& place) {
  const std::string source = parallelFile_.string();
  if (name.empty()) throwInputError(source, place, "missing Source");
  const auto [resolved, outside] = resolveListedFile(parallelFile_, name);
  if (outside && !allowOutsidePieces_)
    throwInputError(source, place,
                    "Source \"" + std::string(name) + "\" leaves the folder of the " +
                        parallelFile_.extension().string() +
                        "; pieces must lie in it or below it (--allow-outside-pieces follows such paths)");
  const auto [earlier, inserted] = seen_.emplace(resolved.string(), paths_.size());
  if (!inserted)
    throwInputError(source, place,
                    "Source \"" + std::string(name) + "\" names the same file as piece " +
                        std::to_string(earlier->second) + "; every piece must be listed once");
  paths_.push_back(resolved);
  return paths_.back();
}

}  // namespace vrf::io
