#pragma once
// Subcommands of the `vrf` executable. Each lives in src/app/cmd_<name>.cpp and registers itself
// on the top-level CLI11 app; its callback throws vrf::InputError for bad input or usage.

namespace CLI {
class App;
}

namespace vrf::app {

void registerInfoCommand(CLI::App& app);
void registerGenerateCommand(CLI::App& app);
void registerDeriveCommand(CLI::App& app);
void registerRenderCommand(CLI::App& app);
void registerCompareCommand(CLI::App& app);
void registerCameraCommand(CLI::App& app);
void registerPartitionCommand(CLI::App& app);
void registerPrepareCommand(CLI::App& app);

}  // namespace vrf::app
