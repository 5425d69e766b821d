#pragma once
/// \file The MPI backend. This header does not include <mpi.h>: only mpi_communicator.cpp does
/// (docs/architecture.md, invariant each third-party library has one home (I6)). MPI errors
/// become vrf::InternalError; a failing rank calls abort(), which prints its message once and MPI_Aborts, so no other rank waits forever.

#include <functional>
#include <memory>

#include "vrf/parallel/communicator.h"

namespace vrf::parallel {

/// RAII MPI_Init_thread / MPI_Finalize. Only the thread that created it calls MPI
/// (MPI_THREAD_FUNNELED): TBB regions run between communication steps, never inside them.
class MpiSession {
 public:
  /// Initialises MPI with at least MPI_THREAD_FUNNELED; InternalError when MPI is already
  /// initialised or grants less.
  MpiSession(int& argc, char**& argv);
  /// Finalises MPI (unless abort() ended the process first).
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  /// The thread level MPI granted (0 single, 1 funneled, 2 serialized, 3 multiple).
  int providedThreadLevel() const { return provided_; }

 private:
  int provided_ = 0;
};

/// A communicator over a duplicate of MPI_COMM_WORLD (so vrf's tags never meet the caller's).
class MpiCommunicator final : public Communicator {
 public:
  /// Duplicates MPI_COMM_WORLD; `session` must outlive the communicator.
  explicit MpiCommunicator(const MpiSession& session);
  ~MpiCommunicator() override;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void barrier() override;
  void allreduce(std::span<double> values, ReduceOp op) override;
  void allreduce(std::span<std::uint64_t> values, ReduceOp op) override;
  /// Messages longer than this travel as several MPI messages (MPI counts are ints): 1 GiB by
  /// default; tests set a small value to exercise the chunking. Every rank must use the same.
  void setMaxMessageBytes(std::size_t bytes);

  /// Prints "vrf: rank R: message" to stderr and calls MPI_Abort(exitCode) on every rank.
  [[noreturn]] void abort(std::string_view message, int exitCode = 2) override;

 protected:
  void sendBytes(int destination, int tag, std::span<const std::byte> data) override;
  std::vector<std::byte> receiveBytes(int source, int tag) override;
  std::vector<std::byte> shiftBytes(int destination, int source, int tag,
                                    std::span<const std::byte> data) override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int rank_ = 0;
  int size_ = 1;
};

/// True when this process was started by an MPI launcher (mpirun/mpiexec of Open MPI, MPICH or
/// a PMIx runtime), read from the launcher's environment, so `vrf render` can go distributed
/// without a flag and without initialising MPI in plain runs.
bool launchedByMpiRun();

/// This process's rank as the launcher's environment gives it (0 when not launched by one):
/// lets errors found before MPI starts be printed by rank 0 only.
int launcherRank();

/// The number of ranks the launcher's environment gives (1 when not launched by one).
int launcherSize();

/// Runs body(communicator) inside an MPI session and returns its exit code. An exception that
/// escapes `body` on any rank aborts all ranks (exit code 1 for InputError, 2 otherwise) through
/// MpiCommunicator::abort(), with the message printed once by the failing rank.
int runWithMpi(int& argc, char**& argv, const std::function<int(Communicator&)>& body);

}  // namespace vrf::parallel
