#include "shared/dds/dds_loop.h"

#include <exception>
#include <string>

namespace cartomatic::dds {

Result<std::unique_ptr<DdsLoop>> DdsLoop::Create(const Participant& participant, DropCounter* drops,
                                                 DdsLoopOptions options) {
  auto waitset = WaitSet::Create(participant);
  if (!waitset.ok()) return waitset.status();
  return std::unique_ptr<DdsLoop>(new DdsLoop(std::move(waitset).value(), drops, options));
}

Status DdsLoop::Add(dds_entity_t condition, std::function<void()> dispatch) {
  CARTO_CHECK(!running());
  const auto token = static_cast<dds_attach_t>(dispatch_.size());
  CARTO_RETURN_IF_ERROR(waitset_.Attach(condition, token));
  dispatch_.push_back(std::move(dispatch));
  return Status::Ok();
}

void DdsLoop::CountDrop(std::string_view topic, const Status& why) {
  if (drops_ != nullptr) drops_->Count(topic, why);
}

void DdsLoop::Guarded(std::string_view topic, const std::function<void()>& fn) {
  try {
    fn();
  } catch (const std::exception& e) {
    CountDrop(topic, InternalError(std::string(topic) + ": handler threw: " + e.what()));
  } catch (...) {
    CountDrop(topic, InternalError(std::string(topic) + ": handler threw"));
  }
}

Result<int> DdsLoop::RunOnce(std::chrono::nanoseconds timeout) {
  auto fired = waitset_.Wait(timeout);
  if (!fired.ok()) return fired.status();
  int handled = 0;
  for (dds_attach_t token : *fired) {
    if (token < 0 || static_cast<size_t>(token) >= dispatch_.size()) continue;
    dispatch_[static_cast<size_t>(token)]();
    ++handled;
  }
  return handled;
}

void DdsLoop::Start() {
  CARTO_CHECK(!running());
  stop_.store(false);
  thread_ = std::thread([this] {
    while (!stop_.load(std::memory_order_acquire)) {
      auto handled = RunOnce(options_.wait_timeout);
      if (!handled.ok()) {
        // A failing waitset (entity deleted under us) must not spin the CPU.
        CountDrop("DdsLoop", handled.status());
        std::this_thread::sleep_for(options_.wait_timeout);
      }
    }
  });
}

void DdsLoop::Stop() {
  if (!thread_.joinable()) return;
  CARTO_CHECK(thread_.get_id() != std::this_thread::get_id());
  stop_.store(true, std::memory_order_release);
  waitset_.Wake();
  thread_.join();
}

}  // namespace cartomatic::dds
