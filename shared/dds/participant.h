// Domain participants over the Cyclone DDS C API, the process's domain id, and
// the loopback configuration (docs/protocol.md, "Configuration").
#ifndef CARTOMATIC_SHARED_DDS_PARTICIPANT_H_
#define CARTOMATIC_SHARED_DDS_PARTICIPANT_H_

#include <dds/dds.h>

#include <cstdint>
#include <string>
#include <string_view>

#include "shared/core/status.h"

namespace cartomatic::dds {

// The highest domain id Cyclone accepts, from its port mapping (DDSI-RTPS 2.x
// §9.6.1.1; Cyclone's Discovery/Ports defaults: Base 7400, DomainGain 250, the
// multicast offsets d0 = 0 and d2 = 1): a domain's ports must fit in 16 bits,
// so 7400 + 250 * id + 1 <= 65535, id <= 232. Cyclone 0.10 refuses 233 itself
// ("resulting port number (65650) is out of range"; checked in
// entities_test.cpp). Ids 102..213 map to ports inside Linux's ephemeral range
// (32768..60999): usable, but a port taken by another program makes Cyclone
// fail to bind (docs/protocol.md "Domain ids").
inline constexpr uint32_t kCyclonePortBase = 7400;
inline constexpr uint32_t kCycloneDomainGain = 250;
inline constexpr uint32_t kCycloneMulticastOffset = 1;  // max(d0, d2)
inline constexpr uint32_t kMaxDomainId =
    (65535 - kCyclonePortBase - kCycloneMulticastOffset) / kCycloneDomainGain;
static_assert(kMaxDomainId == 232);

// The domain id of an executable: CARTOMATIC_DDS_DOMAIN, default 0. Fails on a
// value that is not an integer in 0..kMaxDomainId.
Result<uint32_t> DomainIdFromEnvironment();

// A Cyclone return code as a Status naming the call ("dds_write(LaserScan):
// Timeout"). REQUIRES: rc < 0.
Status DdsError(dds_return_t rc, std::string_view what);

// Where a domain's configuration comes from, first match wins. Cyclone merges
// list settings of several configurations (a second NetworkInterface "lo" is
// an error), so exactly one source is used, never a merge.
struct ParticipantOptions {
  // 1. A Cyclone XML file (e.g. deploy/cyclonedds.xml); empty = none.
  std::string config_file;
  // 2. $CYCLONEDDS_URI when set (Cyclone ignores it once a configuration is
  //    given explicitly, hence this option).
  bool use_cyclonedds_uri = true;
  // 3. The generated loopback configuration: interface lo with multicast,
  //    shared memory off, tracing off. false = Cyclone's own defaults.
  bool loopback = true;
};

// The configuration string passed to dds_create_domain for these options (an
// XML fragment or a file:// URI), and where it came from ("loopback",
// "CYCLONEDDS_URI", the file, "defaults").
struct DomainConfigSource {
  std::string config;
  std::string source;
};
DomainConfigSource DomainConfig(const ParticipantOptions& options);

// RAII owner of a DDS domain participant. The first Participant of a domain id
// in a process creates the domain with DomainConfig(options); later ones share
// it (their options are ignored) and the domain is deleted with the last one.
// Deleting a participant deletes every entity created from it, so topics,
// readers, writers and waitsets must not outlive their Participant.
// Move-only. Creation and destruction are safe from any thread; the entity
// itself is thread-safe as Cyclone's entities are.
class Participant {
 public:
  static Result<Participant> Create(uint32_t domain_id, const ParticipantOptions& options = {});

  Participant(Participant&& other) noexcept;
  Participant& operator=(Participant&& other) noexcept;
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  ~Participant();

  dds_entity_t handle() const { return handle_; }
  uint32_t domain_id() const { return domain_id_; }

 private:
  Participant(dds_entity_t handle, uint32_t domain_id) : handle_(handle), domain_id_(domain_id) {}
  void Reset();

  dds_entity_t handle_ = 0;
  uint32_t domain_id_ = 0;
};

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_PARTICIPANT_H_
