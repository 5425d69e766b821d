// vrf: virtual rheoscopic fluid renderer. Exit codes: 0 success, 1 bad input or usage,
// 2 internal error.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <new>

#include "commands.h"
#include "vrf/core/error.h"
#include "vrf/core/signal_cleanup.h"
#include "vrf/core/version_config.h"

int main(int argc, char** argv) {
  // SIGINT/SIGTERM remove the temporaries of outputs being written, then exit 128 + signal.
  vrf::installSignalCleanup();
  CLI::App app{"vrf " VRF_VERSION_STRING
               ": virtual rheoscopic fluid rendering of unstructured hexahedral meshes"};
  app.set_version_flag("--version", "vrf " VRF_VERSION_STRING);
  app.require_subcommand(1);
  vrf::app::registerInfoCommand(app);
  vrf::app::registerGenerateCommand(app);
  vrf::app::registerDeriveCommand(app);
  vrf::app::registerRenderCommand(app);
  vrf::app::registerCompareCommand(app);
  vrf::app::registerCameraCommand(app);
  vrf::app::registerPartitionCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "vrf: error: %s (see 'vrf --help')\n", e.what());
    return 1;
  } catch (const vrf::InputError& e) {
    std::fprintf(stderr, "vrf: error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "vrf: internal error: out of memory\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vrf: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
