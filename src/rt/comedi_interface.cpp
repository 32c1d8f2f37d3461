#include "cadapt/rt/comedi_interface.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace cadapt {

std::uint32_t volts_to_raw(double volts, const ComediRange& r, std::uint32_t maxdata) {
  const double v = std::clamp(volts, r.min, r.max);
  const double x = std::round((v - r.min) / (r.max - r.min) * static_cast<double>(maxdata));
  return static_cast<std::uint32_t>(std::clamp(x, 0.0, static_cast<double>(maxdata)));
}

ComediHardware::ComediHardware(ComediApi& api, ComediOptions options)
    : api_(api), o_(std::move(options)), n_(static_cast<int>(o_.ao_channels.size())) {
  const auto n = static_cast<Eigen::Index>(n_);
  if (o_.counter_channels.size() != o_.ao_channels.size() || o_.volts_per_nm.size() != n ||
      o_.counts_per_rev.size() != n || o_.encoder_sign.size() != n || o_.q0.size() != n ||
      o_.torque_limits.size() != n) {
    throw std::invalid_argument("hardware.comedi: every per-joint setting needs n values");
  }
  if (o_.counter_bits < 8 || o_.counter_bits > 32) {
    throw std::invalid_argument("hardware.comedi.counter_bits: expected 8..32");
  }
  // As the configuration checks them: one channel per joint, each once; signs ±1.
  for (const auto* ch : {&o_.ao_channels, &o_.counter_channels}) {
    for (std::size_t i = 0; i < ch->size(); ++i) {
      if ((*ch)[i] < 0 || (*ch)[i] > 65535 ||
          std::find(ch->begin(), ch->begin() + static_cast<long>(i), (*ch)[i]) !=
              ch->begin() + static_cast<long>(i)) {
        throw std::invalid_argument(fmt::format(
            "hardware.comedi.{}: channel {} of joint {} is out of [0, 65535] or taken",
            ch == &o_.ao_channels ? "ao_channels" : "counter_channels", (*ch)[i], i + 1));
      }
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (o_.encoder_sign[i] != 1.0 && o_.encoder_sign[i] != -1.0) {
      throw std::invalid_argument("hardware.comedi.encoder_sign: expected 1 or -1 per joint");
    }
  }
  maxdata_.assign(n_, 0);
  prev_raw_.assign(n_, 0);
  range_.assign(n_, ComediRange{});
  counts_.assign(n_, 0);
}

ComediHardware::~ComediHardware() {
  if (open_) stop();
}

void ComediHardware::start(VecRef q0, VecRef dq0) {
  if (!api_.open(o_.device)) {
    throw std::runtime_error(
        fmt::format("comedi: cannot open {}: {}", o_.device, api_.last_error()));
  }
  open_ = true;
  for (int i = 0; i < n_; ++i) {
    const int ch = o_.ao_channels[static_cast<std::size_t>(i)];
    maxdata_[i] = api_.get_maxdata(o_.ao_subdevice, ch);
    if (maxdata_[i] == 0 || !api_.get_range(o_.ao_subdevice, ch, o_.ao_range, range_[i]) ||
        !(range_[i].max > range_[i].min)) {
      stop();
      throw std::runtime_error(fmt::format("comedi: sub-device {} channel {} range {}: {}",
                                           o_.ao_subdevice, ch, o_.ao_range, api_.last_error()));
    }
  }
  // Zero torque first, then zero the counters: the present pose is q0 (the arm must be homed).
  for (int i = 0; i < n_; ++i) {
    api_.data_write(o_.ao_subdevice, o_.ao_channels[static_cast<std::size_t>(i)], o_.ao_range,
                    volts_to_raw(0.0, range_[i], maxdata_[i]));
  }
  for (int i = 0; i < n_; ++i) {
    const int ch = o_.counter_channels[static_cast<std::size_t>(i)];
    std::uint32_t raw = 0;
    if (!api_.data_write(o_.counter_subdevice, ch, 0, 0) ||
        !api_.data_read(o_.counter_subdevice, ch, 0, raw)) {
      stop();
      throw std::runtime_error(fmt::format("comedi: counter sub-device {} channel {}: {}",
                                           o_.counter_subdevice, ch, api_.last_error()));
    }
    prev_raw_[i] = raw;
    counts_[i] = 0;
  }
  q0 = o_.q0;
  dq0.setZero();
}

bool ComediHardware::read(VecRef q, VecRef dq) {
  const std::uint64_t modulus = 1ULL << o_.counter_bits;
  const std::uint64_t mask = modulus - 1;
  bool ok = true;
  for (int i = 0; i < n_; ++i) {
    std::uint32_t raw = 0;
    if (!api_.data_read(o_.counter_subdevice, o_.counter_channels[static_cast<std::size_t>(i)], 0,
                        raw)) {
      ok = false;
      continue;
    }
    // Unwrap: the change since the last read, as a signed counter_bits-wide difference.
    auto diff = static_cast<std::int64_t>((static_cast<std::uint64_t>(raw) - prev_raw_[i]) & mask);
    if (diff >= static_cast<std::int64_t>(modulus / 2)) diff -= static_cast<std::int64_t>(modulus);
    counts_[i] += diff;
    prev_raw_[i] = raw;
    q[i] = o_.q0[i] + o_.encoder_sign[i] * 2.0 * std::numbers::pi *
                          static_cast<double>(counts_[i]) / o_.counts_per_rev[i];
  }
  dq.setZero();
  return ok;
}

bool ComediHardware::write(const VecCRef& tau) {
  bool ok = true;
  for (int i = 0; i < n_; ++i) {
    const double t = std::clamp(tau[i], -o_.torque_limits[i], o_.torque_limits[i]);
    const double v = std::isfinite(t) ? t * o_.volts_per_nm[i] : 0.0;
    ok = api_.data_write(o_.ao_subdevice, o_.ao_channels[static_cast<std::size_t>(i)], o_.ao_range,
                         volts_to_raw(v, range_[i], maxdata_[i])) &&
         ok;
  }
  return ok;
}

void ComediHardware::stop() {
  if (!open_) return;
  for (int i = 0; i < n_; ++i) {
    api_.data_write(o_.ao_subdevice, o_.ao_channels[static_cast<std::size_t>(i)], o_.ao_range,
                    volts_to_raw(0.0, range_[i], maxdata_[i]));
  }
  api_.close();
  open_ = false;
}

}  // namespace cadapt
