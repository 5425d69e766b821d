#include "vrf/parallel/local_communicator.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <string>

namespace vrf::parallel {
namespace {

std::vector<std::byte> bytes(std::initializer_list<int> values) {
  std::vector<std::byte> result;
  for (int v : values) result.push_back(static_cast<std::byte>(v));
  return result;
}

TEST(LocalCommunicator, DeliversMessagesPerSourceAndTagInOrder) {
  LocalGroup::run(3, [](Communicator& communicator) {
    EXPECT_EQ(communicator.size(), 3);
    if (communicator.rank() == 1) {
      communicator.send(0, 5, bytes({1, 2}));
      communicator.send(0, 6, bytes({9}));
      communicator.send(0, 5, bytes({3}));
    } else if (communicator.rank() == 2) {
      communicator.send(0, 5, bytes({7, 7, 7}));
    } else {
      // Tag 6 first although it was sent second: receives select by (source, tag).
      EXPECT_EQ(communicator.receive(1, 6), bytes({9}));
      EXPECT_EQ(communicator.receive(2, 5), bytes({7, 7, 7}));
      EXPECT_EQ(communicator.receive(1, 5), bytes({1, 2}));
      EXPECT_EQ(communicator.receive(1, 5), bytes({3}));
    }
  });
}

TEST(LocalCommunicator, ExchangesFloatsAndCountsBytesSent) {
  std::vector<std::uint64_t> sent(2);
  LocalGroup::run(2, [&](Communicator& communicator) {
    const int other = 1 - communicator.rank();
    const std::vector<float> mine(3 + communicator.rank(), static_cast<float>(communicator.rank()) + 0.5f);
    std::vector<float> theirs(3 + other);
    communicator.exchangeFloats(other, 1, mine, theirs);
    EXPECT_EQ(theirs, std::vector<float>(theirs.size(), static_cast<float>(other) + 0.5f));
    // A length mismatch is a caller's bug, reported as InternalError.
    std::vector<float> wrong(1);
    communicator.sendFloats(other, 2, mine);
    EXPECT_THROW(communicator.receiveFloats(other, 2, wrong), InternalError);
    sent[static_cast<std::size_t>(communicator.rank())] = communicator.bytesSent();
    EXPECT_EQ(communicator.messagesSent(), 2u);
  });
  EXPECT_EQ(sent[0], 2u * 3u * 4u);
  EXPECT_EQ(sent[1], 2u * 4u * 4u);
}

TEST(LocalCommunicator, ReducesInRankOrderOnEveryRank) {
  LocalGroup::run(4, [](Communicator& communicator) {
    const auto r = static_cast<std::uint64_t>(communicator.rank());
    EXPECT_EQ(communicator.allreduce(r + 1, ReduceOp::Sum), 10u);
    EXPECT_EQ(communicator.allreduce(r + 1, ReduceOp::Min), 1u);
    EXPECT_EQ(communicator.allreduce(0.25 * static_cast<double>(r), ReduceOp::Max), 0.75);
    std::vector<double> values{static_cast<double>(r), -static_cast<double>(r)};
    communicator.allreduce(std::span<double>(values), ReduceOp::Sum);
    EXPECT_EQ(values, (std::vector<double>{6.0, -6.0}));
    communicator.barrier();
  });
}

TEST(LocalCommunicator, BarrierHoldsEveryRankUntilAllArrive) {
  std::atomic<int> arrived{0};
  LocalGroup::run(5, [&](Communicator& communicator) {
    ++arrived;
    communicator.barrier();
    EXPECT_EQ(arrived.load(), 5);
  });
}

TEST(LocalCommunicator, AbortWakesWaitingRanksAndReportsTheMessage) {
  std::atomic<int> woken{0};
  try {
    LocalGroup::run(4, [&](Communicator& communicator) {
      if (communicator.rank() == 2) communicator.abort("disk on fire");
      try {
        communicator.receive(2, 1);  // never sent: only the abort can end this wait
      } catch (const CommunicatorAborted&) {
        ++woken;
        throw;
      }
    });
    FAIL() << "no exception";
  } catch (const CommunicatorAborted& e) {
    EXPECT_EQ(std::string(e.what()), "rank 2: disk on fire");
  }
  EXPECT_EQ(woken.load(), 3);
}

TEST(LocalCommunicator, ARankThatThrowsEndsTheGroupWithItsOwnException) {
  EXPECT_THROW(LocalGroup::run(3,
                               [](Communicator& communicator) {
                                 if (communicator.rank() == 0) throw InputError("bad.vtu: 3: no");
                                 communicator.barrier();  // ranks 1, 2 wait for rank 0 forever
                               }),
               InputError);
}

TEST(LocalCommunicator, RejectsBadPeersAndTags) {
  LocalGroup::run(2, [](Communicator& communicator) {
    EXPECT_THROW(communicator.send(communicator.rank(), 0, {}), InternalError);
    EXPECT_THROW(communicator.send(2, 0, {}), InternalError);
    EXPECT_THROW(communicator.receive(-1, 0), InternalError);
    EXPECT_THROW(communicator.send(1 - communicator.rank(), Communicator::kMaxTag, {}), InternalError);
  });
  EXPECT_THROW(LocalGroup(0), InternalError);
}

}  // namespace
}  // namespace vrf::parallel

TEST(LocalCommunicator, AllToAllDeliversEveryPersonalisedBufferForAnyRankCount) {
  for (int size = 1; size <= 7; ++size) {
    vrf::parallel::LocalGroup::run(size, [size](vrf::parallel::Communicator& comm) {
      // Rank r sends to d a buffer of r + d bytes, each holding 16 r + d.
      std::vector<std::vector<std::byte>> outgoing(static_cast<std::size_t>(size));
      for (int d = 0; d < size; ++d)
        outgoing[static_cast<std::size_t>(d)].assign(static_cast<std::size_t>(comm.rank() + d),
                                                     std::byte(16 * comm.rank() + d));
      const auto incoming = comm.alltoall(std::move(outgoing), 7);
      ASSERT_EQ(incoming.size(), static_cast<std::size_t>(size));
      for (int s = 0; s < size; ++s) {
        const auto& buffer = incoming[static_cast<std::size_t>(s)];
        ASSERT_EQ(buffer.size(), static_cast<std::size_t>(s + comm.rank()));
        for (std::byte b : buffer) EXPECT_EQ(b, std::byte(16 * s + comm.rank()));
      }
      const std::byte mine[1] = {std::byte(comm.rank())};
      const auto gathered = comm.allgather(mine, 8);
      for (int s = 0; s < size; ++s) EXPECT_EQ(gathered[static_cast<std::size_t>(s)].at(0), std::byte(s));
    });
  }
}
