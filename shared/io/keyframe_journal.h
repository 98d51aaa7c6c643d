// A robot's durable keyframe journal (issue 13 item 5, docs/node.md "Keeping
// the keyframes"): an append-only file of the keyframes the robot's SLAM
// inserted, so that what the ground station missed (started late, restarted,
// lost packets) can be uploaded again from the robot. The paper's 2012 system
// had each robot store its data for the central map after the run (§V).
//
// Format (host byte order, little-endian on every target this builds for): an
// 8-byte file header "CKFJRNL1", then one record per keyframe:
//   u32 magic 0x4A464B43 ("CKFJ") | u32 payload length | u32 CRC-32 of the
//   payload (zlib's crc32, ISO-HDLC) | payload
// where the payload is seq (u32), stamp (i64 µs), pose x, y, theta, sensor x,
// y, theta, angle_min, angle_increment (f64), range_min, range_max (f32), the
// beam count (u32) and the ranges as uint16 millimetres (range_encoding.h),
// exactly what the Keyframe topic carries. Length-prefixed, CRC-checked
// records with a per-record magic are the scheme of LevelDB's log and of
// write-ahead logs in general; the magic lets recovery find the next record
// after a damaged one. SQLite would also do, but a journal that is only ever
// appended and read back by seq needs no schema, no page cache and no library
// on the robot, and its recovery is a few lines that the tests cover.
//
// Recovery (Open): records are read in file order. A record whose header or
// payload is cut short by the end of the file is a torn tail (a crash in the
// middle of an append): it is cut off (the file truncated to the last good
// record) and reported. A complete record that fails its CRC or does not
// parse is corrupt: it is skipped, the scan resumes at the next record magic
// whose record checks out, and the skipped bytes are reported. Every record
// that checks out is kept; a seq seen twice keeps its last record. Damage is
// reported in JournalRecovery, never a crash; Open fails only when the file
// cannot be opened or is not a journal at all (bad header).
#ifndef CARTOMATIC_SHARED_IO_KEYFRAME_JOURNAL_H_
#define CARTOMATIC_SHARED_IO_KEYFRAME_JOURNAL_H_

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "shared/core/fleet.h"
#include "shared/core/status.h"

namespace cartomatic::io {

struct KeyframeJournalOptions {
  // fdatasync after every append: a keyframe acknowledged is on disk (about
  // one a second, so the cost does not matter).
  bool sync_each_append = true;
};

// What Open found in an existing journal.
struct JournalRecovery {
  size_t records = 0;          // Records kept.
  size_t corrupt_records = 0;  // Complete records skipped (CRC or parse failure).
  uint64_t corrupt_bytes = 0;  // Bytes skipped in the middle of the file.
  uint64_t torn_bytes = 0;     // Bytes cut off the end (an append cut short).
  std::string detail;          // Human-readable account of the damage, empty if none.
  bool damaged() const { return corrupt_records > 0 || torn_bytes > 0 || corrupt_bytes > 0; }
};

// Not thread-safe; owned by the node's thread.
class KeyframeJournal {
 public:
  // Opens `path`, creating it (and not its directory) when missing. Errors:
  // kUnavailable (cannot open, read or truncate), kDataLoss (not a journal:
  // the header is wrong).
  static Result<std::unique_ptr<KeyframeJournal>> Open(const std::string& path,
                                                       const KeyframeJournalOptions& options = {});
  KeyframeJournal(const KeyframeJournal&) = delete;
  KeyframeJournal& operator=(const KeyframeJournal&) = delete;
  ~KeyframeJournal();

  // Appends the keyframe (a seq already stored is replaced for Read). Errors:
  // kInvalidArgument (more beams than a record holds), kUnavailable (write or
  // sync failed; the file is truncated back to its last good record).
  Status Append(const Keyframe& keyframe);
  // The stored keyframe `seq`. kNotFound if none, kDataLoss if its record no
  // longer checks out, kUnavailable on a read error.
  Result<Keyframe> Read(uint32_t seq) const;

  size_t size() const { return index_.size(); }  // Distinct seqs stored.
  bool Contains(uint32_t seq) const { return index_.count(seq) > 0; }
  // One past the highest seq stored (0 when empty): where a restarted node
  // continues numbering.
  uint32_t next_seq() const { return index_.empty() ? 0 : index_.rbegin()->first + 1; }
  const JournalRecovery& recovery() const { return recovery_; }
  const std::string& path() const { return path_; }

 private:
  KeyframeJournal(std::string path, int fd, const KeyframeJournalOptions& options);
  Status Recover();

  std::string path_;
  int fd_ = -1;
  KeyframeJournalOptions options_;
  uint64_t end_ = 0;                    // File size = where the next record goes.
  std::map<uint32_t, uint64_t> index_;  // seq -> offset of its record.
  JournalRecovery recovery_;
};

// The record payload of a keyframe and back (exposed for tests and tools).
std::string EncodeJournalPayload(const Keyframe& keyframe);
Result<Keyframe> DecodeJournalPayload(const std::string& payload);

}  // namespace cartomatic::io

#endif  // CARTOMATIC_SHARED_IO_KEYFRAME_JOURNAL_H_
