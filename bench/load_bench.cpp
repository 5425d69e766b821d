// Times loading one mesh file the way `vrf render` does (read, parse, build, validate), N times,
// and prints each run, the minimum and the median. Not a Google Benchmark: one run of a large
// file takes seconds and its first run is the cold-cache one, which the summary must not hide.
//   build/release/bench/load_bench FILE [--threads T] [--runs N] [--unvalidated]
// The process's peak RSS is printed at the end (getrusage), so `load_bench FILE --runs 1`
// measures the memory one load needs; `/usr/bin/time -v` gives the same figure.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/core/parallel.h"
#include "vrf/io/mesh_reader.h"

namespace {

struct Options {
  std::string file;
  int threads = 0;
  int runs = 3;
  bool validate = true;
};

[[noreturn]] void usage() {
  std::fprintf(stderr, "usage: load_bench FILE [--threads T] [--runs N] [--unvalidated]\n");
  std::exit(1);
}

Options parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--threads" && i + 1 < argc) {
      options.threads = std::atoi(argv[++i]);
    } else if (arg == "--runs" && i + 1 < argc) {
      options.runs = std::max(1, std::atoi(argv[++i]));
    } else if (arg == "--unvalidated") {
      options.validate = false;
    } else if (options.file.empty() && !arg.starts_with("--")) {
      options.file = arg;
    } else {
      usage();
    }
  }
  if (options.file.empty()) usage();
  return options;
}

}  // namespace

int main(int argc, char** argv) {
  const Options options = parse(argc, argv);
  const vrf::ThreadLimit limit(options.threads);
  std::vector<double> seconds;
  try {
    for (int run = 0; run < options.runs; ++run) {
      const auto start = std::chrono::steady_clock::now();
      std::size_t cells = 0;
      if (options.validate) {
        cells = vrf::io::readMesh(options.file, {vrf::mesh::ValidationPolicy::Warn}).mesh.cellCount();
      } else {
        cells = vrf::io::readMeshUnvalidated(options.file).cellCount();
      }
      const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      seconds.push_back(elapsed);
      std::printf("run %d: %.3f s (%zu cells)\n", run, elapsed, cells);
    }
  } catch (const vrf::InputError& error) {
    std::fprintf(stderr, "load_bench: error: %s\n", error.what());
    return 1;
  }
  std::vector<double> sorted = seconds;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted.size() % 2 == 1 ? sorted[sorted.size() / 2]
                                               : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  std::printf("%s: threads %d, runs %zu, min %.3f s, median %.3f s, peak RSS %.1f MiB\n", options.file.c_str(),
              vrf::activeThreadCount(), seconds.size(), sorted.front(), median,
              static_cast<double>(usage.ru_maxrss) / 1024.0);
  return 0;
}
