#pragma once
/// @file hardware.hpp
/// Running the paper's controller on an arm: the hardware interface (read joint positions, write
/// joint torques, start/stop), its UDP implementation and the simulated twin served over UDP, and
/// the real-time run loop with the safety supervisor (docs/hardware.md).

#include <atomic>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "cadapt/rt/realtime.hpp"
#include "cadapt/rt/udp_protocol.hpp"
#include "cadapt/safety/supervisor.hpp"
#include "cadapt/sim/closed_loop.hpp"

namespace cadapt {

/// An arm (or a remote simulator) seen by the control loop. Lifecycle: `start` (not real-time)
/// → `read` / `write` once per period (real-time safe) → `stop` (not real-time).
class HardwareInterface {
 public:
  virtual ~HardwareInterface() = default;
  /// Number of joints n.
  virtual int num_joints() const = 0;
  /// Short name ("udp", "comedi").
  virtual std::string name() const = 0;
  /// Whether `read` delivers joint velocities (otherwise they are estimated from positions).
  virtual bool provides_velocity() const = 0;
  /// Connects and brings the arm to a defined state (zero torque); writes the initial positions
  /// q0 (n) [rad] and velocities dq0 (n) [rad/s] (zeros if not measured). Throws
  /// std::runtime_error if the arm does not answer.
  virtual void start(VecRef q0, VecRef dq0) = 0;
  /// Reads the joint positions q (n) [rad] (and velocities dq (n) [rad/s] if provided) at the
  /// start of the current period. Returns false if no fresh data arrived in time (q, dq then keep
  /// their previous values). Real-time safe.
  virtual bool read(VecRef q, VecRef dq) = 0;
  /// Sends the joint torques τ (n) [N·m] for the current period. Returns false on failure.
  /// Real-time safe.
  virtual bool write(const VecCRef& tau) = 0;
  /// Commands zero torque and releases the arm. Never throws.
  virtual void stop() = 0;
};

/// Settings of the UDP client (`hardware.udp.*`).
struct UdpOptions {
  std::string host = "127.0.0.1";  ///< Address of the robot or simulator (IPv4, dotted decimal).
  int port = 47000;                ///< Its UDP port.
  /// Longest wait for a reply at the start of a period [s], > 0 (the configuration bounds it by
  /// realtime.period; here at most kMaxWait).
  double timeout = 5e-4;
  double start_timeout = 2.0;  ///< Longest wait for the answer to kStart [s], (0, kMaxWait].
  /// Once true (e.g. set by SIGINT), every wait ends within kWakeSlice: `read` returns false and
  /// `start` throws StartInterrupted. Null: waits run to their timeout.
  const std::atomic<bool>* stop = nullptr;
  /// Longest timeout accepted [s] (one hour: a wait in nanoseconds stays representable).
  static constexpr double kMaxWait = 3600.0;
};

/// `start` gave up because the stop flag was set (a signal), not because the peer is silent.
struct StartInterrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The UDP hardware interface (client side of udp_protocol.hpp): each period's command kCommand
/// (sequence k) is answered by the state kState with the same sequence, read at the start of the
/// next period. A peer that answers kStart with the state of another number of joints is refused:
/// `start` throws, naming both numbers.
class UdpHardware final : public HardwareInterface {
 public:
  /// `n` joints. Throws std::invalid_argument for a host that is not a dotted-decimal IPv4
  /// address, a port outside 1..65535 or a timeout outside (0, kMaxWait]; std::runtime_error if
  /// the socket cannot be created or connected.
  UdpHardware(int n, UdpOptions options);
  ~UdpHardware() override;
  UdpHardware(const UdpHardware&) = delete;
  UdpHardware& operator=(const UdpHardware&) = delete;
  int num_joints() const override { return n_; }
  std::string name() const override { return "udp"; }
  bool provides_velocity() const override { return true; }
  void start(VecRef q0, VecRef dq0) override;
  bool read(VecRef q, VecRef dq) override;
  bool write(const VecCRef& tau) override;
  void stop() override;
  /// Counts of the replies received.
  const udp::ProtocolCounters& counters() const { return filter_.counters(); }

 private:
  bool receive(std::int64_t deadline_ns, VecRef q, VecRef dq);
  int n_;
  int peer_joints_ = 0;  // joints of a reply in sequence for another n (0: none seen)
  UdpOptions opt_;
  int fd_ = -1;
  std::uint32_t seq_ = 0;  // sequence of the last packet sent
  udp::PacketFilter filter_;
  std::int64_t t0_ns_ = 0;
};

/// Settings of the plant server.
struct PlantServerOptions {
  int port = 47000;  ///< UDP port on 127.0.0.1; 0 picks a free one (see `port()`).
  /// Ends the session when nothing arrives for this long [s], in (0, kMaxIdle].
  double idle_timeout = 5.0;
  /// Longest idle timeout [s] (a day).
  static constexpr double kMaxIdle = 86400.0;
};

/// How a plant-server session ended.
struct PlantServerReport {
  long commands = 0;               ///< Commands applied.
  udp::ProtocolCounters counters;  ///< The session's datagrams (its client's) by outcome.
  long foreign = 0;                ///< Datagrams from other senders, ignored.
  std::string client;              ///< "address:port" of the session's client ("" if none).
  std::string end_reason;          ///< "stop", "idle", "signal" or "joint_mismatch".
  /// With "joint_mismatch": the joints of the kStart refused (the plant has another number).
  int requested_joints = 0;
};

/// Serves a simulated plant over udp_protocol.hpp on loopback, one session per server: the first
/// valid kStart opens the session and binds it to its sender (IPv4 address and UDP port); from
/// then on only that client is served — kStart resets the plant to (q0, dq0), each in-sequence
/// kCommand holds its torque for one period (`substeps` RK4 steps) and is answered with the new
/// state, kStop ends the session — and every datagram from any other sender is ignored (no
/// reply, nothing applied) and counted in `foreign`. The twin therefore advances in real time
/// exactly as fast as the client's 1 kHz clock sends commands, and no other local process can
/// stop, reset, drive or read it. Datagrams other than kStart before the session are refused
/// (out of order). A well-formed kStart for another number of joints than the plant's ends the
/// server ("joint_mismatch", `requested_joints`) after answering it with the plant's state, so
/// that the client too can tell the user both numbers.
class UdpPlantServer {
 public:
  /// Binds 127.0.0.1:options.port. Throws std::invalid_argument for an idle timeout outside
  /// (0, kMaxIdle] or a port outside 0..65535, std::runtime_error if it cannot bind.
  UdpPlantServer(Plant& plant, Vec q0, Vec dq0, double period, int substeps,
                 PlantServerOptions options);
  ~UdpPlantServer();
  UdpPlantServer(const UdpPlantServer&) = delete;
  UdpPlantServer& operator=(const UdpPlantServer&) = delete;
  /// The bound port.
  int port() const { return port_; }
  /// Serves until the client's kStop, `options.idle_timeout` without a datagram from the client
  /// (before the session: from anyone who opens one), or `*stop` (seen within kWakeSlice).
  PlantServerReport serve(const std::atomic<bool>* stop = nullptr);

 private:
  Plant& plant_;
  Vec q0_, dq0_, tau_;
  double period_;
  int substeps_;
  PlantServerOptions opt_;
  int fd_ = -1, port_ = 0;
};

/// Counts one decode outcome.
void count(udp::ProtocolCounters& c, udp::DecodeStatus s);

/// Settings of a hardware run.
struct HardwareRunOptions {
  RealtimeOptions realtime;           ///< Loop period, priority, memory locking, pinning.
  double duration = 10.0;             ///< Run time [s].
  int max_missed = 0;                 ///< Consecutive missed replies tolerated; one more trips.
  SafetyLimits safety;                ///< Supervisor limits.
  std::size_t log_ring_rows = 16384;  ///< Capacity of the log ring [rows].
};

/// What a hardware run measured besides the metrics.
struct HardwareRunResult {
  Metrics metrics;              ///< As simulate's (the tracking error from the measured q).
  TimingStatistics timing;      ///< Loop statistics.
  SafetyEvent safety;           ///< The supervisor's latched event (reason kNone if none).
  std::string stop_detail;      ///< Human-readable cause of a stop (empty if completed).
  long missed_replies = 0;      ///< Periods without fresh data.
  long last_fresh_period = -1;  ///< Last period with fresh data.
  long stop_period = -1;        ///< Period in which the supervisor tripped (−1 if it did not).
  long log_dropped = 0;         ///< Log rows dropped because the ring was full.
};

/// Runs the scenario's controller on `hw` in the real-time loop for options.duration, with
/// the scenario's sensors (quantization, velocity estimation) between `hw` and the controller and
/// the safety supervisor between the controller and `hw`. Log rows (simulate's columns) go
/// through a LogRing to a writer thread feeding `sink`. `*stop` (e.g. set by SIGINT) trips the
/// supervisor at once — it cuts the loop's sleep short, and a reply still awaited when it came
/// is not counted as missed —: the safe torque is written, the hardware stopped and the log
/// flushed.
HardwareRunResult run_on_hardware(Scenario& scenario, HardwareInterface& hw,
                                  const HardwareRunOptions& options, LogSink* sink = nullptr,
                                  const std::atomic<bool>* stop = nullptr);

}  // namespace cadapt
