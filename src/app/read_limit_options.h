#pragma once
// The reader limits every command that loads a mesh offers: --max-memory SIZE and
// --allow-outside-pieces. They set the process-wide io::ReadLimits while the command line is
// parsed, so every read of the command (pieces and timesteps included) is bounded by them.

namespace CLI {
class App;
}

namespace vrf::app {

void addReadLimitOptions(CLI::App& command);

}  // namespace vrf::app
