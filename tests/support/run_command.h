#pragma once
// Runs the vrf executable (or any program) as a child process and captures its output, for
// tests of the command line: exit codes, one-line errors, JSON output.
#include <string>
#include <vector>

#include "support/temp_directory.h"  // makeTempDirectory, used with runVrf by the CLI tests

namespace vrf::test {

struct CommandResult {
  int exitCode = -1;  ///< Exit status, or 128 + signal number if the child was killed.
  std::string out;
  std::string err;
};

/// Runs `program` with `arguments` (no shell), waits, returns status and captured streams.
CommandResult runCommand(const std::string& program, const std::vector<std::string>& arguments);

/// Runs the vrf executable built with the tests.
CommandResult runVrf(const std::vector<std::string>& arguments);

/// Runs `mpiexec -np ranks vrf arguments...`. Root on this machine, 2 cores: allows root,
/// oversubscribes and switches binding off (docs/distributed.md, Open MPI settings and process
/// binding) through the Open MPI environment variables, which it sets in this process.
CommandResult runMpi(int ranks, const std::vector<std::string>& arguments);

/// Whether `text` is exactly one line ending in a newline (the one-line error rule).
inline bool isOneLine(const std::string& text) {
  return !text.empty() && text.back() == '\n' && text.find('\n') == text.size() - 1;
}

}  // namespace vrf::test
