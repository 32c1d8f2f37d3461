// The hardware.* keys are checked where the configuration is, so that `cadapt config` refuses
// what `cadapt run` could not use: the UDP reply timeout is at most one period (a longer wait
// only delays the stop and keeps a signal waiting), the host is a unicast IPv4 address in dotted
// decimal (no name is resolved), and the Comedi settings are channel numbers, each once, signs
// ±1 and a non-zero scaling. Each refusal is a ConfigError naming the key.

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "cadapt/config/config.hpp"
#include "cadapt/config/factory.hpp"
#include "cadapt/rt/hardware.hpp"

namespace cadapt {
namespace {

// The message of the ConfigError `sets` give ("" if accepted).
std::string refusal(const std::vector<std::string>& sets) {
  try {
    load_config("", sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

void expect_refused(const std::vector<std::string>& sets, const std::string& key,
                    const std::string& fragment) {
  const std::string m = refusal(sets);
  EXPECT_NE(m.find(key), std::string::npos) << sets.back() << ": " << m;
  EXPECT_NE(m.find(fragment), std::string::npos) << sets.back() << ": " << m;
}

TEST(HardwareConfig, TheReplyTimeoutIsAtMostOnePeriod) {
  for (const char* v : {"30", "1e300", "0.0011", "0", "-1"}) {
    expect_refused({std::string("hardware.udp.timeout=") + v}, "hardware.udp.timeout",
                   "expected a time in (0, realtime.period = 0.001 s]");
  }
  EXPECT_EQ(refusal({"hardware.udp.timeout=0.001"}), "");
  EXPECT_EQ(refusal({"hardware.udp.timeout=0.0009"}), "");
  // The bound follows the period.
  EXPECT_EQ(refusal({"simulation.sample_time=0.01", "realtime.period=0.01",
                     "hardware.udp.timeout=0.008"}),
            "");
  expect_refused({"simulation.sample_time=0.0004", "realtime.period=0.0004"},
                 "hardware.udp.timeout", "realtime.period = 0.0004 s");
}

TEST(HardwareConfig, TheHostIsAUnicastIpv4AddressInDottedDecimal) {
  for (const char* v : {"localhost", "999.1.1.1", "1.2.3", "0x7f.0.0.1", "127.1", "0.0.0.0",
                        "224.0.0.1", "255.255.255.255", "''"}) {
    expect_refused({std::string("hardware.udp.host=") + v}, "hardware.udp.host",
                   "expected a unicast IPv4 address in dotted decimal");
  }
  for (const char* v : {"127.0.0.1", "192.168.1.10", "10.0.0.2"}) {
    EXPECT_EQ(refusal({std::string("hardware.udp.host=") + v}), "") << v;
  }
}

TEST(HardwareConfig, ComediChannelsAreIntegersEachOnce) {
  for (const char* key : {"hardware.comedi.ao_channels", "hardware.comedi.counter_channels"}) {
    const std::string k = key;
    expect_refused({k + "=[0, 0]"}, k, "channel 0 is given to joints 1 and 2");
    expect_refused({k + "=[0, 1e300]"}, k + "[1]", "an integer in [0, 65535], found 1e+300");
    expect_refused({k + "=[0.5, 1]"}, k + "[0]", "an integer in [0, 65535], found 0.5");
    expect_refused({k + "=[-1, 1]"}, k + "[0]", "found -1");
    expect_refused({k + "=[0, 65536]"}, k + "[1]", "found 65536");
    EXPECT_EQ(refusal({k + "=[3, 65535]"}), "");
  }
}

TEST(HardwareConfig, ComediSignsScalingAndSubdevices) {
  expect_refused({"hardware.comedi.encoder_sign=[5, 0]"}, "hardware.comedi.encoder_sign[0]",
                 "expected 1 or -1, found 5");
  expect_refused({"hardware.comedi.encoder_sign=[1, 0]"}, "hardware.comedi.encoder_sign[1]",
                 "found 0");
  expect_refused({"hardware.comedi.encoder_sign=[1, -0.5]"}, "hardware.comedi.encoder_sign[1]",
                 "found -0.5");
  EXPECT_EQ(refusal({"hardware.comedi.encoder_sign=[-1, 1]"}), "");
  expect_refused({"hardware.comedi.volts_per_nm=[0.05, 0]"}, "hardware.comedi.volts_per_nm[1]",
                 "non-zero");
  expect_refused({"hardware.comedi.ao_subdevice=-1"}, "hardware.comedi.ao_subdevice", "[0, 255]");
  expect_refused({"hardware.comedi.counter_subdevice=1"}, "hardware.comedi.counter_subdevice",
                 "another sub-device");
  expect_refused({"hardware.comedi.ao_range=256"}, "hardware.comedi.ao_range", "[0, 255]");
  // What passes the check converts to the interface's integers exactly.
  const ComediOptions o = comedi_options(load_config(
      "", {"hardware.comedi.ao_channels=[7, 65535]", "hardware.comedi.counter_channels=[2, 0]"}));
  EXPECT_EQ(o.ao_channels, (std::vector<int>{7, 65535}));
  EXPECT_EQ(o.counter_channels, (std::vector<int>{2, 0}));
}

// The library bounds what it converts to nanoseconds and ports, whoever calls it.
TEST(HardwareConfig, TheLibraryRefusesWaitsItCannotCount) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const double t : {0.0, -1.0, nan, 1e300}) {
    UdpOptions uo;
    uo.timeout = t;
    EXPECT_THROW(UdpHardware(2, uo), std::invalid_argument) << t;
    uo = UdpOptions{};
    uo.start_timeout = t;
    EXPECT_THROW(UdpHardware(2, uo), std::invalid_argument) << t;
  }
  UdpOptions host;
  host.host = "localhost";
  EXPECT_THROW(UdpHardware(2, host), std::invalid_argument);
  Config cfg;
  Scenario sc = build_scenario(cfg);
  for (const double idle : {0.0, -1.0, nan, 1e300}) {
    PlantServerOptions po;
    po.port = 0;
    po.idle_timeout = idle;
    EXPECT_THROW(UdpPlantServer(*sc.plant, cfg.plant.initial_q, cfg.plant.initial_dq, 1e-3, 1, po),
                 std::invalid_argument)
        << idle;
  }
}

}  // namespace
}  // namespace cadapt
