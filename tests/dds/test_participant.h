// The DDS participant of a test process (unicast discovery on 127.0.0.1, its own domain) and
// command client ids unique per process, for the DDS integration tests.
#pragma once

#include <unistd.h>

#include <string>

#include "participant.h"

namespace krcell::dds::test {

struct TestParticipant {
  eprosima::fastdds::dds::DomainParticipant* p = nullptr;
  explicit TestParticipant(const ParticipantOptions& o) : p(create_participant(o)) {}
  TestParticipant(int domain, const char* name) {
    ParticipantOptions o;
    o.name = name;
    o.domain_id = domain;
    o.localhost_only = true;
    p = create_participant(o);
  }
  TestParticipant(const TestParticipant&) = delete;
  TestParticipant& operator=(const TestParticipant&) = delete;
  ~TestParticipant() { delete_participant(p); }
};

inline std::string client_id(const char* tag) {
  return std::string(tag) + "-" + std::to_string(getpid());
}

}  // namespace krcell::dds::test
