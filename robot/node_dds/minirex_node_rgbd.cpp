// MinirexNode's RGB-D and object data out (issue 14 §4, issue 16 §4): the
// decimated RGB-D keyframes and the detections as they are made, with their
// bandwidth, and the end-of-run upload of the full-resolution keyframes.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <deque>
#include <utility>

#include "robot/node_dds/minirex_node.h"
#include "shared/dds/object_conversions.h"
#include "shared/dds/rgbd_keyframe_conversions.h"
#include "shared/dds/topic_traits.h"

namespace cartomatic::node_dds {
namespace {

// The bytes sent within the second before `now`, the older entries dropped.
int64_t BytesInLastSecond(std::deque<std::pair<Time, int64_t>>* window, Time now) {
  while (!window->empty() && now - window->front().first >= std::chrono::seconds(1)) {
    window->pop_front();
  }
  int64_t bytes = 0;
  for (const auto& [stamp, size] : *window) bytes += size;
  return bytes;
}

}  // namespace

void MinirexNode::PublishRgbdKeyframes(Time now) {
  // The detector runs inside TakeRgbdKeyframes (robot_node.h): its CPU time
  // per frame, on this thread (not the machine's load), for stats.json.
  const auto thread_cpu_s = [] {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  };
  const uint64_t frames_before = node_.object_stats().frames;
  const double cpu_before = thread_cpu_s();
  std::vector<RgbdKeyframe> keyframes = node_.TakeRgbdKeyframes();
  if (const uint64_t ran = node_.object_stats().frames - frames_before; ran > 0) {
    objects_frames_ += static_cast<int64_t>(ran);
    objects_cpu_s_ += thread_cpu_s() - cpu_before;
  }
  for (RgbdKeyframe& keyframe : keyframes) {
    keyframe.lidar_keyframe_seq += seq_base_;  // The numbering the station knows.
    dds::Sample<cartomatic_msgs_RgbdKeyframe> sample = dds::ToMessage(options_.robot, keyframe);
    const int64_t size = static_cast<int64_t>(
        dds::TopicTraits<cartomatic_msgs_RgbdKeyframe>::WireSize(sample.get()));
    if (!endpoints_->writer<cartomatic_msgs_RgbdKeyframe>().Write(std::move(sample)).ok()) {
      ++write_errors_;
      continue;
    }
    ++rgbd_sent_;
    rgbd_bytes_ += size;
    rgbd_window_.emplace_back(now, size);
  }
  rgbd_peak_bytes_per_s_ = std::max(rgbd_peak_bytes_per_s_, BytesInLastSecond(&rgbd_window_, now));
}

void MinirexNode::PublishObjectDetections(Time now) {
  for (ObjectDetection& detection : node_.TakeObjectDetections()) {
    detection.lidar_keyframe_seq += seq_base_;  // The numbering the station knows.
    dds::Sample<cartomatic_msgs_ObjectDetection> sample = dds::ToMessage(options_.robot, detection);
    const int64_t size = static_cast<int64_t>(
        dds::TopicTraits<cartomatic_msgs_ObjectDetection>::WireSize(sample.get()));
    const bool crop = sample->crop_encoding != cartomatic_msgs_RGBD_ENCODING_NONE;
    if (!endpoints_->writer<cartomatic_msgs_ObjectDetection>().Write(std::move(sample)).ok()) {
      ++write_errors_;
      continue;
    }
    ++objects_sent_;
    objects_crops_sent_ += crop ? 1 : 0;
    objects_bytes_ += size;
    objects_window_.emplace_back(now, size);
  }
  objects_peak_bytes_per_s_ =
      std::max(objects_peak_bytes_per_s_, BytesInLastSecond(&objects_window_, now));
}

// Issue 14 §4: the end-of-run flush of the full-resolution RGB-D keyframes,
// on wall time (the simulator's clock may have stopped) at the journal's
// byte rate; the station replaces each decimated keyframe with its copy.
void MinirexNode::PumpRgbdUpload() {
  if (RadioOff()) return;
  const Time now(
      std::chrono::duration_cast<Duration>(std::chrono::steady_clock::now().time_since_epoch()));
  for (RgbdKeyframe& keyframe : node_.TakeRgbdUpload(now)) {
    keyframe.lidar_keyframe_seq += seq_base_;  // The numbering the station knows.
    dds::Sample<cartomatic_msgs_RgbdKeyframe> sample = dds::ToMessage(options_.robot, keyframe);
    const int64_t size = static_cast<int64_t>(
        dds::TopicTraits<cartomatic_msgs_RgbdKeyframe>::WireSize(sample.get()));
    if (!endpoints_->writer<cartomatic_msgs_RgbdKeyframe>().Write(std::move(sample)).ok()) {
      ++write_errors_;
      continue;
    }
    ++rgbd_flushed_;
    rgbd_flushed_bytes_ += size;
  }
}

}  // namespace cartomatic::node_dds
