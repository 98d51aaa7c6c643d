// The robots' keyframe journal records (shared/io/keyframe_journal.h
// DecodeJournalPayload): a corrupt record on disk gives an error, never a
// crash or a keyframe with more beams than the record holds.
#include "shared/io/keyframe_journal.h"
#include "tests/fuzz/fuzz_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cartomatic;
  const std::string payload(fuzz::AsText(data, size));
  const Result<Keyframe> keyframe = io::DecodeJournalPayload(payload);
  if (keyframe.ok()) FUZZ_CHECK(keyframe->scan.ranges.size() <= payload.size());
  return 0;
}
