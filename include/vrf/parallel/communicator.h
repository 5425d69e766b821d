#pragma once
/// \file The small message-passing interface that decomposition and compositing are written
/// against (docs/architecture.md, invariant blocks are decoupled from ranks; the communicator is
/// testable in process (I5)): an MPI backend (mpi_communicator.h) and an in-process backend
/// (local_communicator.h) implement it, so binary swap for any number of blocks is tested
/// in one process and MPI runs only confirm. Every rank calls the collectives in the same order.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "vrf/core/error.h"

namespace vrf::parallel {

/// The reductions allreduce() offers.
enum class ReduceOp { Sum, Min, Max };

/// Thrown on the other ranks of an in-process group when one rank calls abort() or fails, so that
/// no rank waits forever on a message that will never come.
class CommunicatorAborted : public InternalError {
 public:
  using InternalError::InternalError;
};

/// A group of ranks that exchange tagged byte messages. Messages between one (source, destination,
/// tag) triple arrive in the order they were sent. send() may return before the message is
/// received, but a backend may also block until it is (MPI rendezvous), so two ranks that send to
/// each other use exchange(). Tags are 0 <= tag < kMaxTag.
class Communicator {
 public:
  /// Tags must be below this (MPI guarantees at least 32767).
  static constexpr int kMaxTag = 32767;

  virtual ~Communicator() = default;
  Communicator() = default;
  Communicator(const Communicator&) = delete;
  Communicator& operator=(const Communicator&) = delete;

  /// This rank's index, 0 <= rank() < size().
  virtual int rank() const = 0;
  /// The number of ranks in the group.
  virtual int size() const = 0;

  /// Sends `data` to rank `destination` (not this rank) with `tag`.
  void send(int destination, int tag, std::span<const std::byte> data);
  /// Receives the next message from `source` with `tag`, whatever its length.
  std::vector<std::byte> receive(int source, int tag);
  /// Sends `data` to `partner` and receives `partner`'s message with the same tag, without the
  /// deadlock two blocking sends could cause.
  std::vector<std::byte> exchange(int partner, int tag, std::span<const std::byte> data);

  /// Sends `data` to `destination` and receives the message `source` sends with the same tag,
  /// deadlock-free when every rank of a ring does the same (the step of an all-to-all).
  std::vector<std::byte> shift(int destination, int source, int tag, std::span<const std::byte> data);

  /// Every rank's `data`, indexed by rank, on every rank. Collective; uses tag `tag`.
  std::vector<std::vector<std::byte>> allgather(std::span<const std::byte> data, int tag);

  /// Personalised all-to-all: outgoing[r] goes to rank r (outgoing has size() entries; this
  /// rank's own entry is moved through unchanged); returns what each rank sent here, indexed by
  /// source. Collective; P - 1 shift rounds with tag `tag`.
  std::vector<std::vector<std::byte>> alltoall(std::vector<std::vector<std::byte>> outgoing, int tag);

  /// Sends floats (as their bytes).
  void sendFloats(int destination, int tag, std::span<const float> data);
  /// Receives exactly out.size() floats into `out`; InternalError when the message length differs.
  void receiveFloats(int source, int tag, std::span<float> out);
  /// exchange() for floats: sends `data`, receives exactly out.size() floats into `out`.
  void exchangeFloats(int partner, int tag, std::span<const float> data, std::span<float> out);

  /// Returns when every rank has called barrier().
  virtual void barrier() = 0;
  /// Element-wise reduction of `values` over all ranks, result on every rank (same length on all).
  virtual void allreduce(std::span<double> values, ReduceOp op) = 0;
  /// Element-wise reduction of `values` over all ranks, result on every rank (same length on all).
  virtual void allreduce(std::span<std::uint64_t> values, ReduceOp op) = 0;
  /// Scalar allreduce() of a double.
  double allreduce(double value, ReduceOp op);
  /// Scalar allreduce() of an unsigned count.
  std::uint64_t allreduce(std::uint64_t value, ReduceOp op);

  /// Ends every rank of the group promptly with `message` reported once (by this rank). MPI: prints
  /// the message and calls MPI_Abort. In-process: wakes every waiting rank with
  /// CommunicatorAborted and throws CommunicatorAborted(message) here.
  [[noreturn]] virtual void abort(std::string_view message, int exitCode = 2) = 0;

  /// Payload bytes this rank has sent since construction or resetCounters().
  std::uint64_t bytesSent() const { return bytesSent_; }
  /// Messages this rank has sent since construction or resetCounters().
  std::uint64_t messagesSent() const { return messagesSent_; }
  /// Sets bytesSent() and messagesSent() to zero.
  void resetCounters() {
    bytesSent_ = 0;
    messagesSent_ = 0;
  }

 protected:
  /// Backend send; arguments are already checked.
  virtual void sendBytes(int destination, int tag, std::span<const std::byte> data) = 0;
  /// Backend receive; arguments are already checked.
  virtual std::vector<std::byte> receiveBytes(int source, int tag) = 0;
  /// Backend shift: sends `data` to `destination` and receives the next message from `source`
  /// (both may be the same partner). The default sends then receives, right for buffered
  /// backends only.
  virtual std::vector<std::byte> shiftBytes(int destination, int source, int tag,
                                            std::span<const std::byte> data);

 private:
  void checkPeer(int peer, int tag, const char* what) const;
  void count(std::size_t bytes) {
    bytesSent_ += bytes;
    ++messagesSent_;
  }

  std::uint64_t bytesSent_ = 0;
  std::uint64_t messagesSent_ = 0;
};

}  // namespace vrf::parallel
