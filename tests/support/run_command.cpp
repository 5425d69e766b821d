#include "support/run_command.h"

#include "support/file_text.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace vrf::test {
namespace {

}  // namespace

CommandResult runCommand(const std::string& program, const std::vector<std::string>& arguments) {
  const std::string dir = makeTempDirectory("cmd");
  const std::string outPath = dir + "/out", errPath = dir + "/err";
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int out = ::open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int err = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int in = ::open("/dev/null", O_RDONLY);
    if (out < 0 || err < 0 || in < 0) ::_exit(127);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const std::string& a : arguments) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  CommandResult result;
  result.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = readFileText(outPath);
  result.err = readFileText(errPath);
  std::filesystem::remove_all(dir);
  return result;
}

CommandResult runVrf(const std::vector<std::string>& arguments) {
  return runCommand(VRF_EXECUTABLE_PATH, arguments);
}

CommandResult runMpi(int ranks, const std::vector<std::string>& arguments) {
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  ::setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 1);
  ::setenv("OMPI_MCA_hwloc_base_binding_policy", "none", 1);
  std::vector<std::string> command{"-np", std::to_string(ranks), VRF_EXECUTABLE_PATH};
  command.insert(command.end(), arguments.begin(), arguments.end());
  return runCommand(VRF_MPIEXEC_PATH, command);
}

}  // namespace vrf::test
