#include "vrf/parallel/local_communicator.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>

namespace vrf::parallel {
namespace detail {

/// What one rank brings to a collective: the payload and what it asks for, so that ranks that
/// disagree (a caller's bug) get an error instead of a silent mix.
struct Contribution {
  int kind = 0;  // 0 = barrier, 1 = double, 2 = uint64
  ReduceOp op = ReduceOp::Sum;
  std::vector<double> doubles;
  std::vector<std::uint64_t> counts;
};

struct LocalGroupState {
  explicit LocalGroupState(int groupSize)
      : size(groupSize), contributions(static_cast<std::size_t>(groupSize)) {}

  const int size;
  std::mutex mutex;
  std::condition_variable changed;
  std::map<std::tuple<int, int, int>, std::deque<std::vector<std::byte>>> mailboxes;
  bool aborted = false;
  std::string abortMessage;
  std::exception_ptr firstFailure;
  // Collectives: ranks arrive, the last one combines, `generation` counts completed rounds.
  std::vector<Contribution> contributions;
  int arrived = 0;
  std::uint64_t generation = 0;
  Contribution result;
  std::string resultError;

  void throwIfAborted() const {
    if (aborted) throw CommunicatorAborted("aborted by another rank: " + abortMessage);
  }

  /// Records the first failure and wakes every waiting rank.
  void fail(std::exception_ptr failure, const std::string& message) {
    const std::lock_guard lock(mutex);
    if (!firstFailure) firstFailure = std::move(failure);
    if (!aborted) {
      aborted = true;
      abortMessage = message;
    }
    changed.notify_all();
  }
};

}  // namespace detail

namespace {

template <typename T>
void reduceInto(std::vector<T>& acc, const std::vector<T>& next, ReduceOp op) {
  for (std::size_t i = 0; i < acc.size(); ++i) {
    switch (op) {
      case ReduceOp::Sum: acc[i] += next[i]; break;
      case ReduceOp::Min: acc[i] = std::min(acc[i], next[i]); break;
      case ReduceOp::Max: acc[i] = std::max(acc[i], next[i]); break;
    }
  }
}

/// Combines all contributions in rank order (deterministic); sets `error` when they disagree.
void combine(detail::LocalGroupState& state) {
  const detail::Contribution& first = state.contributions.front();
  state.result = first;
  state.resultError.clear();
  for (std::size_t r = 1; r < state.contributions.size(); ++r) {
    const detail::Contribution& next = state.contributions[r];
    if (next.kind != first.kind || next.op != first.op ||
        next.doubles.size() != first.doubles.size() || next.counts.size() != first.counts.size()) {
      state.resultError = "LocalCommunicator: ranks 0 and " + std::to_string(r) +
                          " called different collectives";
      return;
    }
    reduceInto(state.result.doubles, next.doubles, first.op);
    reduceInto(state.result.counts, next.counts, first.op);
  }
}

/// Contributes `mine` as rank `rank`, waits for the others and returns the combined result.
detail::Contribution collective(detail::LocalGroupState& state, int rank,
                                detail::Contribution mine) {
  std::unique_lock lock(state.mutex);
  state.throwIfAborted();
  state.contributions[static_cast<std::size_t>(rank)] = std::move(mine);
  const std::uint64_t generation = state.generation;
  if (++state.arrived == state.size) {
    combine(state);
    state.arrived = 0;
    ++state.generation;
    state.changed.notify_all();
  } else {
    state.changed.wait(lock, [&] { return state.generation != generation || state.aborted; });
    state.throwIfAborted();
  }
  // The result stays put until this rank arrives at the next collective, so copying is safe.
  if (!state.resultError.empty()) throw InternalError(state.resultError);
  return state.result;
}

}  // namespace

LocalCommunicator::LocalCommunicator(std::shared_ptr<detail::LocalGroupState> state, int rank)
    : state_(std::move(state)), rank_(rank) {
  if (!state_ || rank < 0 || rank >= state_->size)
    throw InternalError("LocalCommunicator: rank " + std::to_string(rank) + " out of range");
}

LocalCommunicator::~LocalCommunicator() = default;

int LocalCommunicator::size() const { return state_->size; }

void LocalCommunicator::sendBytes(int destination, int tag, std::span<const std::byte> data) {
  const std::lock_guard lock(state_->mutex);
  state_->throwIfAborted();
  state_->mailboxes[{rank_, destination, tag}].emplace_back(data.begin(), data.end());
  state_->changed.notify_all();
}

std::vector<std::byte> LocalCommunicator::receiveBytes(int source, int tag) {
  std::unique_lock lock(state_->mutex);
  auto& queue = state_->mailboxes[{source, rank_, tag}];
  state_->changed.wait(lock, [&] { return !queue.empty() || state_->aborted; });
  state_->throwIfAborted();
  std::vector<std::byte> message = std::move(queue.front());
  queue.pop_front();
  return message;
}

void LocalCommunicator::barrier() { collective(*state_, rank_, detail::Contribution{}); }

void LocalCommunicator::allreduce(std::span<double> values, ReduceOp op) {
  detail::Contribution mine{1, op, {values.begin(), values.end()}, {}};
  const detail::Contribution result = collective(*state_, rank_, std::move(mine));
  std::copy(result.doubles.begin(), result.doubles.end(), values.begin());
}

void LocalCommunicator::allreduce(std::span<std::uint64_t> values, ReduceOp op) {
  detail::Contribution mine{2, op, {}, {values.begin(), values.end()}};
  const detail::Contribution result = collective(*state_, rank_, std::move(mine));
  std::copy(result.counts.begin(), result.counts.end(), values.begin());
}

void LocalCommunicator::abort(std::string_view message, int /*exitCode*/) {
  const std::string text = "rank " + std::to_string(rank_) + ": " + std::string(message);
  state_->fail(std::make_exception_ptr(CommunicatorAborted(text)), text);
  throw CommunicatorAborted(text);
}

LocalGroup::LocalGroup(int size) : size_(size) {
  if (size < 1) throw InternalError("LocalGroup: size must be at least 1");
}

void LocalGroup::run(const std::function<void(Communicator&)>& body) {
  auto state = std::make_shared<detail::LocalGroupState>(size_);
  std::vector<std::thread> threads;
  threads.reserve(static_cast<std::size_t>(size_));
  for (int r = 0; r < size_; ++r) {
    threads.emplace_back([state, r, &body] {
      try {
        LocalCommunicator communicator(state, r);
        body(communicator);
      } catch (const std::exception& e) {
        state->fail(std::current_exception(), "rank " + std::to_string(r) + ": " + e.what());
      } catch (...) {
        state->fail(std::current_exception(), "rank " + std::to_string(r) + ": unknown error");
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  if (state->firstFailure) std::rethrow_exception(state->firstFailure);
}

void LocalGroup::run(int size, const std::function<void(Communicator&)>& body) {
  LocalGroup(size).run(body);
}

}  // namespace vrf::parallel
