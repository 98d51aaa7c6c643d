#include "shared/dds/participant.h"

#include <charconv>
#include <cstdlib>
#include <map>
#include <mutex>
#include <utility>

namespace cartomatic::dds {
namespace {

// Loopback: every process on one machine discovers the others by multicast on
// lo, which does not cap the number of processes the way unicast discovery
// does (MaxAutoParticipantIndex). Same settings as deploy/cyclonedds.xml, but
// (issue 17 §3) data goes by unicast only (AllowMulticast spdp): a process
// then receives every sample on one socket, and Cyclone delivers best-effort
// samples in its receive thread as they come, so the simulator's sensor
// samples of a lockstep period always reach a node before that period's
// SimClock (docs/protocol.md "Lockstep reproducibility").
constexpr char kLoopbackXml[] =
    "<CycloneDDS><Domain Id=\"any\">"
    "<General><Interfaces><NetworkInterface name=\"lo\" multicast=\"true\"/></Interfaces>"
    "<AllowMulticast>spdp</AllowMulticast></General>"
    "<SharedMemory><Enable>false</Enable></SharedMemory>"
    "<Tracing><Verbosity>none</Verbosity></Tracing>"
    "</Domain></CycloneDDS>";

// Domains created by this process, shared by its participants.
struct DomainEntry {
  dds_entity_t domain = 0;  // 0 when the domain existed before (not ours to delete).
  int participants = 0;
};

std::mutex& RegistryMutex() {
  static std::mutex mu;
  return mu;
}
std::map<uint32_t, DomainEntry>& Registry() {
  static std::map<uint32_t, DomainEntry> domains;
  return domains;
}

void ReleaseDomain(uint32_t domain_id) {
  std::lock_guard<std::mutex> lock(RegistryMutex());
  auto it = Registry().find(domain_id);
  if (it == Registry().end()) return;
  if (--it->second.participants == 0) {
    if (it->second.domain > 0) dds_delete(it->second.domain);
    Registry().erase(it);
  }
}

}  // namespace

Result<uint32_t> DomainIdFromEnvironment() {
  const char* env = std::getenv("CARTOMATIC_DDS_DOMAIN");
  if (env == nullptr || *env == '\0') return uint32_t{0};
  const std::string_view text(env);
  uint32_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc() || end != text.data() + text.size() || id > kMaxDomainId) {
    return InvalidArgumentError("CARTOMATIC_DDS_DOMAIN='" + std::string(text) +
                                "': expected a domain id in 0.." + std::to_string(kMaxDomainId));
  }
  return id;
}

Status DdsError(dds_return_t rc, std::string_view what) {
  StatusCode code = StatusCode::kInternal;
  switch (rc) {
    case DDS_RETCODE_BAD_PARAMETER:
      code = StatusCode::kInvalidArgument;
      break;
    case DDS_RETCODE_PRECONDITION_NOT_MET:
    case DDS_RETCODE_NOT_ENABLED:
    case DDS_RETCODE_ILLEGAL_OPERATION:
      code = StatusCode::kFailedPrecondition;
      break;
    case DDS_RETCODE_TIMEOUT:
      code = StatusCode::kDeadlineExceeded;
      break;
    case DDS_RETCODE_OUT_OF_RESOURCES:
    case DDS_RETCODE_ALREADY_DELETED:
      code = StatusCode::kUnavailable;
      break;
    default:
      break;
  }
  return Status(code, std::string(what) + ": " + dds_strretcode(rc));
}

DomainConfigSource DomainConfig(const ParticipantOptions& options) {
  if (!options.config_file.empty()) {
    return {options.config_file.starts_with("file://") ? options.config_file
                                                       : "file://" + options.config_file,
            options.config_file};
  }
  if (options.use_cyclonedds_uri) {
    const char* uri = std::getenv("CYCLONEDDS_URI");
    if (uri != nullptr && *uri != '\0') return {uri, "CYCLONEDDS_URI"};
  }
  if (options.loopback) return {kLoopbackXml, "loopback"};
  return {"", "defaults"};
}

Result<Participant> Participant::Create(uint32_t domain_id, const ParticipantOptions& options) {
  if (domain_id > kMaxDomainId) {
    return InvalidArgumentError("DDS domain id " + std::to_string(domain_id) + " is out of 0.." +
                                std::to_string(kMaxDomainId));
  }
  {
    std::lock_guard<std::mutex> lock(RegistryMutex());
    DomainEntry& entry = Registry()[domain_id];
    if (entry.participants == 0) {
      const DomainConfigSource config = DomainConfig(options);
      const dds_entity_t domain = dds_create_domain(domain_id, config.config.c_str());
      if (domain < 0 && domain != DDS_RETCODE_PRECONDITION_NOT_MET) {
        Registry().erase(domain_id);
        return DdsError(domain, "dds_create_domain(" + std::to_string(domain_id) +
                                    ", configuration from " + config.source +
                                    "; Cyclone logs why on stderr)");
      }
      entry.domain = domain > 0 ? domain : 0;
    }
    ++entry.participants;
  }
  const dds_entity_t participant = dds_create_participant(domain_id, nullptr, nullptr);
  if (participant < 0) {
    ReleaseDomain(domain_id);
    return DdsError(participant, "dds_create_participant(" + std::to_string(domain_id) + ")");
  }
  return Participant(participant, domain_id);
}

Participant::Participant(Participant&& other) noexcept
    : handle_(std::exchange(other.handle_, 0)), domain_id_(other.domain_id_) {}

Participant& Participant::operator=(Participant&& other) noexcept {
  if (this != &other) {
    Reset();
    handle_ = std::exchange(other.handle_, 0);
    domain_id_ = other.domain_id_;
  }
  return *this;
}

Participant::~Participant() { Reset(); }

void Participant::Reset() {
  if (handle_ <= 0) return;
  dds_delete(handle_);
  handle_ = 0;
  ReleaseDomain(domain_id_);
}

}  // namespace cartomatic::dds
