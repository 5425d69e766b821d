#include "vrf/io/input_file.h"

#include <system_error>

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"

namespace vrf::io {
namespace {

const char* kindOf(std::filesystem::file_type type) {
  switch (type) {
    case std::filesystem::file_type::directory:
      return "a directory";
    case std::filesystem::file_type::fifo:
      return "a FIFO";
    case std::filesystem::file_type::character:
      return "a character device";
    case std::filesystem::file_type::block:
      return "a block device";
    case std::filesystem::file_type::socket:
      return "a socket";
    default:
      return "not a plain file";
  }
}

}  // namespace

void requireRegularFile(const std::filesystem::path& path) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (error || status.type() == std::filesystem::file_type::not_found)
    throwInputError(path.string(), "", "cannot open: " + (error ? error : std::make_error_code(std::errc::no_such_file_or_directory)).message());
  if (status.type() != std::filesystem::file_type::regular)
    throwInputError(path.string(), "", std::string("not a regular file (") + kindOf(status.type()) +
                                           "); inputs must be regular files");
}

std::string readInputFile(const std::filesystem::path& path) {
  requireRegularFile(path);
  return readWholeFile(path);
}

}  // namespace vrf::io
