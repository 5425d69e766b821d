#include "vrf/io/ensight_reader.h"

#include <system_error>

#include "vrf/core/error.h"
#include "vrf/io/input_file.h"

namespace vrf::io {
namespace {

namespace fs = std::filesystem;

/// The bytes of one file of the case; errors name the case and what the file is for.
std::string readCaseMember(const fs::path& file, const std::string& caseSource, const std::string& role,
                           const MemoryEstimate& memory) {
  std::string bytes;
  try {
    requireRegularFile(file);
    std::error_code error;
    const std::uintmax_t size = fs::file_size(file, error);
    // The bytes are held while they are parsed, on top of what the earlier files left.
    if (!error) memory.require(size, role, "reading " + file.filename().string());
    bytes = readInputFile(file);
  } catch (const InputError& e) {
    throwInputError(caseSource, role, "cannot read " + file.string() + " (" + e.what() + ")");
  }
  return bytes;
}

}  // namespace

EnsightMesh readEnsight(const fs::path& path, std::uint64_t step, const ReadLimits& limits) {
  const std::string source = path.string();
  const EnsightCase ensightCase = readEnsightCase(path, limits.allowOutsidePieces);
  MemoryEstimate memory(limits.memoryBudgetBytes, source);
  EnsightMesh result;
  result.notes = ensightCase.notes;
  const fs::path geometryFile = ensightCase.geometryPath(step);
  result.time = ensightCase.stepTimes()[static_cast<std::size_t>(step)];
  EnsightGeometry geometry;
  {
    const std::string bytes = readCaseMember(geometryFile, source, "geometry", memory);
    try {
      geometry = parseEnsightGeometry(bytes, geometryFile.string(), memory);
    } catch (const InputError& e) {
      throwInputError(source, "geometry", e.what());
    }
  }
  result.binary = geometry.binary;
  result.notes.insert(result.notes.end(), geometry.notes.begin(), geometry.notes.end());
  for (const EnsightVariable& variable : ensightCase.variables) {
    const std::string role = "variable '" + variable.name + "'";
    const fs::path file = ensightCase.variablePath(variable, step);
    const std::string bytes = readCaseMember(file, source, role, memory);
    try {
      parseEnsightVariable(bytes, file.string(), variable.kind, variable.name, geometry, memory);
    } catch (const InputError& e) {
      throwInputError(source, role, e.what());
    }
  }
  // Merging copies the pieces into one mesh while they are still held.
  std::uint64_t pieceBytes = 0;
  for (const mesh::HexMesh& piece : geometry.pieces) pieceBytes += piece.memoryBytes();
  if (geometry.pieces.size() > 1) memory.require(pieceBytes, "parts", "merging the parts");
  result.mesh = mergeEnsightPieces(std::move(geometry), source);
  return result;
}

}  // namespace vrf::io
