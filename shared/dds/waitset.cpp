#include "shared/dds/waitset.h"

namespace cartomatic::dds {

Result<WaitSet> WaitSet::Create(const Participant& participant) {
  const dds_entity_t ws = dds_create_waitset(participant.handle());
  if (ws < 0) return DdsError(ws, "dds_create_waitset");
  Entity ws_owner(ws);
  const dds_entity_t guard = dds_create_guardcondition(participant.handle());
  if (guard < 0) return DdsError(guard, "dds_create_guardcondition");
  Entity guard_owner(guard);
  const dds_return_t rc = dds_waitset_attach(ws, guard, kWakeToken);
  if (rc < 0) return DdsError(rc, "dds_waitset_attach(guard)");
  WaitSet out(0, 0);
  out.waitset_ = std::move(ws_owner);
  out.guard_ = std::move(guard_owner);
  return out;
}

Status WaitSet::Attach(dds_entity_t condition, dds_attach_t token) {
  CARTO_CHECK(token != kWakeToken);
  const dds_return_t rc = dds_waitset_attach(waitset_.handle(), condition, token);
  if (rc < 0) return DdsError(rc, "dds_waitset_attach");
  ++attached_;
  return Status::Ok();
}

Status WaitSet::Detach(dds_entity_t condition) {
  const dds_return_t rc = dds_waitset_detach(waitset_.handle(), condition);
  if (rc < 0) return DdsError(rc, "dds_waitset_detach");
  --attached_;
  return Status::Ok();
}

Result<std::vector<dds_attach_t>> WaitSet::Wait(std::chrono::nanoseconds timeout) {
  std::vector<dds_attach_t> fired(attached_);
  const dds_return_t n =
      dds_waitset_wait(waitset_.handle(), fired.data(), fired.size(), timeout.count());
  if (n < 0) return DdsError(n, "dds_waitset_wait");
  fired.resize(std::min(static_cast<size_t>(n), fired.size()));
  for (dds_attach_t token : fired) {
    if (token == kWakeToken) {
      bool triggered = false;
      (void)dds_take_guardcondition(guard_.handle(), &triggered);
    }
  }
  return fired;
}

void WaitSet::Wake() { (void)dds_set_guardcondition(guard_.handle(), true); }

}  // namespace cartomatic::dds
