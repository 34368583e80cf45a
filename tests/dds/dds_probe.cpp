// A separate subscriber/commander process for the DDS tests.
//   dds_probe --cell C --robot R --domain N [--localhost] [--security DIR --identity ID]
//             [--discovery-server S] [--timeout-ms MS] ACTION
// Actions:
//   --states N       receive N state samples                         exit 0 / 11 timeout
//   --ros N          receive N joint_states and tcp_pose samples with the ROS 2 types and
//                    check them against the cell's state samples       exit 0 / 11 / 12 mismatch
//   --override P     send set_override P                               exit 0 ok / 10 writer not
//                    permitted / 11 no reply / 12 other result code
// Exit 3: DDS error creating the participant.
#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <iostream>
#include <map>
#include <mutex>
#include <numbers>

#include "client.h"
#include "convert.h"
#include "krcellPubSubTypes.h"
#include "qos.h"
#include "ros2_mirrorsPubSubTypes.h"

using namespace krcell::dds;
namespace fdds = eprosima::fastdds::dds;
namespace m = krcell::msg;
using JointState = sensor_msgs::msg::dds_::JointState_;
using PoseStamped = geometry_msgs::msg::dds_::PoseStamped_;

namespace {

std::int64_t key(std::int32_t sec, std::uint32_t ns) {
  return static_cast<std::int64_t>(sec) * 1000000000 + ns;
}

// Reads the ROS 2 mirrors and the state topic, matching samples by their time stamp.
struct RosCheck : public fdds::DataReaderListener {
  std::mutex mutex;
  std::condition_variable cv;
  std::map<std::int64_t, m::CellState> states;
  std::map<std::int64_t, JointState> joints;
  std::map<std::int64_t, PoseStamped> poses;
  std::atomic<fdds::DataReader*> state_r{nullptr}, joint_r{nullptr}, pose_r{nullptr};

  // Samples are taken outside the lock (Fast DDS may hold reader locks around this callback).
  void on_data_available(fdds::DataReader* r) override {
    fdds::SampleInfo info;
    constexpr auto kOk = eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK;
    if (r == state_r.load()) {
      m::CellState s;
      while (r->take_next_sample(&s, &info) == kOk)
        if (info.valid_data) add(states, key(s.stamp().sec(), s.stamp().nanosec()), s);
    } else if (r == joint_r.load()) {
      JointState j;
      while (r->take_next_sample(&j, &info) == kOk)
        if (info.valid_data)
          add(joints, key(j.header().stamp().sec(), j.header().stamp().nanosec()), j);
    } else if (r == pose_r.load()) {
      PoseStamped p;
      while (r->take_next_sample(&p, &info) == kOk)
        if (info.valid_data)
          add(poses, key(p.header().stamp().sec(), p.header().stamp().nanosec()), p);
    }
  }
  template <typename T>
  void add(std::map<std::int64_t, T>& into, std::int64_t k, const T& v) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      into[k] = v;
    }
    cv.notify_all();
  }

  // Number of stamps for which state, joint state and pose all arrived.
  int complete() {
    int n = 0;
    for (const auto& [k, s] : states) n += (joints.count(k) && poses.count(k)) ? 1 : 0;
    return n;
  }
};

int run_ros(fdds::DomainParticipant* p, const std::string& cell, const std::string& robot, int n,
            std::chrono::milliseconds timeout) {
  RosCheck rc;
  fdds::TypeSupport st(new m::CellStatePubSubType()),
      jt(new sensor_msgs::msg::dds_::JointState_PubSubType()),
      pt(new geometry_msgs::msg::dds_::PoseStamped_PubSubType());
  register_type(p, st);
  register_type(p, jt);
  register_type(p, pt);
  if (jt.get_type_name() != "sensor_msgs::msg::dds_::JointState_" ||
      pt.get_type_name() != "geometry_msgs::msg::dds_::PoseStamped_") {
    std::cout << "wrong ROS type names " << jt.get_type_name() << " " << pt.get_type_name() << "\n";
    return 12;
  }
  auto* sub = p->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  auto reader = [&](fdds::TypeSupport& t, const std::string& topic, bool best_effort) {
    auto* tp = p->create_topic(topic, t.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::DataReaderQos q = reader_qos(TopicKind::State);
    q.history().depth = 100;
    if (best_effort) q.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;  // ROS sensor QoS
    return sub->create_datareader(tp, q, &rc, fdds::StatusMask::data_available());
  };
  // Readers are created without holding rc.mutex (no lock-order inversion with callbacks).
  rc.state_r = reader(st, topic_name(cell, robot, "state"), false);
  rc.joint_r = reader(jt, ros_topic_name(cell, robot, "joint_states"), false);
  rc.pose_r = reader(pt, ros_topic_name(cell, robot, "tcp_pose"), true);
  std::unique_lock<std::mutex> lock(rc.mutex);
  if (!rc.cv.wait_for(lock, timeout, [&] { return rc.complete() >= n; })) {
    std::cout << "timeout: " << rc.complete() << " complete samples\n";
    lock.unlock();
    for (auto* r : {rc.state_r.load(), rc.joint_r.load(), rc.pose_r.load()})
      r->set_listener(nullptr);
    return 11;
  }
  int bad = 0;
  for (const auto& [k, s] : rc.states) {
    if (!rc.joints.count(k) || !rc.poses.count(k)) continue;
    const JointState& j = rc.joints[k];
    const PoseStamped& ps = rc.poses[k];
    const std::vector<std::string> names = {"A1", "A2", "A3", "A4", "A5", "A6"};
    if (j.name() != names || j.position().size() != 6) ++bad;
    for (std::size_t i = 0; i < 6 && i < j.position().size(); ++i)
      if (std::abs(j.position()[i] - s.axes()[i] * std::numbers::pi / 180.0) > 1e-12) ++bad;
    if (std::abs(ps.pose().position().x() - s.tcp_world().x() / 1000.0) > 1e-12 ||
        std::abs(ps.pose().position().z() - s.tcp_world().z() / 1000.0) > 1e-12)
      ++bad;
    const auto& q = ps.pose().orientation();
    if (std::abs(q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w() - 1.0) > 1e-9) ++bad;
    if (ps.header().frame_id() != "world") ++bad;
  }
  lock.unlock();
  for (auto* r : {rc.state_r.load(), rc.joint_r.load(), rc.pose_r.load()}) r->set_listener(nullptr);
  std::cout << "ros mirrors: " << rc.complete() << " samples, " << bad << " mismatches\n";
  return bad == 0 ? 0 : 12;
}

}  // namespace

int main(int argc, char** argv) {
  ParticipantOptions po;
  po.name = "dds_probe";
  po.identity = "";
  std::string cell = "cell", robot = "robot", action;
  double value = 0;
  int n = 0;
  int timeout_ms = 10000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool v = i + 1 < argc;
    if (a == "--cell" && v)
      cell = argv[++i];
    else if (a == "--robot" && v)
      robot = argv[++i];
    else if (a == "--domain" && v)
      po.domain_id = std::stoi(argv[++i]);
    else if (a == "--localhost")
      po.localhost_only = true;
    else if (a == "--security" && v)
      po.security_dir = argv[++i];
    else if (a == "--identity" && v)
      po.identity = argv[++i];
    else if (a == "--discovery-server" && v)
      po.discovery_server = argv[++i];
    else if (a == "--timeout-ms" && v)
      timeout_ms = std::stoi(argv[++i]);
    else if ((a == "--states" || a == "--ros") && v) {
      action = a;
      n = std::stoi(argv[++i]);
    } else if (a == "--override" && v) {
      action = a;
      value = std::stod(argv[++i]);
    } else {
      std::cerr << "dds_probe: bad argument '" << a << "'\n";
      return 2;
    }
  }
  const auto timeout = std::chrono::milliseconds(timeout_ms);
  fdds::DomainParticipant* p = nullptr;
  int rc = 2;
  try {
    p = create_participant(po);
  } catch (const DdsError& e) {
    std::cerr << "dds_probe: " << e.what() << "\n";
    return 3;
  }
  try {
    if (action == "--ros") {
      rc = run_ros(p, cell, robot, n, timeout);
    } else if (action == "--states") {
      CellClient c(p, cell, robot, "probe-" + std::to_string(getpid()), false);
      const std::uint64_t want = static_cast<std::uint64_t>(n);
      const bool ok = c.wait_states_received(want, timeout);
      std::cout << "states: " << c.states_received() << "\n";
      rc = ok ? 0 : 11;
    } else if (action == "--override") {
      std::unique_ptr<CellClient> c;
      try {
        c = std::make_unique<CellClient>(p, cell, robot, "probe-" + std::to_string(getpid()), true);
      } catch (const DdsError& e) {
        std::cout << "no command writer: " << e.what() << "\n";
        rc = 10;
      }
      if (c) {
        const auto r = c->command(make_request(m::CMD_SET_OVERRIDE, {}, value), timeout);
        if (!r) {
          std::cout << "no reply (request writer matched " << c->request_matches() << ")\n";
          rc = 11;
        } else {
          std::cout << "reply " << to_string(r->code()) << ": " << r->text() << "\n";
          rc = r->code() == m::RESULT_OK ? 0 : 12;
        }
      }
    }
  } catch (const DdsError& e) {
    std::cerr << "dds_probe: " << e.what() << "\n";
    rc = 3;
  }
  delete_participant(p);
  return rc;
}
