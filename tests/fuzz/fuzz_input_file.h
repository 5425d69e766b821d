#pragma once
// For readers whose library opens files by name (Exodus II over netCDF, CGNS over HDF5): each
// fuzz input is written to one temporary file per fuzzing process, removed when it exits.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace vrf::fuzz {

namespace detail {
inline std::filesystem::path& inputFilePath() {
  static std::filesystem::path path;
  return path;
}
inline void removeInputFile() {
  std::error_code ignored;
  std::filesystem::remove(inputFilePath(), ignored);
}
}  // namespace detail

/// Writes `data` to this process's input file (named after `stem` and ending in `extension`,
/// which the readers dispatch on) and returns its path.
inline const std::filesystem::path& writeInputFile(const std::uint8_t* data, std::size_t size, const std::string& stem,
                                                   const std::string& extension) {
  std::filesystem::path& path = detail::inputFilePath();
  if (path.empty()) {
    path = std::filesystem::temp_directory_path() / (stem + "_" + std::to_string(::getpid()) + extension);
    std::atexit(detail::removeInputFile);
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

}  // namespace vrf::fuzz
