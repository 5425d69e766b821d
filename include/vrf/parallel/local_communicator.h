#pragma once
/// \file The in-process backend: a LocalGroup of B ranks that run as B std::threads and exchange
/// messages through mailboxes in memory. Results do not depend on thread timing, because every
/// receive names its source and tag, and reductions combine contributions in rank order.

#include <functional>
#include <memory>

#include "vrf/parallel/communicator.h"

namespace vrf::parallel {

namespace detail {
struct LocalGroupState;
}

/// One rank of a LocalGroup. Sends are buffered (they never block).
class LocalCommunicator final : public Communicator {
 public:
  /// Rank `rank` of the group whose shared state is `state`.
  LocalCommunicator(std::shared_ptr<detail::LocalGroupState> state, int rank);
  ~LocalCommunicator() override;

  int rank() const override { return rank_; }
  int size() const override;
  void barrier() override;
  void allreduce(std::span<double> values, ReduceOp op) override;
  void allreduce(std::span<std::uint64_t> values, ReduceOp op) override;
  /// Wakes every rank of the group with CommunicatorAborted and throws it here.
  [[noreturn]] void abort(std::string_view message, int exitCode = 2) override;

 protected:
  void sendBytes(int destination, int tag, std::span<const std::byte> data) override;
  std::vector<std::byte> receiveBytes(int source, int tag) override;

 private:
  std::shared_ptr<detail::LocalGroupState> state_;
  int rank_;
};

/// A group of `size` in-process ranks.
class LocalGroup {
 public:
  /// A group of `size` >= 1 ranks (InternalError otherwise).
  explicit LocalGroup(int size);

  /// The number of ranks.
  int size() const { return size_; }

  /// Runs body(communicator) for every rank on its own thread and waits for all of them. When a
  /// rank throws, the others are woken with CommunicatorAborted, and after all threads have ended
  /// the first failure (the throwing rank's own exception, or the abort() message) is rethrown.
  void run(const std::function<void(Communicator&)>& body);

  /// Shorthand for LocalGroup(size).run(body).
  static void run(int size, const std::function<void(Communicator&)>& body);

 private:
  int size_;
};

}  // namespace vrf::parallel
