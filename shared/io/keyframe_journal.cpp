#include "shared/io/keyframe_journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "shared/core/range_encoding.h"
#include "shared/core/remission.h"

namespace cartomatic::io {
namespace {

constexpr char kFileHeader[8] = {'C', 'K', 'F', 'J', 'R', 'N', 'L', '1'};
constexpr uint32_t kRecordMagic = 0x4A464B43;  // "CKFJ" in little-endian bytes.
constexpr size_t kRecordHeader = 12;           // magic, length, crc.
constexpr size_t kFixedPayload = 4 + 8 + 8 * 8 + 4 * 2 + 4;
constexpr uint32_t kMaxBeams = 1u << 16;                         // Far above a UTM-30LX's 1081.
constexpr uint32_t kMaxPayload = kFixedPayload + 3 * kMaxBeams;  // Ranges and intensities.

std::string Errno(const std::string& what) { return what + ": " + std::strerror(errno); }

template <typename T>
void Put(std::string* out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out->append(bytes, sizeof(T));
}

template <typename T>
T Get(const char* p) {
  T value;
  std::memcpy(&value, p, sizeof(T));
  return value;
}

uint32_t Crc(const char* data, size_t size) {
  return static_cast<uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(data), static_cast<uInt>(size)));
}

// Reads exactly `size` bytes at `offset`; false on a short read (end of file).
Result<bool> ReadAt(int fd, uint64_t offset, char* out, size_t size) {
  size_t done = 0;
  while (done < size) {
    const ssize_t n = pread(fd, out + done, size - done, static_cast<off_t>(offset + done));
    if (n < 0) {
      if (errno == EINTR) continue;
      return UnavailableError(Errno("keyframe journal read"));
    }
    if (n == 0) return false;
    done += static_cast<size_t>(n);
  }
  return true;
}

Status WriteAll(int fd, uint64_t offset, const std::string& bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n =
        pwrite(fd, bytes.data() + done, bytes.size() - done, static_cast<off_t>(offset + done));
    if (n < 0) {
      if (errno == EINTR) continue;
      return UnavailableError(Errno("keyframe journal write"));
    }
    done += static_cast<size_t>(n);
  }
  return Status::Ok();
}

// What one record at an offset turned out to be.
enum class RecordCheck { kGood, kTorn, kCorrupt };
struct Probe {
  RecordCheck check = RecordCheck::kCorrupt;
  uint64_t size = 0;  // Header + payload, when kGood.
  Keyframe keyframe;
};

Result<Probe> ProbeRecord(int fd, uint64_t offset, uint64_t file_size) {
  Probe probe;
  if (file_size - offset < kRecordHeader) {
    probe.check = RecordCheck::kTorn;
    return probe;
  }
  char header[kRecordHeader];
  Result<bool> got = ReadAt(fd, offset, header, kRecordHeader);
  if (!got.ok()) return got.status();
  if (Get<uint32_t>(header) != kRecordMagic) return probe;  // kCorrupt.
  const uint32_t length = Get<uint32_t>(header + 4);
  if (length < kFixedPayload || length > kMaxPayload) return probe;
  if (file_size - offset - kRecordHeader < length) {
    probe.check = RecordCheck::kTorn;
    return probe;
  }
  std::string payload(length, '\0');
  got = ReadAt(fd, offset + kRecordHeader, payload.data(), length);
  if (!got.ok()) return got.status();
  if (Crc(payload.data(), payload.size()) != Get<uint32_t>(header + 8)) return probe;
  Result<Keyframe> keyframe = DecodeJournalPayload(payload);
  if (!keyframe.ok()) return probe;
  probe.check = RecordCheck::kGood;
  probe.size = kRecordHeader + length;
  probe.keyframe = std::move(keyframe).value();
  return probe;
}

}  // namespace

std::string EncodeJournalPayload(const Keyframe& k) {
  const LaserScan& scan = k.scan;
  const double range_max = std::min(scan.range_max, kMaxEncodedRange);
  std::string out;
  out.reserve(kFixedPayload + 3 * scan.ranges.size());
  Put<uint32_t>(&out, k.seq);
  Put<int64_t>(&out, k.stamp.time_since_epoch().count());
  for (double v :
       {k.pose.x(), k.pose.y(), k.pose.theta(), k.sensor_in_robot.x(), k.sensor_in_robot.y(),
        k.sensor_in_robot.theta(), scan.angle_min, scan.angle_increment}) {
    Put<double>(&out, v);
  }
  Put<float>(&out, static_cast<float>(scan.range_min));
  Put<float>(&out, static_cast<float>(range_max));
  Put<uint32_t>(&out, static_cast<uint32_t>(scan.ranges.size()));
  for (float r : scan.ranges) Put<uint16_t>(&out, EncodeRangeMm(r, scan.range_min, range_max));
  // Issue 15 §1: one intensity code per beam after the ranges, when the scan
  // has them (records without stay readable: the payload size tells).
  if (scan.intensities.size() == scan.ranges.size()) {
    for (float i : scan.intensities) Put<uint8_t>(&out, EncodeIntensity(i));
  }
  return out;
}

Result<Keyframe> DecodeJournalPayload(const std::string& payload) {
  if (payload.size() < kFixedPayload) {
    return DataLossError("keyframe record of " + std::to_string(payload.size()) +
                         " bytes, shorter than its fixed part");
  }
  const char* p = payload.data();
  Keyframe k;
  k.seq = Get<uint32_t>(p);
  k.stamp = Time(Duration(Get<int64_t>(p + 4)));
  double v[8];
  for (int i = 0; i < 8; ++i) v[i] = Get<double>(p + 12 + 8 * i);
  const float range_min = Get<float>(p + 76);
  const float range_max = Get<float>(p + 80);
  const uint32_t beams = Get<uint32_t>(p + 84);
  for (double x : v) {
    if (!std::isfinite(x)) return DataLossError("keyframe record has a non-finite number");
  }
  const size_t ranges_end = kFixedPayload + 2 * static_cast<size_t>(beams);
  const bool has_intensities = beams > 0 && payload.size() == ranges_end + beams;
  if (payload.size() != ranges_end && !has_intensities) {
    return DataLossError("keyframe record of " + std::to_string(payload.size()) +
                         " bytes does not hold its " + std::to_string(beams) + " beams");
  }
  k.pose = Pose2(v[0], v[1], v[2]);
  k.sensor_in_robot = Pose2(v[3], v[4], v[5]);
  LaserScan& scan = k.scan;
  scan.stamp = k.stamp;
  scan.angle_min = v[6];
  scan.angle_increment = v[7];
  scan.range_min = range_min;
  scan.range_max = range_max;
  scan.ranges.resize(beams);
  for (uint32_t b = 0; b < beams; ++b) {
    scan.ranges[b] = DecodeRangeMm(Get<uint16_t>(p + kFixedPayload + 2 * b), range_max);
  }
  if (has_intensities) {
    scan.intensities.resize(beams);
    for (uint32_t b = 0; b < beams; ++b) {
      scan.intensities[b] = DecodeIntensity(static_cast<uint8_t>(p[ranges_end + b]));
    }
  }
  return k;
}

Result<std::unique_ptr<KeyframeJournal>> KeyframeJournal::Open(
    const std::string& path, const KeyframeJournalOptions& options) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return UnavailableError(Errno("cannot open keyframe journal " + path));
  std::unique_ptr<KeyframeJournal> j(new KeyframeJournal(path, fd, options));
  if (Status s = j->Recover(); !s.ok()) return s.WithContext(path);
  return j;
}

KeyframeJournal::KeyframeJournal(std::string path, int fd, const KeyframeJournalOptions& options)
    : path_(std::move(path)), fd_(fd), options_(options) {}

KeyframeJournal::~KeyframeJournal() {
  if (fd_ >= 0) ::close(fd_);
}

Status KeyframeJournal::Recover() {
  struct stat st {};
  if (fstat(fd_, &st) != 0) return UnavailableError(Errno("stat"));
  const uint64_t file_size = static_cast<uint64_t>(st.st_size);
  if (file_size == 0) {
    CARTO_RETURN_IF_ERROR(WriteAll(fd_, 0, std::string(kFileHeader, sizeof(kFileHeader))));
    end_ = sizeof(kFileHeader);
    return Status::Ok();
  }
  char header[sizeof(kFileHeader)];
  Result<bool> got = ReadAt(fd_, 0, header, sizeof(header));
  if (!got.ok()) return got.status();
  if (!*got || std::memcmp(header, kFileHeader, sizeof(header)) != 0) {
    return DataLossError("not a keyframe journal (bad file header)");
  }
  uint64_t offset = sizeof(kFileHeader);
  uint64_t good_end = offset;
  while (offset < file_size) {
    Result<Probe> probe = ProbeRecord(fd_, offset, file_size);
    if (!probe.ok()) return probe.status();
    if (probe->check == RecordCheck::kGood) {
      index_[probe->keyframe.seq] = offset;
      offset += probe->size;
      good_end = offset;
      continue;
    }
    // Damaged here: look for the next record that checks out.
    uint64_t next = offset + 1;
    bool found = false;
    for (; next + kRecordHeader <= file_size; ++next) {
      Result<Probe> p = ProbeRecord(fd_, next, file_size);
      if (!p.ok()) return p.status();
      if (p->check == RecordCheck::kGood) {
        found = true;
        break;
      }
    }
    if (!found) break;  // Nothing good after it: the rest is a torn tail.
    ++recovery_.corrupt_records;
    recovery_.corrupt_bytes += next - offset;
    recovery_.detail += (recovery_.detail.empty() ? "" : "; ") +
                        std::string("corrupt record at byte ") + std::to_string(offset) + " (" +
                        std::to_string(next - offset) + " bytes skipped)";
    offset = next;
  }
  recovery_.records = index_.size();
  if (good_end < file_size) {
    recovery_.torn_bytes = file_size - good_end;
    recovery_.detail += (recovery_.detail.empty() ? "" : "; ") + std::string("torn tail at byte ") +
                        std::to_string(good_end) + " (" + std::to_string(recovery_.torn_bytes) +
                        " bytes cut off)";
    if (ftruncate(fd_, static_cast<off_t>(good_end)) != 0) {
      return UnavailableError(Errno("truncating the torn tail"));
    }
  }
  end_ = good_end;
  return Status::Ok();
}

Status KeyframeJournal::Append(const Keyframe& keyframe) {
  if (keyframe.scan.ranges.size() > kMaxBeams) {
    return InvalidArgumentError("keyframe " + std::to_string(keyframe.seq) + " has " +
                                std::to_string(keyframe.scan.ranges.size()) +
                                " beams, more than a journal record holds (" +
                                std::to_string(kMaxBeams) + ")");
  }
  const std::string payload = EncodeJournalPayload(keyframe);
  std::string record;
  record.reserve(kRecordHeader + payload.size());
  Put<uint32_t>(&record, kRecordMagic);
  Put<uint32_t>(&record, static_cast<uint32_t>(payload.size()));
  Put<uint32_t>(&record, Crc(payload.data(), payload.size()));
  record += payload;
  Status s = WriteAll(fd_, end_, record);
  if (s.ok() && options_.sync_each_append && fdatasync(fd_) != 0) {
    s = UnavailableError(Errno("keyframe journal sync"));
  }
  if (!s.ok()) {
    (void)ftruncate(fd_, static_cast<off_t>(end_));  // No half record left behind.
    return s.WithContext(path_);
  }
  index_[keyframe.seq] = end_;
  end_ += record.size();
  return Status::Ok();
}

Result<Keyframe> KeyframeJournal::Read(uint32_t seq) const {
  auto it = index_.find(seq);
  if (it == index_.end()) {
    return NotFoundError("keyframe " + std::to_string(seq) + " is not in " + path_);
  }
  Result<Probe> probe = ProbeRecord(fd_, it->second, end_);
  if (!probe.ok()) return probe.status().WithContext(path_);
  if (probe->check != RecordCheck::kGood || probe->keyframe.seq != seq) {
    return DataLossError("keyframe " + std::to_string(seq) + " in " + path_ +
                         " no longer checks out (byte " + std::to_string(it->second) + ")");
  }
  return std::move(probe->keyframe);
}

}  // namespace cartomatic::io
