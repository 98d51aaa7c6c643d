// Test helpers for DDS tests: the executable's own domain id and waits with a
// timeout (never fixed sleeps as assertions).
#ifndef CARTOMATIC_SHARED_DDS_DDS_TEST_UTIL_H_
#define CARTOMATIC_SHARED_DDS_DDS_TEST_UTIL_H_

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <utility>

#include "shared/dds/participant.h"

namespace cartomatic::dds::testing {

// Set per test executable in shared/dds/CMakeLists.txt (dds_unit_test).
inline uint32_t TestDomainId() { return CARTOMATIC_TEST_DOMAIN; }

// Polls `pred` every 5 ms until it holds or `timeout` passes; returns its last value.
template <typename Pred>
bool WaitUntil(Pred pred, std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() >= deadline) return pred();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// The other side of a test (a fake simulator, node or mission): a participant
// on the test's domain with its endpoint set E (a dds::Endpoints<...>).
// Aborts with the error if DDS cannot be set up.
template <typename E>
struct TestPeer {
  // `args`: E::Create's after the participant (EndpointOptions: e.g. the
  // robot of per-robot topics, issue 17 §1).
  template <typename... Args>
  explicit TestPeer(Args&&... args)
      : participant(OrDie(Participant::Create(TestDomainId()))),
        endpoints(OrDie(E::Create(participant, std::forward<Args>(args)...))) {}

  template <typename T>
  static T OrDie(Result<T> r) {
    if (!r.ok()) {
      std::fprintf(stderr, "TestPeer: %s\n", r.status().ToString().c_str());
      std::abort();
    }
    return std::move(r).value();
  }

  Participant participant;  // Before the endpoints: destroyed after them.
  std::unique_ptr<E> endpoints;
};

}  // namespace cartomatic::dds::testing

#endif  // CARTOMATIC_SHARED_DDS_DDS_TEST_UTIL_H_
