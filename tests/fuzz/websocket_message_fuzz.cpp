// The live WebSocket's client messages (gcs_server/http/live_messages.h, as
// WebSocketSession::HandleMessage runs them): any text or binary message is
// answered (an error naming what is wrong, a pong, or a subscription snapshot
// from the in-memory FakeBackend), never an exception or an internal error.
#include "gcs_server/http/backend.h"
#include "gcs_server/http/live_messages.h"
#include "gcs_server/http/request_handler.h"
#include "gcs_server/http/testing/fake_backend.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  using namespace cartomatic::gcs;
  static gcs::testing::FakeBackend* backend = [] {
    auto* b = new gcs::testing::FakeBackend(3);
    const int64_t id = b->AddMission("finished");
    b->AddTile(id, gcs::testing::FakeTile{0, 0, 1});
    return b;
  }();
  const fuzz::Selected in = fuzz::Select(data, size);
  const Result<LiveClientMessage> message =
      ParseLiveClientMessage(in.rest, /*binary=*/in.selector == 0xff);
  if (!message.ok()) {
    FUZZ_CHECK(message.status().code() == StatusCode::kInvalidArgument);
    FUZZ_CHECK(!message.status().message().empty());
    return 0;
  }
  if (message->type != LiveClientMessage::Type::kSubscribe) return 0;
  const Result<LiveSnapshot> snapshot = backend->Subscribe(message->mission, message->tiles_since);
  if (!snapshot.ok()) {
    FUZZ_CHECK(HttpErrorFor(snapshot.status().code()).status !=
               http::status::internal_server_error);
  }
  return 0;
}
