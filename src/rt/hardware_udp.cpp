#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "cadapt/rt/hardware.hpp"

namespace cadapt {

namespace {
std::int64_t mono_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

int udp_socket() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(fmt::format("udp: socket: {}", std::strerror(errno)));
  return fd;
}

sockaddr_in address(const std::string& host, int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) {
    throw std::invalid_argument(fmt::format(
        "hardware.udp.host: expected an IPv4 address in dotted decimal (e.g. 127.0.0.1), found "
        "'{}'",
        host));
  }
  return a;
}

bool stopping(const std::atomic<bool>* stop) {
  return stop && stop->load(std::memory_order_relaxed);
}

// Waits for a datagram until the absolute deadline; returns its size or −1 (timeout, error, or
// `*stop`, which is looked at every kWakeSlice at least).
long receive_until(int fd, std::int64_t deadline_ns, std::uint8_t* buf, std::size_t cap,
                   const std::atomic<bool>* stop, sockaddr_in* from = nullptr) {
  const auto slice = static_cast<std::int64_t>(kWakeSlice * 1e9);
  for (;;) {
    socklen_t len = sizeof(sockaddr_in);
    const ssize_t r = ::recvfrom(fd, buf, cap, MSG_DONTWAIT, reinterpret_cast<sockaddr*>(from),
                                 from ? &len : nullptr);
    if (r >= 0) return static_cast<long>(r);
    if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR && errno != ECONNREFUSED) {
      return -1;
    }
    if (stopping(stop)) return -1;
    const std::int64_t left = std::min(deadline_ns - mono_ns(), slice);
    if (left <= 0) return -1;
    pollfd p{fd, POLLIN, 0};
    timespec ts{static_cast<time_t>(left / 1000000000LL), static_cast<long>(left % 1000000000LL)};
    ::ppoll(&p, 1, &ts, nullptr);
  }
}

// A wait [s] in (0, limit], as the nanoseconds it is counted in.
void check_wait(double s, double limit, const char* what) {
  if (!(s > 0.0 && s <= limit)) {
    throw std::invalid_argument(
        fmt::format("{}: expected a time in (0, {}] s, found {}", what, limit, s));
  }
}
}  // namespace

void count(udp::ProtocolCounters& c, udp::DecodeStatus s) {
  using udp::DecodeStatus;
  switch (s) {
    case DecodeStatus::kOk:
      ++c.accepted;
      break;
    case DecodeStatus::kShort:
      ++c.short_packets;
      break;
    case DecodeStatus::kBadMagic:
      ++c.bad_magic;
      break;
    case DecodeStatus::kWrongVersion:
      ++c.wrong_version;
      break;
    case DecodeStatus::kMalformed:
      ++c.malformed;
      break;
    case DecodeStatus::kOutOfOrder:
      ++c.out_of_order;
      break;
  }
}

// --- client -----------------------------------------------------------------------------------

UdpHardware::UdpHardware(int n, UdpOptions options) : n_(n), opt_(std::move(options)), filter_(n) {
  if (n < 1 || n > udp::kMaxJoints) throw std::invalid_argument("udp: unsupported joint count");
  check_wait(opt_.timeout, UdpOptions::kMaxWait, "hardware.udp.timeout");
  check_wait(opt_.start_timeout, UdpOptions::kMaxWait, "udp: start timeout");
  if (opt_.port < 1 || opt_.port > 65535) {
    throw std::invalid_argument(
        fmt::format("hardware.udp.port: expected 1..65535 for the peer, found {}", opt_.port));
  }
  const sockaddr_in a = address(opt_.host, opt_.port);
  fd_ = udp_socket();
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof(a)) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error(fmt::format("udp: connect {}:{}: {}", opt_.host, opt_.port, err));
  }
}

UdpHardware::~UdpHardware() {
  if (fd_ >= 0) ::close(fd_);
}

bool UdpHardware::receive(std::int64_t deadline_ns, VecRef q, VecRef dq) {
  std::uint8_t buf[udp::kMaxPacketSize + 64];
  udp::Packet p;
  for (;;) {
    const long r = receive_until(fd_, deadline_ns, buf, sizeof(buf), opt_.stop);
    if (r < 0) return false;
    const auto size = static_cast<std::size_t>(r);
    if (filter_.accept(buf, size, udp::PacketType::kState, seq_, p) != udp::DecodeStatus::kOk) {
      // Refused and counted. The answer to our packet, but for another number of joints: the
      // peer is another arm (start() says so); anything else: keep waiting for the right one.
      if (udp::decode(buf, size, p) == udp::DecodeStatus::kOk &&
          p.type == udp::PacketType::kState && p.sequence == seq_ && p.joints != n_) {
        peer_joints_ = p.joints;
        return false;
      }
      continue;
    }
    for (int i = 0; i < n_; ++i) {
      q[i] = p.values[static_cast<std::size_t>(i)];
      dq[i] = p.values[static_cast<std::size_t>(n_ + i)];
    }
    return true;
  }
}

void UdpHardware::start(VecRef q0, VecRef dq0) {
  udp::Packet p;
  p.type = udp::PacketType::kStart;
  p.joints = static_cast<std::uint16_t>(n_);
  p.count = 0;
  seq_ = 0;
  std::uint8_t buf[udp::kMaxPacketSize];
  const std::size_t size = udp::encode(p, buf);
  // Retries a few times: the server may still be starting.
  const std::int64_t end = mono_ns() + static_cast<std::int64_t>(opt_.start_timeout * 1e9);
  while (mono_ns() < end) {
    ::send(fd_, buf, size, 0);
    if (receive(std::min(end, mono_ns() + std::int64_t{100000000}), q0, dq0)) {
      t0_ns_ = mono_ns();
      return;
    }
    if (stopping(opt_.stop)) {
      throw StartInterrupted(fmt::format("udp: interrupted while waiting for the answer of {}:{}",
                                         opt_.host, opt_.port));
    }
    if (peer_joints_ != 0) {
      throw std::runtime_error(fmt::format(
          "udp: the peer at {}:{} serves an arm of {} joints, this configuration's arm has {}: "
          "start the plant server (or robot) with the same robot.* as `cadapt run`",
          opt_.host, opt_.port, peer_joints_, n_));
    }
  }
  throw std::runtime_error(
      fmt::format("udp: no answer from {}:{} within {} s (is `cadapt "
                  "plant-server --port {}` running?)",
                  opt_.host, opt_.port, opt_.start_timeout, opt_.port));
}

bool UdpHardware::read(VecRef q, VecRef dq) {
  return receive(mono_ns() + static_cast<std::int64_t>(opt_.timeout * 1e9), q, dq);
}

bool UdpHardware::write(const VecCRef& tau) {
  udp::Packet p;
  p.type = udp::PacketType::kCommand;
  p.sequence = ++seq_;
  p.joints = static_cast<std::uint16_t>(n_);
  p.count = static_cast<std::uint16_t>(n_);
  p.timestamp_ns = mono_ns() - t0_ns_;
  for (int i = 0; i < n_; ++i) p.values[static_cast<std::size_t>(i)] = tau[i];
  std::uint8_t buf[udp::kMaxPacketSize];
  const std::size_t size = udp::encode(p, buf);
  return ::send(fd_, buf, size, MSG_DONTWAIT) == static_cast<ssize_t>(size);
}

void UdpHardware::stop() {
  udp::Packet p;
  p.type = udp::PacketType::kStop;
  p.sequence = ++seq_;
  p.joints = static_cast<std::uint16_t>(n_);
  p.count = 0;
  std::uint8_t buf[udp::kMaxPacketSize];
  const std::size_t size = udp::encode(p, buf);
  ::send(fd_, buf, size, MSG_DONTWAIT);
}

// --- server -----------------------------------------------------------------------------------

UdpPlantServer::UdpPlantServer(Plant& plant, Vec q0, Vec dq0, double period, int substeps,
                               PlantServerOptions options)
    : plant_(plant),
      q0_(std::move(q0)),
      dq0_(std::move(dq0)),
      tau_(Vec::Zero(plant.num_joints())),
      period_(period),
      substeps_(substeps),
      opt_(options) {
  if (!(opt_.idle_timeout > 0.0 && opt_.idle_timeout <= PlantServerOptions::kMaxIdle)) {
    throw std::invalid_argument(
        fmt::format("plant-server --idle: expected a time in (0, {}] s, "
                    "found {}",
                    PlantServerOptions::kMaxIdle, opt_.idle_timeout));
  }
  if (opt_.port < 0 || opt_.port > 65535) {
    throw std::invalid_argument(
        fmt::format("hardware.udp.port: expected 0..65535, found {}", opt_.port));
  }
  fd_ = udp_socket();
  const sockaddr_in a = address("127.0.0.1", opt_.port);  // loopback only
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof(a)) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error(fmt::format("plant-server: bind 127.0.0.1:{}: {}", opt_.port, err));
  }
  sockaddr_in bound{};
  socklen_t len = sizeof(bound);
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
  port_ = ntohs(bound.sin_port);
}

UdpPlantServer::~UdpPlantServer() {
  if (fd_ >= 0) ::close(fd_);
}

namespace {
bool same_sender(const sockaddr_in& a, const sockaddr_in& b) {
  return a.sin_addr.s_addr == b.sin_addr.s_addr && a.sin_port == b.sin_port;
}

std::string sender_name(const sockaddr_in& a) {
  char ip[INET_ADDRSTRLEN] = "?";
  ::inet_ntop(AF_INET, &a.sin_addr, ip, sizeof(ip));
  return fmt::format("{}:{}", ip, ntohs(a.sin_port));
}

// Answers `to` with the plant's state, tagged with the sequence of the packet answered.
void send_state(int fd, const Plant& plant, std::uint32_t sequence, const sockaddr_in& to) {
  const int n = plant.num_joints();
  udp::Packet st;
  st.type = udp::PacketType::kState;
  st.sequence = sequence;
  st.joints = static_cast<std::uint16_t>(n);
  st.count = static_cast<std::uint16_t>(2 * n);
  st.timestamp_ns = static_cast<std::int64_t>(plant.time() * 1e9 + 0.5);
  for (int i = 0; i < n; ++i) {
    st.values[static_cast<std::size_t>(i)] = plant.q()[i];
    st.values[static_cast<std::size_t>(n + i)] = plant.dq()[i];
  }
  std::uint8_t out[udp::kMaxPacketSize];
  const std::size_t size = udp::encode(st, out);
  ::sendto(fd, out, size, 0, reinterpret_cast<const sockaddr*>(&to), sizeof(to));
}
}  // namespace

PlantServerReport UdpPlantServer::serve(const std::atomic<bool>* stop) {
  PlantServerReport rep;
  const int n = plant_.num_joints();
  std::uint8_t buf[udp::kMaxPacketSize + 64];
  bool session = false;
  sockaddr_in client{};        // the session's client, once it has sent kStart
  std::uint32_t expected = 0;  // next command sequence
  const auto idle_ns = static_cast<std::int64_t>(opt_.idle_timeout * 1e9);
  std::int64_t last = mono_ns();  // last datagram of the client (before the session: the start)
  for (;;) {
    if (stopping(stop)) {
      rep.end_reason = "signal";
      return rep;
    }
    sockaddr_in from{};
    // Returns at the idle deadline, or within kWakeSlice of `*stop`.
    const long r = receive_until(fd_, last + idle_ns, buf, sizeof(buf), stop, &from);
    // Only the client's datagrams keep the session alive: a stranger's traffic cannot hold a
    // dead session (or, before one, the server) open.
    if (mono_ns() - last >= idle_ns) {
      rep.end_reason = "idle";
      return rep;
    }
    if (r < 0) continue;
    if (session && !same_sender(from, client)) {
      ++rep.foreign;  // another process on this machine: not served, not answered
      continue;
    }
    if (session) last = mono_ns();
    udp::Packet p;
    udp::DecodeStatus s = udp::decode(buf, static_cast<std::size_t>(r), p);
    if (s == udp::DecodeStatus::kOk && p.type == udp::PacketType::kStart && p.joints != n) {
      // A client for another arm: told the plant's joints (its state), then the server ends.
      count(rep.counters, udp::DecodeStatus::kMalformed);
      if (rep.client.empty()) rep.client = sender_name(from);
      send_state(fd_, plant_, p.sequence, from);
      rep.end_reason = "joint_mismatch";
      rep.requested_joints = p.joints;
      return rep;
    }
    if (s == udp::DecodeStatus::kOk && (p.joints != n || p.type == udp::PacketType::kState)) {
      s = udp::DecodeStatus::kMalformed;
    }
    if (s == udp::DecodeStatus::kOk && p.type != udp::PacketType::kStart &&
        (!session || (p.type == udp::PacketType::kCommand && p.sequence != expected))) {
      s = udp::DecodeStatus::kOutOfOrder;  // a command or stop outside a session, or off sequence
    }
    count(rep.counters, s);
    if (s != udp::DecodeStatus::kOk) continue;
    if (p.type == udp::PacketType::kStop) {
      rep.end_reason = "stop";
      return rep;
    }
    if (p.type == udp::PacketType::kStart) {
      if (!session) {  // the session is bound to this sender from now on
        session = true;
        client = from;
        rep.client = sender_name(from);
      }
      last = mono_ns();
      plant_.reset(q0_, dq0_, 0.0);  // the client may restart (it retries kStart until answered)
      expected = p.sequence + 1;
    } else {
      for (int i = 0; i < n; ++i) tau_[i] = p.values[static_cast<std::size_t>(i)];
      plant_.step(tau_, period_, substeps_);  // torque held for one period (zero-order hold)
      ++rep.commands;
      ++expected;
    }
    send_state(fd_, plant_, p.sequence, client);
  }
}

}  // namespace cadapt
