#pragma once
// The contract every hal::CanPort keeps (hal/ports/can_port.hpp), as clauses that run on any
// driver through a fixture: two connected ports, a sender and a receiver, on a fresh bus for
// each clause. The loopback bus runs them now; the SocketCAN driver will run the same clauses
// on two sockets of one vcan interface, hence the fixture's say in timing (a frame crosses a
// real bus asynchronously) and in what the bus carries.
//
// A clause returns "" when kept, or one line saying how it was broken, so the same clauses
// serve the drivers and the deliberately broken ports that show each clause can fail.

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "hal/ports/can_port.hpp"
#include "hal/types/time.hpp"

namespace erm::contract {

class CanPortFixture {
 public:
  virtual ~CanPortFixture() = default;

  virtual hal::CanPort& sender() = 0;
  virtual hal::CanPort& receiver() = 0;

  // The clock the ports stamp receive times with.
  virtual hal::TimePoint now() const = 0;

  // Lets a sent frame reach the other side: the loopback bus moves its clock on, a real bus
  // waits a little. Called between a send and the receive that expects the frame.
  virtual void let_frames_arrive() = 0;

  virtual bool carries_fd() const = 0;  // the bus is CAN FD (else classic frames only)

  // Most frames that can wait unreceived in one direction: a send beyond it must be refused.
  virtual std::size_t queue_bound() const = 0;
};

using MakeCanPortFixture = std::function<std::unique_ptr<CanPortFixture>()>;

struct CanPortClause {
  const char* name;
  std::string (*check)(CanPortFixture& fixture);
};

std::span<const CanPortClause> can_port_clauses();

}  // namespace erm::contract
