// Binary swap over MpiCommunicator, checked on rank 0 against the serial front-to-back composite.
// Every rank's image comes from (seed, rank), so rank 0 can regenerate all of them. Not a gtest
// (the tests/ glob skips it); CMake runs it under mpirun for several rank counts.
//
//   mpi_binary_swap [--width W] [--height H] [--seed S] [--fail-rank R] [--chunk BYTES]
//
// --fail-rank R makes rank R throw before compositing: every rank must then end non-zero promptly
// with the message printed once (MpiCommunicator::abort through runWithMpi).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "vrf/core/error.h"
#include "vrf/parallel/binary_swap.h"
#include "vrf/parallel/mpi_communicator.h"

namespace {

using vrf::parallel::Communicator;
using vrf::parallel::RgbaImage;

struct Options {
  int width = 61;
  int height = 37;
  std::uint32_t seed = 1;
  int failRank = -1;
  int chunk = 0;  ///< > 0: MPI message chunk size in bytes (exercises chunked messages)
};

Options parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string_view flag = argv[i];
    if (i + 1 >= argc) throw vrf::InputError("mpi_binary_swap: " + std::string(flag) + " needs a value");
    const int value = std::atoi(argv[++i]);
    if (flag == "--width") options.width = value;
    else if (flag == "--height") options.height = value;
    else if (flag == "--seed") options.seed = static_cast<std::uint32_t>(value);
    else if (flag == "--fail-rank") options.failRank = value;
    else if (flag == "--chunk") options.chunk = value;
    else throw vrf::InputError("mpi_binary_swap: unknown option " + std::string(flag));
  }
  if (options.width < 1 || options.height < 1) throw vrf::InputError("mpi_binary_swap: bad size");
  return options;
}

/// Rank `rank`'s layer: a random rectangle of premultiplied colour on transparent black.
RgbaImage layer(const Options& options, int rank) {
  std::mt19937 engine(options.seed * 7919u + static_cast<std::uint32_t>(rank));
  auto random = [&] { return static_cast<unsigned>(engine()); };
  auto unit = [&] { return static_cast<float>(random() >> 8) * (1.0f / 16777216.0f); };
  RgbaImage image = RgbaImage::transparent(options.width, options.height);
  const auto width = static_cast<unsigned>(options.width);
  const auto height = static_cast<unsigned>(options.height);
  const unsigned x0 = random() % width;
  const unsigned y0 = random() % height;
  const unsigned x1 = x0 + 1 + random() % (width - x0);
  const unsigned y1 = y0 + 1 + random() % (height - y0);
  for (unsigned y = y0; y < y1; ++y)
    for (unsigned x = x0; x < x1; ++x) {
      float* pixel = &image.rgba[(std::size_t{y} * width + x) * 4];
      const float alpha = unit();
      for (int c = 0; c < 3; ++c) pixel[c] = alpha * unit();
      pixel[3] = alpha;
    }
  return image;
}

/// The visibility order (rank at each position), the same on every rank.
std::vector<int> visibilityOrder(const Options& options, int ranks) {
  std::vector<int> order(static_cast<std::size_t>(ranks));
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), std::mt19937(options.seed));
  return order;
}

int run(Communicator& communicator, const Options& options) {
  const RgbaImage local = layer(options, communicator.rank());
  if (communicator.rank() == options.failRank)
    throw vrf::InternalError("injected failure on rank " + std::to_string(options.failRank));
  const std::vector<int> order = visibilityOrder(options, communicator.size());
  const vrf::parallel::BinarySwapResult result = vrf::parallel::binarySwap(communicator, local, order);

  const std::uint64_t maxBytes =
      communicator.allreduce(result.stats.foldBytesSent + result.stats.swapBytesSent +
                                 result.stats.gatherBytesSent,
                             vrf::parallel::ReduceOp::Max);
  double difference = 0.0;
  if (communicator.rank() == 0) {
    std::vector<RgbaImage> layers;
    for (int rank : order) layers.push_back(layer(options, rank));
    const RgbaImage reference = vrf::parallel::compositeFrontToBack(layers);
    difference = reference.rgba.size() == result.image.rgba.size()
                     ? 0.0
                     : std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < std::min(reference.rgba.size(), result.image.rgba.size()); ++i)
      difference = std::max(difference, std::abs(static_cast<double>(reference.rgba[i]) -
                                                 static_cast<double>(result.image.rgba[i])));
  }
  // Every rank returns the same verdict, so mpirun's exit code does not depend on who ends first.
  difference = communicator.allreduce(difference, vrf::parallel::ReduceOp::Max);
  const bool ok = difference <= 1e-6;
  if (communicator.rank() == 0)
    std::printf("mpi_binary_swap: %d ranks, %dx%d, max |diff| = %.3g, max bytes sent per rank = %llu: %s\n",
                communicator.size(), options.width, options.height, difference,
                static_cast<unsigned long long>(maxBytes), ok ? "OK" : "MISMATCH");
  return ok ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  return vrf::parallel::runWithMpi(argc, argv, [&](Communicator& communicator) {
    const Options options = parse(argc, argv);
    if (options.chunk > 0)
      dynamic_cast<vrf::parallel::MpiCommunicator&>(communicator).setMaxMessageBytes(static_cast<std::size_t>(options.chunk));
    return run(communicator, options);
  });
}
