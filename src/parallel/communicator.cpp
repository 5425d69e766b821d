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
  std::vector<std::byte> received = exchangeBytes(partner, tag, data);
  count(data.size());
  return received;
}

std::vector<std::byte> Communicator::exchangeBytes(int partner, int tag,
                                                   std::span<const std::byte> data) {
  sendBytes(partner, tag, data);
  return receiveBytes(partner, tag);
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
