#include "vrf/io/listed_file.h"

namespace vrf::io {

ListedFile resolveListedFile(const std::filesystem::path& listing, std::string_view name) {
  const std::filesystem::path given = std::filesystem::path(name).lexically_normal();
  // A relative path whose normal form starts with ".." climbs out of the listing file's folder.
  const bool outside = given.is_absolute() || given.has_root_name() || (!given.empty() && *given.begin() == "..");
  const std::filesystem::path resolved = (given.is_absolute() ? given : listing.parent_path() / given).lexically_normal();
  return {resolved, outside};
}

}  // namespace vrf::io
