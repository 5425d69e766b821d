#include "vrf/io/mesh_reader.h"

#include <algorithm>
#include <cctype>

#include "vrf/core/error.h"
#include "vrf/io/input_file.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/io/vtk_legacy_reader.h"
#include "vrf/io/vtu_reader.h"

namespace vrf::io {
namespace {

std::string lowerExtension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

bool isPartitionedMeshPath(const std::filesystem::path& path) { return lowerExtension(path) == ".pvtu"; }

mesh::HexMesh readMeshUnvalidated(const std::filesystem::path& path, std::string* format, const ReadLimits& limits) {
  const std::string ext = lowerExtension(path);
  if (ext == ".pvtu") {
    if (format) *format = "pvtu";
    return readPvtu(path, limits);
  }
  if (ext != ".vtk" && ext != ".vtu")
    throwInputError(path.string(), "", "unknown mesh format '" + ext + "' (expected .vtk, .vtu or .pvtu)");
  const std::string bytes = readInputFile(path);
  if (ext == ".vtu") {
    if (format) *format = "vtu";
    return parseVtu(bytes, path.string(), limits.memoryBudgetBytes);
  }
  bool binary = false;
  mesh::HexMesh mesh = parseVtkLegacy(bytes, path.string(), &binary, limits.memoryBudgetBytes);
  if (format) *format = binary ? "vtk-legacy-binary" : "vtk-legacy-ascii";
  return mesh;
}

LoadedMesh readMesh(const std::filesystem::path& path, const ReadOptions& options) {
  LoadedMesh loaded;
  loaded.mesh = readMeshUnvalidated(path, &loaded.format, options.limits);
  loaded.validation = mesh::validateMesh(loaded.mesh);
  loaded.warnings = mesh::enforceValidation(loaded.validation, options.validation, path.string());
  return loaded;
}

}  // namespace vrf::io
