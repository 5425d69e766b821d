#pragma once
/// \file The EnSight Gold case file (`.case`): which geometry and variable files a case holds,
/// on which time set, and the file of each time step. Sections FORMAT (`type: ensight gold`),
/// GEOMETRY (`model: [ts] filename`), VARIABLE (`scalar|vector per node|element: [ts]
/// description filename`) and TIME (`time set`, `number of steps`, `filename start number` and
/// `filename increment` or `filename numbers`, `time values`, lists continuing over lines).
/// File names with a run of `*` take the step's file number, zero-padded to the run's width.
/// Names are hostile input: they must stay in the case's folder (as `.pvtu` pieces do, unless
/// `--allow-outside-pieces`).

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/io/read_limits.h"

namespace vrf::io {

/// The variable kinds vrf reads; a case's other kinds (tensors, complex, constants, measured)
/// are skipped with a note.
enum class EnsightVariableKind { ScalarPerNode, VectorPerNode, ScalarPerElement, VectorPerElement };

struct EnsightVariable {
  EnsightVariableKind kind = EnsightVariableKind::ScalarPerNode;
  std::string name;      ///< The description, used as the array's name.
  std::string fileName;  ///< As written, wildcards included.
  int timeSet = 0;       ///< 0: the same file at every step.
  int line = 0;          ///< Line of the .case, for messages.
};

struct EnsightTimeSet {
  int number = 0;
  std::uint64_t steps = 0;
  /// File numbers: `start + k * increment` unless `numbers` lists them.
  std::int64_t start = 0;
  std::int64_t increment = 1;
  std::vector<std::int64_t> numbers;
  std::vector<double> times;
  int line = 0;

  std::int64_t fileNumber(std::uint64_t step) const;
};

struct EnsightCase {
  std::filesystem::path path;  ///< The .case file; names resolve against its folder.
  std::string geometryFile;
  int geometryTimeSet = 0;
  int geometryLine = 0;
  std::vector<EnsightVariable> variables;
  std::vector<EnsightTimeSet> timeSets;
  std::vector<std::string> notes;  ///< Entries skipped, one line each ("<case>: line N: ...").
  bool allowOutside = false;

  /// Number of time steps: 1 for a case without transient files, else that of the one timeline
  /// every transient file follows.
  std::uint64_t stepCount() const;
  /// Time of each step (one 0 for a static case).
  std::vector<double> stepTimes() const;
  /// The geometry file of `step`, resolved and checked (InputError for a name outside the
  /// folder, unless allowed, or for a step past stepCount()).
  std::filesystem::path geometryPath(std::uint64_t step) const;
  std::filesystem::path variablePath(const EnsightVariable& variable, std::uint64_t step) const;
  /// Every file of every step, each once, in order (the run's inputs, never overwritten).
  std::vector<std::filesystem::path> allFiles() const;

  const EnsightTimeSet* findTimeSet(int number) const;
};

/// Parses the text of a .case file at `path`. InputError "<case>: line N: <what>" for a type other
/// than `ensight gold`, an unknown section or entry, a missing model, file sets (`FILE`), a time
/// set used but not defined or defined twice, a list whose length is not `number of steps`, two
/// timelines that differ, wildcards without a time set, and names that leave the case's folder.
EnsightCase parseEnsightCase(std::string_view text, const std::filesystem::path& path,
                             bool allowOutsidePieces = defaultReadLimits().allowOutsidePieces);

/// Reads and parses the .case at `path` (a regular file).
EnsightCase readEnsightCase(const std::filesystem::path& path,
                            bool allowOutsidePieces = defaultReadLimits().allowOutsidePieces);

/// The time of each step of the case at `path`, in step order: what a frame sequence over the
/// case renders (step k is read by readEnsight(path, k)).
std::vector<double> listEnsightSteps(const std::filesystem::path& path);

/// `pattern` with its run of '*' replaced by `number`, zero-padded to the run's length (a longer
/// number is written whole). InputError naming `source` and `place` for two separate runs.
std::string substituteEnsightWildcards(std::string_view pattern, std::int64_t number, std::string_view source,
                                       std::string_view place);

}  // namespace vrf::io
