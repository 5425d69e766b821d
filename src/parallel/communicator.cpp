#include "vrf/parallel/communicator.h"

#include <cstring>
#include <string>

namespace vrf::parallel {
namespace {

std::span<const std::byte> asBytes(std::span<const float> data) { return std::as_bytes(data); }

void copyFloats(const std::vector<std::byte>& message, std::span<float> out, int source, int tag) {
  if (message.size() != out.size_bytes())
    throw InternalError("Communicator: message from rank " + std::to_string(source) + " tag " +
                        std::to_string(tag) + " has " + std::to_string(message.size()) +
                        " bytes, expected " + std::to_string(out.size_bytes()));
  if (!message.empty()) std::memcpy(out.data(), message.data(), message.size());
}

}  // namespace

void Communicator::checkPeer(int peer, int tag, const char* what) const {
  if (peer < 0 || peer >= size() || peer == rank())
    throw InternalError(std::string("Communicator::") + what + ": bad peer rank " +
                        std::to_string(peer) + " (rank " + std::to_string(rank()) + " of " +
                        std::to_string(size()) + ")");
  if (tag < 0 || tag >= kMaxTag)
    throw InternalError(std::string("Communicator::") + what + ": tag " + std::to_string(tag) +
                        " out of range");
}

void Communicator::send(int destination, int tag, std::span<const std::byte> data) {
  checkPeer(destination, tag, "send");
  sendBytes(destination, tag, data);
  count(data.size());
}

std::vector<std::byte> Communicator::receive(int source, int tag) {
  checkPeer(source, tag, "receive");
  return receiveBytes(source, tag);
}

std::vector<std::byte> Communicator::exchange(int partner, int tag,
                                              std::span<const std::byte> data) {
  checkPeer(partner, tag, "exchange");
  std::vector<std::byte> received = shiftBytes(partner, partner, tag, data);
  count(data.size());
  return received;
}

std::vector<std::byte> Communicator::shift(int destination, int source, int tag,
                                           std::span<const std::byte> data) {
  checkPeer(destination, tag, "shift");
  checkPeer(source, tag, "shift");
  std::vector<std::byte> received = shiftBytes(destination, source, tag, data);
  count(data.size());
  return received;
}

std::vector<std::byte> Communicator::shiftBytes(int destination, int source, int tag,
                                                std::span<const std::byte> data) {
  sendBytes(destination, tag, data);
  return receiveBytes(source, tag);
}

std::vector<std::vector<std::byte>> Communicator::allgather(std::span<const std::byte> data, int tag) {
  std::vector<std::vector<std::byte>> outgoing(static_cast<std::size_t>(size()),
                                               std::vector<std::byte>(data.begin(), data.end()));
  return alltoall(std::move(outgoing), tag);
}

std::vector<std::vector<std::byte>> Communicator::alltoall(std::vector<std::vector<std::byte>> outgoing, int tag) {
  const int p = size(), me = rank();
  if (outgoing.size() != static_cast<std::size_t>(p))
    throw InternalError("Communicator::alltoall: " + std::to_string(outgoing.size()) + " buffers for " +
                        std::to_string(p) + " ranks");
  std::vector<std::vector<std::byte>> incoming(static_cast<std::size_t>(p));
  incoming[static_cast<std::size_t>(me)] = std::move(outgoing[static_cast<std::size_t>(me)]);
  // Round r: send to me + r, receive from me - r. Every rank is in exactly one send and one
  // receive per round, so the ring never deadlocks even with synchronous sends.
  for (int r = 1; r < p; ++r) {
    const int destination = (me + r) % p, source = (me - r + p) % p;
    incoming[static_cast<std::size_t>(source)] = shift(destination, source, tag, outgoing[static_cast<std::size_t>(destination)]);
    std::vector<std::byte>().swap(outgoing[static_cast<std::size_t>(destination)]);
  }
  return incoming;
}

void Communicator::sendFloats(int destination, int tag, std::span<const float> data) {
  send(destination, tag, asBytes(data));
}

void Communicator::receiveFloats(int source, int tag, std::span<float> out) {
  copyFloats(receive(source, tag), out, source, tag);
}

void Communicator::exchangeFloats(int partner, int tag, std::span<const float> data,
                                  std::span<float> out) {
  copyFloats(exchange(partner, tag, asBytes(data)), out, partner, tag);
}

double Communicator::allreduce(double value, ReduceOp op) {
  allreduce(std::span<double>(&value, 1), op);
  return value;
}

std::uint64_t Communicator::allreduce(std::uint64_t value, ReduceOp op) {
  allreduce(std::span<std::uint64_t>(&value, 1), op);
  return value;
}

}  // namespace vrf::parallel
