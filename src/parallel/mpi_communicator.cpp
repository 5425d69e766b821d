#include "vrf/parallel/mpi_communicator.h"

#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace vrf::parallel {
namespace {

/// Turns an MPI return code into InternalError naming the call.
void check(int code, const char* call) {
  if (code == MPI_SUCCESS) return;
  char text[MPI_MAX_ERROR_STRING] = {};
  int length = 0;
  MPI_Error_string(code, text, &length);
  throw InternalError(std::string("MPI: ") + call + " failed: " + std::string(text, static_cast<std::size_t>(length)));
}

int messageLength(std::size_t bytes) {
  if (bytes > static_cast<std::size_t>(INT_MAX))
    throw InternalError("MPI: message of " + std::to_string(bytes) + " bytes exceeds INT_MAX");
  return static_cast<int>(bytes);
}

MPI_Op mpiOp(ReduceOp op) {
  switch (op) {
    case ReduceOp::Sum: return MPI_SUM;
    case ReduceOp::Min: return MPI_MIN;
    case ReduceOp::Max: return MPI_MAX;
  }
  return MPI_SUM;
}

/// An empty span may have a null pointer, which some MPI builds reject even for count 0.
const void* sendPointer(std::span<const std::byte> data) {
  static const std::byte dummy{};
  return data.empty() ? &dummy : data.data();
}

}  // namespace

struct MpiCommunicator::Impl {
  MPI_Comm comm = MPI_COMM_NULL;
  std::size_t maxChunk = std::size_t{1} << 30;  ///< Bytes per MPI message (1 GiB; tests lower it).

  /// `data` cut into MPI messages (see sendBytes).
  std::vector<std::span<const std::byte>> chunks(std::span<const std::byte> data) const;
  /// Receives one whole message, reassembling its chunks.
  std::vector<std::byte> receiveMessage(int source, int tag) const;

  /// Receives the message `status` describes (after a probe).
  std::vector<std::byte> receiveProbed(int source, int tag, MPI_Status& status) const {
    int count = 0;
    check(MPI_Get_count(&status, MPI_BYTE, &count), "MPI_Get_count");
    std::vector<std::byte> message(static_cast<std::size_t>(count));
    std::byte dummy{};
    check(MPI_Recv(message.empty() ? &dummy : message.data(), count, MPI_BYTE, source, tag, comm,
                   MPI_STATUS_IGNORE),
          "MPI_Recv");
    return message;
  }
};

MpiSession::MpiSession(int& argc, char**& argv) {
  int initialized = 0;
  check(MPI_Initialized(&initialized), "MPI_Initialized");
  if (initialized) throw InternalError("MpiSession: MPI is already initialised");
  check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided_), "MPI_Init_thread");
  if (provided_ < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    throw InternalError("MpiSession: MPI grants thread level " + std::to_string(provided_) +
                        ", vrf needs MPI_THREAD_FUNNELED");
  }
  // Errors come back as codes (turned into exceptions) instead of killing the job silently.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
}

MpiSession::~MpiSession() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

MpiCommunicator::MpiCommunicator(const MpiSession& /*session*/) : impl_(std::make_unique<Impl>()) {
  check(MPI_Comm_dup(MPI_COMM_WORLD, &impl_->comm), "MPI_Comm_dup");
  check(MPI_Comm_set_errhandler(impl_->comm, MPI_ERRORS_RETURN), "MPI_Comm_set_errhandler");
  check(MPI_Comm_rank(impl_->comm, &rank_), "MPI_Comm_rank");
  check(MPI_Comm_size(impl_->comm, &size_), "MPI_Comm_size");
}

MpiCommunicator::~MpiCommunicator() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized && impl_->comm != MPI_COMM_NULL) MPI_Comm_free(&impl_->comm);
}

// Messages of any length: MPI counts are ints, so a message is sent as chunks of exactly
// maxChunk bytes followed by one shorter chunk (possibly empty). A message shorter than maxChunk
// is therefore one MPI message, and a receiver that gets a chunk of exactly maxChunk bytes knows
// more follow; MPI keeps the chunks of one (source, destination, tag) stream in order.

std::vector<std::span<const std::byte>> MpiCommunicator::Impl::chunks(std::span<const std::byte> data) const {
  std::vector<std::span<const std::byte>> out;
  std::size_t offset = 0;
  while (data.size() - offset >= maxChunk) {
    out.push_back(data.subspan(offset, maxChunk));
    offset += maxChunk;
  }
  out.push_back(data.subspan(offset));
  return out;
}

std::vector<std::byte> MpiCommunicator::Impl::receiveMessage(int source, int tag) const {
  std::vector<std::byte> message;
  for (;;) {
    MPI_Status status;
    check(MPI_Probe(source, tag, comm, &status), "MPI_Probe");
    std::vector<std::byte> chunk = receiveProbed(source, tag, status);
    const bool more = chunk.size() == maxChunk;
    if (message.empty() && !more) return chunk;
    message.insert(message.end(), chunk.begin(), chunk.end());
    if (!more) return message;
  }
}

void MpiCommunicator::sendBytes(int destination, int tag, std::span<const std::byte> data) {
  for (const std::span<const std::byte> chunk : impl_->chunks(data))
    check(MPI_Send(sendPointer(chunk), messageLength(chunk.size()), MPI_BYTE, destination, tag, impl_->comm),
          "MPI_Send");
}

std::vector<std::byte> MpiCommunicator::receiveBytes(int source, int tag) {
  return impl_->receiveMessage(source, tag);
}

std::vector<std::byte> MpiCommunicator::shiftBytes(int destination, int source, int tag,
                                                   std::span<const std::byte> data) {
  // The sends are posted first, so every rank of a ring can probe for its source's message.
  const std::vector<std::span<const std::byte>> pieces = impl_->chunks(data);
  std::vector<MPI_Request> requests(pieces.size(), MPI_REQUEST_NULL);
  for (std::size_t i = 0; i < pieces.size(); ++i)
    check(MPI_Isend(sendPointer(pieces[i]), messageLength(pieces[i].size()), MPI_BYTE, destination, tag,
                    impl_->comm, &requests[i]),
          "MPI_Isend");
  std::vector<std::byte> received = impl_->receiveMessage(source, tag);
  check(MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
  return received;
}

void MpiCommunicator::setMaxMessageBytes(std::size_t bytes) {
  if (bytes < 1 || bytes > static_cast<std::size_t>(INT_MAX))
    throw InternalError("MpiCommunicator: chunk size must be 1 .. INT_MAX bytes");
  impl_->maxChunk = bytes;
}

void MpiCommunicator::barrier() { check(MPI_Barrier(impl_->comm), "MPI_Barrier"); }

void MpiCommunicator::allreduce(std::span<double> values, ReduceOp op) {
  if (values.empty()) return;
  check(MPI_Allreduce(MPI_IN_PLACE, values.data(), messageLength(values.size()), MPI_DOUBLE,
                      mpiOp(op), impl_->comm),
        "MPI_Allreduce");
}

void MpiCommunicator::allreduce(std::span<std::uint64_t> values, ReduceOp op) {
  if (values.empty()) return;
  check(MPI_Allreduce(MPI_IN_PLACE, values.data(), messageLength(values.size()), MPI_UINT64_T,
                      mpiOp(op), impl_->comm),
        "MPI_Allreduce");
}

void MpiCommunicator::abort(std::string_view message, int exitCode) {
  // The one-line form of every vrf error, the rank last; Open MPI's own banner follows on later
  // lines. Exit code 1 is bad input, anything else a failure inside vrf.
  std::string line(message);
  for (char& c : line)
    if (c == '\n' || c == '\r') c = ' ';
  std::fprintf(stderr, "vrf: %s: %s (rank %d)\n", exitCode == 1 ? "error" : "internal error", line.c_str(), rank_);
  std::fflush(stderr);
  MPI_Abort(impl_->comm, exitCode);
  std::_Exit(exitCode);  // MPI_Abort does not return; this keeps [[noreturn]] honest
}

bool launchedByMpiRun() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE", "MPI_LOCALNRANKS"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

int launcherRank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"})
    if (const char* value = std::getenv(name)) return std::atoi(value);
  return 0;
}

int launcherSize() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE"})
    if (const char* value = std::getenv(name)) return std::max(1, std::atoi(value));
  return 1;
}

int runWithMpi(int& argc, char**& argv, const std::function<int(Communicator&)>& body) {
  MpiSession session(argc, argv);
  MpiCommunicator communicator(session);
  try {
    return body(communicator);
  } catch (const InputError& e) {
    communicator.abort(e.what(), 1);
  } catch (const std::exception& e) {
    communicator.abort(e.what(), 2);
  } catch (...) {
    communicator.abort("unknown error", 2);
  }
}

}  // namespace vrf::parallel
