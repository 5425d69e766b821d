// vrf: virtual rheoscopic fluid renderer. Exit codes: 0 success, 1 bad input or usage,
// 2 internal error.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include "commands.h"
#include "vrf/core/error.h"
#include "vrf/core/signal_cleanup.h"
#include "vrf/core/version_config.h"

namespace {

/// Every failure is reported as one line: "vrf: error: <file>: <place>: <what>" (exit 1) or
/// "vrf: internal error: <what>" (exit 2). A newline inside a library's message would break
/// scripts that read the first line, so it becomes a space.
void printError(const char* kind, const std::string& message, const char* suffix = "") {
  std::string line = message;
  for (char& c : line)
    if (c == '\n' || c == '\r') c = ' ';
  std::fprintf(stderr, "vrf: %s: %s%s\n", kind, line.c_str(), suffix);
}

}  // namespace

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
  vrf::app::registerPrepareCommand(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    printError("error", e.what(), " (see 'vrf --help')");
    return 1;
  } catch (const vrf::InputError& e) {
    printError("error", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    printError("internal error", "out of memory");
    return 2;
  } catch (const std::exception& e) {
    printError("internal error", e.what());
    return 2;
  }
  return 0;
}
