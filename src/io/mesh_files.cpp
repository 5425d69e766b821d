#include "vrf/io/mesh_files.h"

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/io/vtm_reader.h"

namespace vrf::io {

std::vector<std::filesystem::path> meshFiles(const std::filesystem::path& path) {
  std::vector<std::filesystem::path> files{path};
  std::error_code error;
  const bool multiBlock = lowerExtension(path) == ".vtm";
  if ((!isPartitionedMeshPath(path) && !multiBlock) || !std::filesystem::is_regular_file(path, error)) return files;
  try {
    if (multiBlock) {
      for (const MultiBlockLeaf& leaf : parseVtmBlockList(readWholeFile(path), path)) files.push_back(leaf.file);
      return files;
    }
    const std::vector<std::filesystem::path> pieces = parsePvtuPieceList(readWholeFile(path), path);
    files.insert(files.end(), pieces.begin(), pieces.end());
  } catch (const InputError&) {
    // Reported by the reader, with its context, when the mesh is loaded.
  }
  return files;
}

}  // namespace vrf::io
