// The ROS 2 bridge byte for byte (issue 19 §3). There is no ROS 2 here, so the
// wire format is checked against layouts written in this file from the ROS 2
// message definitions (common_interfaces e1887cca9ef2346ce8c7226e1e3856cecbb33114,
// rcl_interfaces 7f745935bc1588c81cb71bfa9da0deb05da26f5f) with the XCDR1 rules
// (little-endian encapsulation 0x0001; primitives aligned to their size from
// the end of the 4-byte header; strings as uint32 length with the NUL, then
// the bytes and the NUL; sequences as uint32 count, then the elements), and a
// subscriber of the same IDL in this process receives what the
// cartomatic-ros2-bridge process publishes (DDS domain 45).
#include "gcs_server/app/ros2_bridge.h"

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "gcs_server/app/ros2_messages.h"
#include "shared/dds/conversions.h"
#include "shared/dds/entities.h"
#include "shared/process/process_group.h"

namespace cartomatic::gcs {
namespace {

using ::testing::HasSubstr;

// --- The expected layouts, from the message definitions. --------------------
class Cdr {
 public:
  Cdr() : bytes_{0x00, 0x01, 0x00, 0x00} {}  // CDR_LE, options 0.
  template <typename T>
  Cdr& Put(T v) {
    Align(sizeof(T));
    uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));  // The test machine is little-endian (x86-64).
    bytes_.insert(bytes_.end(), raw, raw + sizeof(T));
    return *this;
  }
  Cdr& String(const std::string& s) {
    Put<uint32_t>(static_cast<uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
    return *this;
  }
  template <typename T>
  Cdr& Sequence(const std::vector<T>& v) {
    Put<uint32_t>(static_cast<uint32_t>(v.size()));
    for (T x : v) Put<T>(x);
    return *this;
  }
  // builtin_interfaces/Time, std_msgs/Header, geometry_msgs/Pose.
  Cdr& Time(int32_t sec, uint32_t nanosec) { return Put(sec).Put(nanosec); }
  Cdr& Header(int32_t sec, uint32_t nanosec, const std::string& frame) {
    return Time(sec, nanosec).String(frame);
  }
  Cdr& Pose(double x, double y, double z, double qx, double qy, double qz, double qw) {
    return Put(x).Put(y).Put(z).Put(qx).Put(qy).Put(qz).Put(qw);
  }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  void Align(size_t a) {
    while ((bytes_.size() - 4) % a != 0) bytes_.push_back(0);
  }
  std::vector<uint8_t> bytes_;
};

// A serialised sample equals `expected` but for the padding to a multiple of
// 4 that Cyclone may append (its count in the options' low bits, XTypes 7.6.3.1.2).
void ExpectSameCdr(const std::vector<uint8_t>& actual, const std::vector<uint8_t>& expected) {
  ASSERT_GE(actual.size(), expected.size());
  const size_t pad = actual.size() - expected.size();
  ASSERT_LE(pad, 3u);
  EXPECT_EQ(actual[0], 0x00);
  EXPECT_EQ(actual[1], 0x01) << "not CDR_LE (XCDR1 little-endian)";
  EXPECT_EQ(actual[2], 0x00);
  EXPECT_EQ(actual[3] & 0x03, static_cast<int>(pad));
  for (size_t i = 4; i < expected.size(); ++i) {
    ASSERT_EQ(actual[i], expected[i]) << "byte " << i << " of " << expected.size();
  }
  for (size_t i = expected.size(); i < actual.size(); ++i) EXPECT_EQ(actual[i], 0);
}

// --- DDS helpers. -------------------------------------------------------------
dds::Qos RosDefaultQos(bool transient_local) {  // rclcpp's default / map_server's.
  dds::Qos qos;
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, transient_local ? 1 : 10);
  dds_qset_durability(qos.get(),
                      transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  return qos;
}

struct RosEndpoint {
  dds_entity_t topic = 0;
  dds_entity_t reader = 0;
  dds_entity_t writer = 0;
};

RosEndpoint MakeRosEndpoint(const dds::Participant& p, const dds_topic_descriptor_t* desc,
                            const std::string& name, bool transient_local, bool writer) {
  const dds::Qos qos = RosDefaultQos(transient_local);
  RosEndpoint e;
  e.topic = dds_create_topic(p.handle(), desc, name.c_str(), qos.get(), nullptr);
  CARTO_CHECK(e.topic > 0);
  e.reader = dds_create_reader(p.handle(), e.topic, qos.get(), nullptr);
  CARTO_CHECK(e.reader > 0);
  if (writer) {
    e.writer = dds_create_writer(p.handle(), e.topic, qos.get(), nullptr);
    CARTO_CHECK(e.writer > 0);
  }
  return e;
}

// The serialised bytes of one sample taken from `reader`, if there is one.
std::optional<std::vector<uint8_t>> TakeCdr(dds_entity_t reader) {
  ddsi_serdata* sd = nullptr;
  dds_sample_info_t info;
  const dds_return_t n = dds_takecdr(reader, &sd, 1, &info, DDS_ANY_STATE);
  if (n != 1) return std::nullopt;
  std::vector<uint8_t> out(ddsi_serdata_size(sd));
  ddsi_serdata_to_ser(sd, 0, out.size(), out.data());
  ddsi_serdata_unref(sd);
  if (!info.valid_data) return std::nullopt;
  return out;
}

// Polls `take` until it yields, within a generous cap (a loaded machine).
template <typename F>
auto PollFor(F take, std::chrono::seconds cap = std::chrono::seconds(60)) {
  const auto end = std::chrono::steady_clock::now() + cap;
  auto got = take();
  while (!got && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    got = take();
  }
  return got;
}

LaserScan TestScan() {
  LaserScan s;
  s.stamp = Time(Duration(12345678));  // 12.345678 s.
  s.angle_min = -2.356194490192345;
  s.angle_increment = 0.004363323129985824;
  s.range_min = 0.1;
  s.range_max = 30.0;
  s.ranges = {1.0f, 2.5f, 30.0f, 0.05f, 7.25f};
  s.intensities = {1000.0f, 2000.0f, 0.0f, 0.0f, 3500.0f};
  return s;
}

std::vector<uint8_t> ExpectedScan(const LaserScan& s, const std::string& frame) {
  Cdr c;
  c.Header(12, 345678000, frame)
      .Put(static_cast<float>(s.angle_min))
      .Put(static_cast<float>(s.angle_min + 4 * s.angle_increment))
      .Put(static_cast<float>(s.angle_increment))
      .Put(0.0f)    // time_increment.
      .Put(0.025f)  // scan_time.
      .Put(0.1f)
      .Put(30.0f)
      .Sequence(s.ranges)
      .Sequence(s.intensities);
  return c.bytes();
}

RobotStatus TestStatus(int robot) {
  RobotStatus st;
  st.robot = robot;
  st.stamp = Time(Duration(-1700000));  // -1.7 s = {-2, 3e8}.
  st.pose = Pose2(1.5, -2.25, 0.5);
  return st;
}

std::vector<uint8_t> ExpectedPose(const std::string& frame) {
  Cdr c;
  c.Header(-2, 300000000, frame).Pose(1.5, -2.25, 0.0, 0.0, 0.0, std::sin(0.25), std::cos(0.25));
  return c.bytes();
}

MapTile TestTile(int tx, int ty, uint64_t version, uint8_t fill, uint8_t corner) {
  MapTile t;
  t.key = {tx, ty};
  t.version = version;
  t.resolution = 0.05;
  t.cells.fill(fill);
  t.cells[0] = corner;
  return t;
}

// --- Pure conversions. --------------------------------------------------------
TEST(Ros2Messages, TimeSplitsIntoSecondsAndNanoseconds) {
  RosTime t = ToRosTime(Time(Duration(12345678)));
  EXPECT_EQ(t.sec, 12);
  EXPECT_EQ(t.nanosec, 345678000u);
  t = ToRosTime(Time(Duration(-1700000)));
  EXPECT_EQ(t.sec, -2);
  EXPECT_EQ(t.nanosec, 300000000u);
  EXPECT_EQ(FromRosTime(t), Time(Duration(-1700000)));
  t = ToRosTime(Time(Duration(int64_t{1} << 60)));  // Saturates.
  EXPECT_EQ(t.sec, INT32_MAX);
  EXPECT_EQ(RosRobotTopic(3, "scan"), "rt/robot3/scan");
  EXPECT_EQ(RosRobotFrame(3, "laser"), "robot3/laser");
}

TEST(Ros2Messages, TypeNamesAreRmwCycloneddsNames) {
  EXPECT_STREQ(RosDescriptor<RosLaserScan>()->m_typename, "sensor_msgs::msg::dds_::LaserScan_");
  EXPECT_STREQ(RosDescriptor<RosPoseStamped>()->m_typename,
               "geometry_msgs::msg::dds_::PoseStamped_");
  EXPECT_STREQ(RosDescriptor<RosOccupancyGrid>()->m_typename,
               "nav_msgs::msg::dds_::OccupancyGrid_");
  EXPECT_STREQ(RosDescriptor<RosTfMessage>()->m_typename, "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_STREQ(RosDescriptor<RosClock>()->m_typename, "rosgraph_msgs::msg::dds_::Clock_");
  EXPECT_EQ(RosDescriptor<RosClock>()->m_nkeys, 0u);
  // Keyless, as every ROS 2 message.
  EXPECT_EQ(RosDescriptor<RosLaserScan>()->m_nkeys, 0u);
  EXPECT_EQ(RosDescriptor<RosPoseStamped>()->m_nkeys, 0u);
  EXPECT_EQ(RosDescriptor<RosOccupancyGrid>()->m_nkeys, 0u);
}

TEST(Ros2Messages, MosaicMergesRobotsTilesHighestOccupancyWins) {
  MapMosaic mosaic;
  ASSERT_TRUE(mosaic.Update(1, TestTile(-1, 0, 1, kUnknownCell, 10)).value());
  ASSERT_TRUE(mosaic.Update(2, TestTile(-1, 0, 1, 0, 90)).value());
  ASSERT_TRUE(mosaic.Update(2, TestTile(1, 2, 1, 40, kUnknownCell)).value());
  EXPECT_FALSE(mosaic.Update(2, TestTile(1, 2, 1, 70, 70)).value());  // Not newer.
  MapTile coarse = TestTile(0, 0, 5, 100, 100);
  coarse.level = 1;
  EXPECT_FALSE(mosaic.Update(1, coarse).value());  // Other levels are not drawn.
  MapTile other_res = TestTile(5, 5, 1, 0, 0);
  other_res.resolution = 0.1;
  const Result<bool> bad = mosaic.Update(3, other_res);
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.status().message(), HasSubstr("robot 3 has resolution"));

  RosSample<RosOccupancyGrid> grid = mosaic.ToRosGrid(Time(Duration(2000000)), "map");
  const auto& g = grid.get();
  EXPECT_STREQ(g.header.frame_id, "map");
  EXPECT_EQ(g.header.stamp.sec, 2);
  EXPECT_EQ(g.info.width, 3u * kTileSize);   // Tiles -1..1.
  EXPECT_EQ(g.info.height, 3u * kTileSize);  // Tiles 0..2.
  EXPECT_NEAR(g.info.origin.position.x, -kTileSize * 0.05, 1e-9);
  EXPECT_NEAR(g.info.origin.position.y, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(g.info.origin.orientation.w, 1.0);
  ASSERT_EQ(g.data._length, g.info.width * g.info.height);
  auto cell = [&](size_t x, size_t y) { return g.data._buffer[y * g.info.width + x]; };
  EXPECT_EQ(cell(0, 0), 90);      // max(10, 90).
  EXPECT_EQ(cell(1, 0), 0);       // Unknown by robot 1, free by robot 2.
  EXPECT_EQ(cell(64, 0), -1);     // No tile.
  EXPECT_EQ(cell(128, 128), -1);  // Robot 2's unknown corner.
  EXPECT_EQ(cell(129, 128), 40);
  ASSERT_TRUE(mosaic.Update(2, TestTile(1, 2, 2, 70, 70)).value());  // Newer.
  EXPECT_EQ(mosaic.ToRosGrid(Time(), "map").get().data._buffer[128 * g.info.width + 128], 70);
}

TEST(Ros2Messages, GoalIsValidatedWithClearErrors) {
  RosSample<RosPoseStamped> goal = ToRosPose(TestStatus(1), "map");
  Result<RosGoal> ok = FromRosGoal(goal.get(), "map");
  ASSERT_TRUE(ok.ok()) << ok.status().ToString();
  EXPECT_NEAR(ok->pose.x(), 1.5, 1e-12);
  EXPECT_NEAR(ok->pose.y(), -2.25, 1e-12);
  EXPECT_NEAR(ok->pose.theta(), 0.5, 1e-9);
  EXPECT_EQ(ok->stamp, Time(Duration(-1700000)));

  RosSample<RosPoseStamped> odom = ToRosPose(TestStatus(1), "odom");
  EXPECT_THAT(FromRosGoal(odom.get(), "map").status().message(),
              HasSubstr("frame_id is 'odom', expected 'map'"));
  goal->pose.orientation.w = 2.0;
  EXPECT_THAT(FromRosGoal(goal.get(), "map").status().message(), HasSubstr("unit quaternion"));
  goal->pose.orientation = {std::sin(0.4), 0.0, 0.0, std::cos(0.4)};  // Rolled.
  EXPECT_THAT(FromRosGoal(goal.get(), "map").status().message(), HasSubstr("floor plane"));
  goal->pose.orientation = {0.0, 0.0, 0.0, 1.0};
  goal->pose.position.x = NAN;
  EXPECT_THAT(FromRosGoal(goal.get(), "map").status().message(), HasSubstr("not finite"));
  goal->pose.position.x = 2e5;
  EXPECT_THAT(FromRosGoal(goal.get(), "map").status().message(), HasSubstr("beyond"));
}

TEST(Ros2Bridge, RejectsBadOptions) {
  Ros2BridgeOptions o;
  o.map_period = std::chrono::milliseconds(0);
  EXPECT_THAT(Ros2Bridge::Create(o).status().message(), HasSubstr("map_period"));
  o = {};
  o.max_robots = -1;
  EXPECT_THAT(Ros2Bridge::Create(o).status().message(), HasSubstr("max_robots"));
}

// --- Serialised by Cyclone, compared with the layouts. ------------------------
TEST(Ros2Wire, SamplesSerialiseAsTheMessageDefinitionsLayout) {
  Result<dds::Participant> p = dds::Participant::Create(CARTOMATIC_TEST_DOMAIN);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  const std::string prefix = "rt/wire_test_" + std::to_string(getpid()) + "/";
  {
    RosEndpoint e =
        MakeRosEndpoint(*p, RosDescriptor<RosLaserScan>(), prefix + "scan", false, true);
    RosSample<RosLaserScan> m = ToRosScan(TestScan(), "robot1/laser");
    ASSERT_GE(dds_write(e.writer, &m.get()), 0);
    auto bytes = PollFor([&] { return TakeCdr(e.reader); }, std::chrono::seconds(10));
    ASSERT_TRUE(bytes.has_value());
    ExpectSameCdr(*bytes, ExpectedScan(TestScan(), "robot1/laser"));
  }
  {
    RosEndpoint e =
        MakeRosEndpoint(*p, RosDescriptor<RosPoseStamped>(), prefix + "pose", false, true);
    RosSample<RosPoseStamped> m = ToRosPose(TestStatus(1), "odom");
    ASSERT_GE(dds_write(e.writer, &m.get()), 0);
    auto bytes = PollFor([&] { return TakeCdr(e.reader); }, std::chrono::seconds(10));
    ASSERT_TRUE(bytes.has_value());
    ExpectSameCdr(*bytes, ExpectedPose("odom"));
    // The header takes 8 (stamp) + 4 + 5 ("odom\0") = 17 bytes: the doubles
    // start at 24, XCDR1's 8-byte alignment (XCDR2 aligns them to 4: 20).
    EXPECT_EQ(bytes->size(), 4u + 24u + 7u * 8u);
  }
  {
    RosEndpoint e =
        MakeRosEndpoint(*p, RosDescriptor<RosOccupancyGrid>(), prefix + "map", true, true);
    MapMosaic mosaic;
    ASSERT_TRUE(mosaic.Update(1, TestTile(2, -1, 1, 0, 100)).value());
    RosSample<RosOccupancyGrid> m = mosaic.ToRosGrid(Time(Duration(3500000)), "map");
    ASSERT_GE(dds_write(e.writer, &m.get()), 0);
    auto bytes = PollFor([&] { return TakeCdr(e.reader); }, std::chrono::seconds(10));
    ASSERT_TRUE(bytes.has_value());
    std::vector<int8_t> cells(kTileCells, 0);
    cells[0] = 100;
    Cdr c;
    c.Header(3, 500000000, "map")
        .Time(3, 500000000)
        .Put(0.05f)
        .Put<uint32_t>(64)
        .Put<uint32_t>(64)
        .Pose(2 * 64 * 0.05, -64 * 0.05, 0, 0, 0, 0, 1)
        .Sequence(cells);
    ExpectSameCdr(*bytes, c.bytes());
  }
}

TEST(Ros2Wire, TfMessageSerialisesAsTheMessageDefinitionsLayout) {
  Result<dds::Participant> p = dds::Participant::Create(CARTOMATIC_TEST_DOMAIN);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  RosEndpoint e = MakeRosEndpoint(*p, RosDescriptor<RosTfMessage>(),
                                  "rt/wire_test_" + std::to_string(getpid()) + "/tf", false, true);
  RosSample<RosTfMessage> m =
      ToRosTf({{Time(Duration(1500000)), "map", "robot2/base_link", Pose2(1.0, 2.0, 0.5)},
               {Time(), "robot2/base_link", "robot2/laser", Pose2(0.1, 0.0, 0.0)}});
  ASSERT_GE(dds_write(e.writer, &m.get()), 0);
  auto bytes = PollFor([&] { return TakeCdr(e.reader); }, std::chrono::seconds(10));
  ASSERT_TRUE(bytes.has_value());
  Cdr c;
  c.Put<uint32_t>(2)
      .Header(1, 500000000, "map")
      .String("robot2/base_link")
      .Pose(1.0, 2.0, 0.0, 0.0, 0.0, std::sin(0.25), std::cos(0.25))
      .Header(0, 0, "robot2/base_link")
      .String("robot2/laser")
      .Pose(0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
  ExpectSameCdr(*bytes, c.bytes());
}

// fox6: rosgraph_msgs/Clock is one builtin_interfaces/Time: int32 sec, uint32
// nanosec, 12 bytes with the encapsulation header.
TEST(Ros2Wire, ClockSerialisesAsTheMessageDefinitionsLayout) {
  Result<dds::Participant> p = dds::Participant::Create(CARTOMATIC_TEST_DOMAIN);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  RosEndpoint e =
      MakeRosEndpoint(*p, RosDescriptor<RosClock>(),
                      "rt/wire_test_" + std::to_string(getpid()) + "/clock", false, true);
  const RosClock m = ToRosClock(Time(Duration(-1700000)));  // -1.7 s = {-2, 3e8}.
  ASSERT_GE(dds_write(e.writer, &m), 0);
  auto bytes = PollFor([&] { return TakeCdr(e.reader); }, std::chrono::seconds(10));
  ASSERT_TRUE(bytes.has_value());
  Cdr c;
  c.Put<int32_t>(-2).Put<uint32_t>(300000000);
  ExpectSameCdr(*bytes, c.bytes());
  EXPECT_EQ(bytes->size(), 12u);
}

// --- Across processes: the bridge process and a subscriber of the same IDL. ---
TEST(Ros2Bridge, ProcessPublishesTheFleetAsRos2TopicsAndForwardsGoals) {
  const std::string stats_path =
      ::testing::TempDir() + "ros2_bridge_stats_" + std::to_string(getpid()) + ".json";
  process::ProcessGroup group;
  Result<pid_t> pid = group.Spawn(
      {.name = "bridge",
       .argv = {CARTOMATIC_ROS2_BRIDGE, "--fleet-domain", std::to_string(CARTOMATIC_TEST_DOMAIN),
                "--ros-domain", std::to_string(CARTOMATIC_TEST_DOMAIN), "--ros-network", "loopback",
                "--map-period", "0.2", "--max-robots", "8", "--laser-mount", "0.2,0,0",
                "--stats-json", stats_path}});
  ASSERT_TRUE(pid.ok()) << pid.status().ToString();

  Result<dds::Participant> p = dds::Participant::Create(CARTOMATIC_TEST_DOMAIN);
  ASSERT_TRUE(p.ok()) << p.status().ToString();
  // Robot 1's scans: a topic of their own (shared/dds/topic_names.h).
  auto scan_topic = dds::Topic<cartomatic_msgs_LaserScan>::Create(*p, {}, 1);
  auto state_topic = dds::Topic<cartomatic_msgs_RobotState>::Create(*p);
  auto tile_topic = dds::Topic<cartomatic_msgs_MapTile>::Create(*p);
  auto goal_topic = dds::Topic<cartomatic_msgs_GoalCommand>::Create(*p);
  ASSERT_TRUE(scan_topic.ok() && state_topic.ok() && tile_topic.ok() && goal_topic.ok());
  auto scan_writer = dds::Writer<cartomatic_msgs_LaserScan>::Create(*p, *scan_topic);
  auto state_writer = dds::Writer<cartomatic_msgs_RobotState>::Create(*p, *state_topic);
  auto tile_writer = dds::Writer<cartomatic_msgs_MapTile>::Create(*p, *tile_topic);
  auto goal_reader = dds::Reader<cartomatic_msgs_GoalCommand>::Create(*p, *goal_topic);
  ASSERT_TRUE(scan_writer.ok() && state_writer.ok() && tile_writer.ok() && goal_reader.ok());

  RosEndpoint scan =
      MakeRosEndpoint(*p, RosDescriptor<RosLaserScan>(), "rt/robot1/scan", false, false);
  RosEndpoint pose =
      MakeRosEndpoint(*p, RosDescriptor<RosPoseStamped>(), "rt/robot1/pose", false, false);
  RosEndpoint map = MakeRosEndpoint(*p, RosDescriptor<RosOccupancyGrid>(), "rt/map", true, false);
  RosEndpoint tf_static =
      MakeRosEndpoint(*p, RosDescriptor<RosTfMessage>(), "rt/tf_static", true, false);
  RosEndpoint goal =
      MakeRosEndpoint(*p, RosDescriptor<RosPoseStamped>(), "rt/robot1/goal_pose", false, true);
  RosEndpoint clock = MakeRosEndpoint(*p, RosDescriptor<RosClock>(), "rt/clock", false, false);
  auto sim_clock_topic = dds::Topic<cartomatic_msgs_SimClock>::Create(*p);
  ASSERT_TRUE(sim_clock_topic.ok());
  auto sim_clock_writer = dds::Writer<cartomatic_msgs_SimClock>::Create(*p, *sim_clock_topic);
  ASSERT_TRUE(sim_clock_writer.ok());
  // The simulator's clock at 42.5 s: rt/clock says so (the RobotStates'
  // -1.7 s may come first, before the bridge saw a SimClock, never after).
  dds::Sample<cartomatic_msgs_SimClock> sim_clock_msg =
      dds::ToMessage(dds::SimClockState{Time(Duration(42500000)), 1.0, false});
  Cdr clock_expected;
  clock_expected.Put<int32_t>(42).Put<uint32_t>(500000000);
  bool clock_seen = false;
  int clocks_after = 0;  // rt/clock samples after 42.5 s was seen: none is earlier.

  dds::Sample<cartomatic_msgs_LaserScan> scan_msg = dds::ToMessage(1, TestScan());
  dds::Sample<cartomatic_msgs_RobotState> state_msg = dds::ToMessage(TestStatus(1));
  dds::Sample<cartomatic_msgs_MapTile> tile_msg =
      dds::ToMessage(1, TestTile(2, -1, 1, 0, 100), dds::TileEncoding::kZlib);
  ASSERT_TRUE(tile_writer->Write(tile_msg).ok());  // Transient-local: written once.

  // The fleet keeps publishing (as it does); the ROS side takes what arrives.
  std::optional<std::vector<uint8_t>> scan_bytes, pose_bytes, map_bytes, static_bytes;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while ((!scan_bytes || !pose_bytes || !map_bytes || !static_bytes || !clock_seen) &&
         std::chrono::steady_clock::now() < end) {
    ASSERT_TRUE(scan_writer->Write(scan_msg).ok());
    ASSERT_TRUE(state_writer->Write(state_msg).ok());
    ASSERT_TRUE(sim_clock_writer->Write(sim_clock_msg).ok());
    while (auto clock_bytes = TakeCdr(clock.reader)) {
      if (clock_seen) ++clocks_after;
      if (*clock_bytes == clock_expected.bytes()) clock_seen = true;
    }
    if (!scan_bytes) scan_bytes = TakeCdr(scan.reader);
    if (!pose_bytes) pose_bytes = TakeCdr(pose.reader);
    if (!map_bytes) map_bytes = TakeCdr(map.reader);
    if (!static_bytes) static_bytes = TakeCdr(tf_static.reader);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(scan_bytes.has_value()) << "no rt/robot1/scan within 60 s";
  ASSERT_TRUE(pose_bytes.has_value()) << "no rt/robot1/pose within 60 s";
  ASSERT_TRUE(map_bytes.has_value()) << "no rt/map within 60 s";
  ASSERT_TRUE(static_bytes.has_value()) << "no rt/tf_static within 60 s";
  ASSERT_TRUE(clock_seen) << "no rt/clock of the SimClock's 42.5 s within 60 s";
  // Written when it advances only: the same 42.5 s again is not re-sent.
  EXPECT_EQ(clocks_after, 0);
  Cdr mount;  // --laser-mount 0.2,0,0 above.
  mount.Put<uint32_t>(1)
      .Header(0, 0, "robot1/base_link")
      .String("robot1/laser")
      .Pose(0.2, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
  ExpectSameCdr(*static_bytes, mount.bytes());
  ExpectSameCdr(*scan_bytes, ExpectedScan(TestScan(), "robot1/laser"));
  ExpectSameCdr(*pose_bytes, ExpectedPose("map"));
  ASSERT_GT(map_bytes->size(), 4u + 96u);
  // The grid's metadata after the header (8 + 4 + 4 "map\0") and the load
  // time (8): resolution, one tile's width and height.
  Cdr meta;
  meta.Put<float>(0.05f).Put<uint32_t>(64).Put<uint32_t>(64);
  EXPECT_TRUE(
      std::equal(meta.bytes().begin() + 4, meta.bytes().end(), map_bytes->begin() + 4 + 24));

  // A goal from the ROS side reaches the fleet as a GoalCommand; a goal in
  // another frame is rejected (and counted).
  // The bridge's goal reader exists since it saw robot 1; wait until ours
  // matched it, so that the one bad goal is not written before anyone reads.
  const bool matched = PollFor([&]() -> bool {
    dds_publication_matched_status_t st{};
    return dds_get_publication_matched_status(goal.writer, &st) >= 0 && st.current_count > 0;
  });
  ASSERT_TRUE(matched) << "rt/robot1/goal_pose matched no reader within 60 s";
  RosSample<RosPoseStamped> bad = ToRosPose(TestStatus(1), "odom");
  ASSERT_GE(dds_write(goal.writer, &bad.get()), 0);
  RosSample<RosPoseStamped> good = ToRosPose(TestStatus(1), "map");
  good->pose.position.x = 4.0;
  std::optional<cartomatic_msgs_GoalCommand> forwarded;
  const auto goal_end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!forwarded && std::chrono::steady_clock::now() < goal_end) {
    ASSERT_GE(dds_write(goal.writer, &good.get()), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    auto taken = goal_reader->Take();
    ASSERT_TRUE(taken.ok());
    for (size_t i = 0; i < taken->size(); ++i) {
      if (taken->info(i).valid_data) forwarded = taken->data(i);
    }
  }
  ASSERT_TRUE(forwarded.has_value()) << "no GoalCommand within 60 s";
  EXPECT_EQ(forwarded->robot_id, 1);
  EXPECT_DOUBLE_EQ(forwarded->x, 4.0);
  EXPECT_DOUBLE_EQ(forwarded->y, -2.25);
  EXPECT_NEAR(forwarded->theta, 0.5, 1e-9);
  EXPECT_EQ(forwarded->stamp, -1700000);

  ASSERT_TRUE(group.Kill("bridge", SIGTERM).ok());
  std::optional<process::ChildExit> exit = group.WaitAny(std::chrono::seconds(30));
  ASSERT_TRUE(exit.has_value());
  EXPECT_TRUE(exit->clean()) << exit->ToString();
  std::ifstream in(stats_path);
  ASSERT_TRUE(in.good()) << stats_path;
  const nlohmann::json stats = nlohmann::json::parse(in);
  EXPECT_GE(stats["goals_forwarded"].get<int>(), 1);
  EXPECT_GE(stats["goals_rejected"].get<int>(), 1);
  EXPECT_THAT(stats["last_goal_error"].get<std::string>(), HasSubstr("'odom'"));
  EXPECT_GE(stats["topics"]["rt/robot1/scan"]["samples"].get<int>(), 1);
  EXPECT_EQ(stats["topics"]["rt/robot1/scan"]["bytes"].get<size_t>() /
                stats["topics"]["rt/robot1/scan"]["samples"].get<size_t>(),
            ExpectedScan(TestScan(), "robot1/laser").size());
  EXPECT_GE(stats["topics"]["rt/clock"]["samples"].get<int>(), 1);
  EXPECT_EQ(stats["topics"]["rt/clock"]["bytes"].get<size_t>() /
                stats["topics"]["rt/clock"]["samples"].get<size_t>(),
            12u);
  std::remove(stats_path.c_str());
}

}  // namespace
}  // namespace cartomatic::gcs
