#pragma once
// The in-process fake bus of the unit tests: a participant config or participant on its own
// domain id (each test that uses a bus gets its own, as the multi-process tests do).
#include "digitus/bus/participant.hpp"

namespace digitus::test {

inline bus::ParticipantConfig fake_bus_config(int domain) {
  bus::ParticipantConfig c;
  c.vendor = bus::Vendor::kFake;
  c.domain_id = domain;
  return c;
}

inline bus::Participant fake_bus(int domain) { return bus::Participant(fake_bus_config(domain)); }

}  // namespace digitus::test
