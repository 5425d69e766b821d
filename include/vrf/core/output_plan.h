#pragma once
/// \file Every output of a run, checked before anything is written and committed together: a
/// failure anywhere leaves every previous output as it was. A run registers its inputs and all
/// its output paths first; the plan refuses an output that is not a regular file, that resolves
/// to an input (same path after resolving links, or the same device and inode: a hard link), or
/// that another output of the run also names. Outputs are then written into AtomicOutputFile
/// temporaries, and commit() renames them only when every one of them is complete.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/core/atomic_file.h"

namespace vrf {

class OutputPlan {
 public:
  OutputPlan() = default;
  OutputPlan(const OutputPlan&) = delete;
  OutputPlan& operator=(const OutputPlan&) = delete;
  ~OutputPlan();

  /// An input of the run (mesh, .pvtu piece, scene, timestep); missing files are recorded by path.
  void addInput(const std::filesystem::path& path);

  /// Checks `path` against the rules above and returns its index; throws InputError
  /// "<path>: <role>: <what>" naming the rule. Does not create anything.
  std::size_t addOutput(const std::filesystem::path& path, std::string_view role);

  /// Creates the parent directories and the temporary of output `index`; the returned file stays
  /// valid until the plan dies.
  AtomicOutputFile& open(std::size_t index);

  /// Every opened, uncommitted output: finish (flush, fsync, close) all, check each target
  /// again, then rename them in order. Outputs never opened are left alone, so a frame sequence
  /// commits frame by frame. The renames run under an exclusive flock() of each target's
  /// directory, so two runs committing into one directory never interleave their sets.
  void commit();

  /// Drops the temporaries of opened, uncommitted outputs (the destructor does this too).
  void discard();

  std::size_t outputCount() const { return outputs_.size(); }
  const std::filesystem::path& outputPath(std::size_t index) const { return outputs_.at(index).path; }

 private:
  struct FileIdentity {
    std::filesystem::path resolved;  ///< weakly_canonical: symbolic links and ".." resolved.
    bool exists = false;
    std::uint64_t device = 0, inode = 0;
  };
  struct Output {
    std::filesystem::path path;
    std::string role;
    FileIdentity identity;
    std::unique_ptr<AtomicOutputFile> file;
  };
  static FileIdentity identify(const std::filesystem::path& path);

  std::vector<std::pair<std::filesystem::path, FileIdentity>> inputs_;
  std::vector<Output> outputs_;
};

}  // namespace vrf
