#include "vrf/io/mesh_files.h"

#include "vrf/core/atomic_file.h"
#include "vrf/core/error.h"
#include "vrf/io/ensight_case.h"
#include "vrf/io/mesh_reader.h"
#include "vrf/io/pvtu_reader.h"
#include "vrf/io/vtk_xml_structured_reader.h"
#include "vrf/io/vtm_reader.h"

namespace vrf::io {

std::vector<std::filesystem::path> meshFiles(const std::filesystem::path& path) {
  std::vector<std::filesystem::path> files{path};
  std::error_code error;
  if (lowerExtension(path) == ".case" && std::filesystem::is_regular_file(path, error)) {
    try {
      const std::vector<std::filesystem::path> members = parseEnsightCase(readWholeFile(path), path).allFiles();
      files.insert(files.end(), members.begin(), members.end());
    } catch (const InputError&) {
      // Reported by the reader when the case is loaded.
    }
    return files;
  }
  const bool structured = isParallelXmlStructuredPath(path);
  const bool multiBlock = lowerExtension(path) == ".vtm";
  if ((!isPartitionedMeshPath(path) && !structured && !multiBlock) || !std::filesystem::is_regular_file(path, error))
    return files;
  try {
    if (multiBlock) {
      for (const MultiBlockLeaf& leaf : parseVtmBlockList(readWholeFile(path), path)) files.push_back(leaf.file);
      return files;
    }
    const std::vector<std::filesystem::path> pieces = structured
                                                          ? parseParallelStructuredPieceList(readWholeFile(path), path)
                                                          : parsePvtuPieceList(readWholeFile(path), path);
    files.insert(files.end(), pieces.begin(), pieces.end());
  } catch (const InputError&) {
    // Reported by the reader, with its context, when the mesh is loaded.
  }
  return files;
}

}  // namespace vrf::io
