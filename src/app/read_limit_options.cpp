#include "read_limit_options.h"

#include <CLI/CLI.hpp>

#include <string>

#include "vrf/io/read_limits.h"

namespace vrf::app {

void addReadLimitOptions(CLI::App& command) {
  command.add_option_function<std::string>(
      "--max-memory",
      [](const std::string& text) {
        io::ReadLimits limits = io::defaultReadLimits();
        limits.memoryBudgetBytes = io::parseByteSize(text, "--max-memory");
        io::setDefaultReadLimits(limits);
      },
      "Memory a read may use, e.g. 512M or 8G (default: half the physical memory, " +
          io::describeBytes(io::defaultMemoryBudgetBytes()) + " here); files that would need more fail early");
  command.add_flag_function(
      "--allow-outside-pieces",
      [](std::int64_t) {
        io::ReadLimits limits = io::defaultReadLimits();
        limits.allowOutsidePieces = true;
        io::setDefaultReadLimits(limits);
      },
      "Follow .pvtu pieces that are absolute paths or lie outside the .pvtu's folder");
}

}  // namespace vrf::app
