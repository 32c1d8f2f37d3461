// The plant server serves one client: the session belongs to the sender of the first kStart
// (its address and port). A stranger on the loopback — another local process — can neither stop
// the session, reset the plant, drive it nor read its state: its datagrams are ignored, counted,
// and the client's session runs exactly as without it. Before the session a stray kStop does not
// end the server, and a stranger's traffic does not keep a silent session alive.

#include <arpa/inet.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <thread>
#include <vector>

#include "cadapt/config/factory.hpp"
#include "cadapt/io/csv_log.hpp"
#include "cadapt/io/metrics_json.hpp"
#include "cadapt/rt/hardware.hpp"

namespace cadapt {
namespace {

// A raw UDP socket on an ephemeral loopback port that speaks the protocol.
class Stranger {
 public:
  explicit Stranger(int server_port) {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    to_.sin_family = AF_INET;
    to_.sin_port = htons(static_cast<std::uint16_t>(server_port));
    to_.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  }
  ~Stranger() { ::close(fd_); }
  // Sends one packet of `type` (2 joints); a command carries the full torques (200, 30) N·m.
  void send(udp::PacketType type, std::uint32_t sequence) {
    udp::Packet p;
    p.type = type;
    p.sequence = sequence;
    p.joints = 2;
    p.count = type == udp::PacketType::kCommand ? 2 : 0;
    p.values[0] = 200.0;
    p.values[1] = 30.0;
    std::uint8_t buf[udp::kMaxPacketSize];
    const std::size_t size = udp::encode(p, buf);
    if (::sendto(fd_, buf, size, 0, reinterpret_cast<const sockaddr*>(&to_), sizeof(to_)) ==
        static_cast<ssize_t>(size)) {
      ++sent;
    }
  }
  // Datagrams that reached the stranger (the server must answer none).
  long received() {
    long n = 0;
    std::uint8_t buf[udp::kMaxPacketSize + 64];
    pollfd p{fd_, POLLIN, 0};
    while (::poll(&p, 1, 50) > 0 && ::recv(fd_, buf, sizeof(buf), MSG_DONTWAIT) >= 0) ++n;
    return n;
  }
  long sent = 0;

 private:
  int fd_ = -1;
  sockaddr_in to_{};
};

struct Session {
  std::vector<double> states;  // q, q̇ of every reply, in order
  PlantServerReport report;
  long stranger_sent = 0, stranger_received = 0;
};

// The client's session: start, 300 commands (a PD law on the state received, so that a plant
// reset or a foreign torque would change every later state), stop. With `stranger`, a foreign
// socket sends a kStop before the session and then, between the client's packets, a kStart, a
// kStop and full-torque commands in turn.
Session run_session(bool stranger) {
  Config cfg = load_config();
  Scenario sc = build_scenario(cfg);
  PlantServerOptions po;
  po.port = 0;
  po.idle_timeout = 5.0;
  UdpPlantServer server(*sc.plant, cfg.plant.initial_q, cfg.plant.initial_dq,
                        cfg.simulation.sample_time, cfg.simulation.substeps, po);
  Session s;
  std::atomic<bool> give_up{false};  // ends the server if the client is not served
  std::thread serving([&] { s.report = server.serve(&give_up); });
  Stranger other(server.port());
  if (stranger) other.send(udp::PacketType::kStop, 1);  // before any session: must not end it
  UdpOptions uo;
  uo.port = server.port();
  uo.timeout = 2.0;  // patient: this test is about who is served, not about timing
  UdpHardware client(2, uo);
  Vec q(2), dq(2), tau(2);
  try {
    client.start(q, dq);
  } catch (const std::runtime_error& e) {
    ADD_FAILURE() << "the server did not answer the client's start: " << e.what();
    give_up = true;
    serving.join();
    return s;
  }
  for (int k = 1; k <= 300; ++k) {
    tau = -50.0 * (q - Eigen::Vector2d(0.5, -0.5)) - 5.0 * dq;
    client.write(tau);
    if (stranger) {
      const udp::PacketType t[] = {udp::PacketType::kStart, udp::PacketType::kStop,
                                   udp::PacketType::kCommand};
      other.send(t[k % 3], static_cast<std::uint32_t>(k));
    }
    if (!client.read(q, dq)) {
      ADD_FAILURE() << "no reply to command " << k;
      give_up = true;
      break;
    }
    s.states.insert(s.states.end(), {q[0], q[1], dq[0], dq[1]});
  }
  client.stop();
  serving.join();
  s.stranger_sent = other.sent;
  s.stranger_received = other.received();
  return s;
}

TEST(PlantServer, AStrangerChangesNothingAndIsCounted) {
  const Session alone = run_session(false);
  const Session with = run_session(true);
  ASSERT_EQ(with.stranger_sent, 301);
  // The client's session, unchanged: every state bit for bit, to the end, ended by its stop.
  EXPECT_EQ(with.states, alone.states);
  EXPECT_EQ(with.report.end_reason, "stop");
  EXPECT_EQ(with.report.commands, 300);
  EXPECT_EQ(with.report.commands, alone.report.commands);
  // The 300 datagrams sent during the session are ignored and counted; the stray kStop before
  // it is refused as out of order; the stranger never hears from the server.
  EXPECT_EQ(with.report.foreign, 300);
  EXPECT_EQ(alone.report.foreign, 0);
  EXPECT_EQ(with.report.counters.out_of_order, 1);
  EXPECT_EQ(with.report.counters.accepted, alone.report.counters.accepted);
  EXPECT_EQ(with.stranger_received, 0);
  EXPECT_EQ(with.report.client.rfind("127.0.0.1:", 0), 0u) << with.report.client;
}

TEST(PlantServer, AStrangersTrafficDoesNotKeepASilentSessionAlive) {
  // The client starts a session and falls silent; a stranger keeps sending for far longer than
  // the idle timeout. The server ends the session as idle while the stranger is still sending.
  Config cfg = load_config();
  Scenario sc = build_scenario(cfg);
  PlantServerOptions po;
  po.port = 0;
  po.idle_timeout = 0.3;
  UdpPlantServer server(*sc.plant, cfg.plant.initial_q, cfg.plant.initial_dq,
                        cfg.simulation.sample_time, cfg.simulation.substeps, po);
  std::atomic<bool> ended{false};
  PlantServerReport rep;
  std::thread serving([&] {
    rep = server.serve();
    ended = true;
  });
  UdpOptions uo;
  uo.port = server.port();
  UdpHardware client(2, uo);
  Vec q(2), dq(2);
  client.start(q, dq);
  Stranger other(server.port());
  bool ended_while_sending = false;
  for (int i = 0; i < 300 && !ended_while_sending; ++i) {  // up to 6 s, 20 times the timeout
    other.send(udp::PacketType::kCommand, static_cast<std::uint32_t>(i + 1));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ended_while_sending = ended;
  }
  serving.join();
  EXPECT_TRUE(ended_while_sending);
  EXPECT_EQ(rep.end_reason, "idle");
  EXPECT_GT(rep.foreign, 0);
  EXPECT_EQ(rep.commands, 0);
}

// The two sides model arms of different sizes: a plant server for the twin (2 joints) and a
// client for the Panda (7) — both refuse, naming both numbers, and the twin is never driven.
TEST(PlantServer, AClientForAnotherNumberOfJointsIsRefusedOnBothSides) {
  Config cfg = load_config();
  Scenario sc = build_scenario(cfg);
  PlantServerOptions po;
  po.port = 0;
  UdpPlantServer server(*sc.plant, cfg.plant.initial_q, cfg.plant.initial_dq,
                        cfg.simulation.sample_time, cfg.simulation.substeps, po);
  PlantServerReport rep;
  std::thread serving([&] { rep = server.serve(); });
  UdpOptions uo;
  uo.port = server.port();
  UdpHardware client(7, uo);
  Vec q(7), dq(7);
  std::string error;
  try {
    client.start(q, dq);
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  serving.join();
  EXPECT_NE(error.find(fmt::format("udp: the peer at 127.0.0.1:{} serves an arm of 2 joints, "
                                   "this configuration's arm has 7",
                                   server.port())),
            std::string::npos)
      << error;
  EXPECT_EQ(rep.end_reason, "joint_mismatch");
  EXPECT_EQ(rep.requested_joints, 7);
  EXPECT_EQ(rep.commands, 0);
  EXPECT_EQ(rep.counters.accepted, 0);
  EXPECT_EQ(rep.counters.malformed, 1);
  EXPECT_EQ(client.counters().accepted, 0);
  EXPECT_EQ(client.counters().malformed, 1);  // the server's answer, for 2 joints
}

// Every wait of the UDP client and of the server ends within kWakeSlice of a stop request, however
// long its timeout: a silent peer (a socket that never answers) and waits of an hour. The guards
// below are against a hang, not timing checks: without the stop each call would wait an hour.
class SilentPeer {
 public:
  SilentPeer() {
    fd_ = ::socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof(a));
    socklen_t len = sizeof(a);
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port = ntohs(a.sin_port);
  }
  ~SilentPeer() { ::close(fd_); }
  int port = 0;

 private:
  int fd_ = -1;
};

// Sets `flag` 50 ms from now, in a thread joined at the end of the scope.
struct SetLater {
  explicit SetLater(std::atomic<bool>& flag)
      : t([&flag] {
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
          flag = true;
        }) {}
  ~SetLater() { t.join(); }
  std::thread t;
};

constexpr auto kHangGuard = std::chrono::minutes(10);

TEST(UdpWaits, AStopRequestEndsTheWaitForTheFirstAnswer) {
  SilentPeer peer;
  std::atomic<bool> stop{false};
  UdpOptions uo;
  uo.port = peer.port;
  uo.start_timeout = 3600.0;
  uo.stop = &stop;
  UdpHardware client(2, uo);
  Vec q(2), dq(2);
  const auto t0 = std::chrono::steady_clock::now();
  {
    SetLater later(stop);
    EXPECT_THROW(client.start(q, dq), StartInterrupted);
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, kHangGuard);
}

TEST(UdpWaits, AStopRequestEndsTheWaitForAReply) {
  Config cfg = load_config();
  Scenario sc = build_scenario(cfg);
  PlantServerOptions po;
  po.port = 0;
  UdpPlantServer server(*sc.plant, cfg.plant.initial_q, cfg.plant.initial_dq,
                        cfg.simulation.sample_time, cfg.simulation.substeps, po);
  std::atomic<bool> server_stop{false};
  PlantServerReport rep;
  std::thread serving([&] { rep = server.serve(&server_stop); });
  std::atomic<bool> stop{false};
  UdpOptions uo;
  uo.port = server.port();
  uo.timeout = 3600.0;
  uo.stop = &stop;
  UdpHardware client(2, uo);
  Vec q(2), dq(2);
  client.start(q, dq);
  server_stop = true;  // the server ends (a frozen or dead peer): no reply will come
  serving.join();
  EXPECT_EQ(rep.end_reason, "signal");
  client.write(Vec::Zero(2));
  const auto t0 = std::chrono::steady_clock::now();
  {
    SetLater later(stop);
    EXPECT_FALSE(client.read(q, dq));
  }
  EXPECT_LT(std::chrono::steady_clock::now() - t0, kHangGuard);
}

TEST(UdpWaits, AStopRequestEndsTheServersWait) {
  Config cfg = load_config();
  Scenario sc = build_scenario(cfg);
  PlantServerOptions po;
  po.port = 0;
  po.idle_timeout = PlantServerOptions::kMaxIdle;  // a day
  UdpPlantServer server(*sc.plant, cfg.plant.initial_q, cfg.plant.initial_dq,
                        cfg.simulation.sample_time, cfg.simulation.substeps, po);
  std::atomic<bool> stop{false};
  const auto t0 = std::chrono::steady_clock::now();
  PlantServerReport rep;
  {
    SetLater later(stop);
    rep = server.serve(&stop);
  }
  EXPECT_EQ(rep.end_reason, "signal");
  EXPECT_LT(std::chrono::steady_clock::now() - t0, kHangGuard);
}

// The loop over UDP is the offline loop, whatever the machine's load: with a patient client (a
// library-level timeout far beyond the period; a late reply makes the period overrun instead of
// being missed) no reply is missed, so the result equals simulate's bit for bit. The two-process
// test (hil_test.cpp) checks the command line around the same loop.
TEST(UdpLoop, APatientClientOnTheServedTwinEqualsTheOfflineSimulation) {
  Config cfg = load_config();
  cfg.simulation.duration = 1.0;
  Scenario sc = build_scenario(cfg);
  Scenario twin = build_scenario(cfg);
  PlantServerOptions po;
  po.port = 0;
  po.idle_timeout = 60.0;
  UdpPlantServer server(*twin.plant, cfg.plant.initial_q, cfg.plant.initial_dq,
                        cfg.simulation.sample_time, cfg.simulation.substeps, po);
  PlantServerReport rep;
  std::thread serving([&] { rep = server.serve(); });
  UdpOptions uo;
  uo.port = server.port();
  uo.timeout = 60.0;
  UdpHardware client(2, uo);
  HardwareRunOptions o;
  o.realtime.period = cfg.simulation.sample_time;
  o.duration = cfg.simulation.duration;
  o.safety = safety_limits(cfg);
  MemoryLog log;
  const HardwareRunResult r = run_on_hardware(sc, client, o, &log);
  serving.join();
  EXPECT_EQ(r.metrics.status, "completed") << r.stop_detail;
  EXPECT_EQ(r.missed_replies, 0);
  EXPECT_EQ(rep.end_reason, "stop");
  EXPECT_EQ(rep.commands, 1001);  // one per period, the last one's answer unread
  const Metrics offline = simulate(cfg);
  EXPECT_EQ(r.metrics.rms_error, offline.rms_error);
  EXPECT_EQ(r.metrics.theta_final, offline.theta_final);
  EXPECT_EQ(r.metrics.max_abs_tau, offline.max_abs_tau);
  EXPECT_EQ(log.rows().size(), 1001u);
}

}  // namespace
}  // namespace cadapt
