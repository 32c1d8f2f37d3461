#pragma once
/// @file config.hpp
/// The run configuration: plain structs with in-class defaults (docs/theory.md §2.4), and one
/// list of keys (src/config/config_visit.hpp, one `visit` per section) that maps them to and from
/// YAML, so that the file format, `--set` overrides, the sizes checked, the written `config.yaml`
/// and the key list in the docs cannot drift apart.

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "cadapt/types.hpp"

namespace cadapt {

/// Bad configuration. what() is one message naming the source (file:line:column or --set), the
/// key path, what was found and what was expected.
class ConfigError : public std::runtime_error {
 public:
  /// `key`: dotted path of the offending value (empty for file-level errors); `message`: the
  /// whole message.
  ConfigError(std::string key, const std::string& message)
      : std::runtime_error(message), key_(std::move(key)) {}
  /// Dotted key path of the offending value (may be empty for file-level errors).
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

/// What the configuration reader and validation accept at most (docs/configuration.md, "Bounds"):
/// every input is bounded before anything is allocated for it, so that no file, `--set` value or
/// setting can exhaust memory or run for ever without a word.
namespace limits {
/// Bytes of a configuration file or text (a full configuration of the paper's arm is ~10 KB).
inline constexpr std::size_t kConfigBytes = 256 * 1024;
/// Bytes of all the configuration text of one reading: every file and every `--set` value
/// together (each within its own bound; many of them could otherwise exhaust memory).
inline constexpr std::size_t kConfigTotalBytes = 1024 * 1024;
/// Configuration files of one reading (`cadapt simulate A.yaml B.yaml ...`).
inline constexpr std::size_t kConfigFiles = 64;
/// YAML nodes of a configuration after aliases are expanded (a 256 KiB text holds at most
/// ~131 000 scalars; more can only come from aliases).
inline constexpr std::size_t kConfigNodes = 131072;
/// Nesting depth of a configuration's YAML.
inline constexpr int kConfigDepth = 64;
/// Joints of a robot the configuration can describe.
inline constexpr long kJoints = 64;
/// Parameters (10 inertial parameters per link of a kJoints-joint arm).
inline constexpr long kParameters = 10 * kJoints;
/// Entries of a vector, and rows or columns of a matrix, in a configuration.
inline constexpr long kDimension = kParameters;
/// Entries of `faults`.
inline constexpr std::size_t kFaults = 1000;
/// Characters of `scenario.name`.
inline constexpr std::size_t kScenarioName = 128;
/// Smallest `simulation.sample_time` [s] (1 MHz).
inline constexpr double kSampleTimeMin = 1e-6;
/// Control periods of a run: `simulation.duration / simulation.sample_time`.
inline constexpr double kControlPeriods = 1e9;
/// `simulation.substeps` (physics steps in one control period).
inline constexpr int kSubsteps = 10000;
/// Bytes of a buffer a setting implies (the persistent-excitation window, the log ring).
inline constexpr double kBufferBytes = 256.0 * 1024 * 1024;
}  // namespace limits

/// Every setting of a run. Defaults are the paper experiment's digital twin (docs/theory.md
/// §2.4). Every per-joint key (a vector of n values or an n × n matrix) and per-parameter key (p
/// values or p × p) is empty by default: "derived from the robot". `resolved` fills the empty ones
/// with the robot's own values (for robot.model two_link the twin's; docs/configuration.md,
/// "Derived from the robot"), and the sizes n and p come from the built model. load_config and
/// parse_config return resolved configurations; build_scenario resolves a copy of a raw Config.
/// The string choices are enums; their names in the file are in `Choices<E>` below.
struct Config {
  struct Scenario {
    std::string name = "paper";  ///< Scenario name; default output folder is out/<name>/.
  } scenario;

  struct Simulation {
    double duration = 60.0;     ///< Simulated time [s].
    double sample_time = 1e-3;  ///< Control period T_s [s].
    int substeps = 10;          ///< RK4 plant steps per control period.
    double pe_window = 5.0;     ///< Window of the persistent-excitation report [s].
  } simulation;

  struct Robot {
    enum class Model { kTwoLink, kUrdf };  ///< robot.model: two_link | urdf.
    Model model = Model::kTwoLink;         ///< Robot model.
    std::string urdf;       ///< urdf: the URDF file (relative to the configuration file).
    std::string base_link;  ///< urdf: fixed link the chain starts at (empty: the root).
    std::string tip_link;   ///< urdf: link the chain ends at (empty: the loader's rule).
    enum class InertiaCheck { kStrict, kRepair };        ///< robot.inertia_check: strict | repair.
    InertiaCheck inertia_check = InertiaCheck::kRepair;  ///< urdf: inertias outside physics.
    Vec armature;  ///< Rotor inertia per joint (n) [kg·m² or kg].
    double l1 = 0.313, l2 = 0.30, lc1 = 0.12, lc2 = 0.06;  ///< Lengths [m].
    double m1 = 12.0, m2 = 3.0;                            ///< Masses [kg].
    double I1 = 0.35, I2 = 0.025;                          ///< Inertias about the CoMs [kg·m²].
    double gravity = kStandardGravity;                     ///< [m/s²].
    Vec torque_limits;                                     ///< Actuator limits (n) [N·m].
  } robot;

  struct Plant {
    enum class Backend { kAnalytic, kMujoco };          ///< plant.backend: analytic | mujoco.
    enum class Integrator { kRK4, kEuler, kImplicit };  ///< plant.mujoco_integrator.
    Backend backend = Backend::kAnalytic;               ///< Physics of the plant.
    std::string model_file;  ///< mujoco: MJCF of the plant; empty: generated from robot.
    Integrator mujoco_integrator = Integrator::kRK4;  ///< mujoco: rk4 | euler | implicit.
    Vec initial_q;                                    ///< q(0) (n) [rad].
    Vec initial_dq;                                   ///< q̇(0) (n) [rad/s].
    struct Payload {
      double mass = 0.0;  ///< Point mass added to the last link at `at` (0: none) [kg].
      double at = 30.0;   ///< When [s].
    } payload;
    struct Friction {
      /// none | paper | stribeck | lugre | sigmoid.
      enum class Model { kNone, kPaper, kStribeck, kLugre, kSigmoid };
      Model model = Model::kPaper;     ///< Truth model.
      Vec coulomb_pos;                 ///< F_C+ (n) [N·m].
      Vec coulomb_neg;                 ///< F_C− (n) [N·m].
      Vec viscous;                     ///< F_v (n) [N·m·s/rad].
      double tanh_slope = 100.0;       ///< k_p [s/rad].
      Vec static_level;                ///< F_S (stribeck, lugre) (n) [N·m].
      Vec stribeck_velocity;           ///< v_s (n) [rad/s].
      double stribeck_exponent = 2.0;  ///< δ (stribeck) [-].
      Vec lugre_sigma0;                ///< σ0 (n) [N·m/rad].
      Vec lugre_sigma1;                ///< σ1 (n) [N·m·s/rad].
      Vec sigmoid_phi1;                ///< φ1 (sigmoid) (n) [N·m].
      Vec sigmoid_phi2;                ///< φ2 (sigmoid) (n) [s/rad].
      Vec sigmoid_phi3;                ///< φ3 (sigmoid) (n) [rad/s].
      struct Variation {
        enum class Type { kNone, kDrift, kStep };  ///< none | drift | step.
        Type type = Type::kNone;                   ///< Time variation of the coefficients.
        double rate = 0.0;                         ///< Relative drift per second (drift) [1/s].
        double at = 30.0;                          ///< Step time (step) [s].
        double factor = 1.0;                       ///< Scale after the step (step) [-].
      } variation;
    } friction;
  } plant;

  struct Sensors {
    enum class Velocity { kFiltered, kIdeal };  ///< filtered | ideal.
    bool quantize = true;                       ///< Quantize positions to the encoder resolution.
    Vec encoder_counts;                         ///< Counts/rev (n).
    Velocity velocity = Velocity::kFiltered;    ///< Velocity measurement.
    double velocity_cutoff = 200.0;             ///< Velocity low-pass cut-off [Hz].
  } sensors;

  struct Controller {
    /// composite_friction | composite | slotine_li | pd_gravity | computed_torque |
    /// composite_friction_lumped.
    enum class Type {
      kCompositeFriction,
      kComposite,
      kSlotineLi,
      kPdGravity,
      kComputedTorque,
      kCompositeFrictionLumped
    };
    enum class Update { kImplicit, kEuler };              ///< implicit | euler.
    enum class Regressor { kSlotineLi, kPaper };          ///< slotine_li | paper.
    enum class FilterArgument { kMeasured, kReference };  ///< measured | reference.
    enum class Adaptation {
      kGradient,
      kLeastSquares,
      kMemory
    };                                            ///< gradient | least_squares | memory.
    Type type = Type::kCompositeFriction;         ///< The control law.
    Update update = Update::kImplicit;            ///< Discretization of the update law.
    Regressor regressor = Regressor::kSlotineLi;  ///< Regressor of the tracking terms.
    FilterArgument friction_filter_argument = FilterArgument::kMeasured;  ///< Velocity of W_C, W_v.
    double tanh_slope = 100.0;              ///< k of the controller's tanh(k x) [s/rad].
    bool composite_friction_terms = false;  ///< Add -Gamma2 W_C^T kappa e (and v) to (41)-(42).
    double dead_zone = 0.0;    ///< Dead zone on s in the tracking terms [rad/s] (0: off).
    double model_error = 0.0;  ///< computed_torque: relative error of its model.
    /// The adaptation law of theta (docs/theory.md §6.8); gradient is the paper's.
    Adaptation adaptation = Adaptation::kGradient;
    struct LeastSquares {
      double forgetting = 0.02;           ///< lambda_0 of the bounded-gain forgetting [1/s].
      double gain_bound = 1000.0;         ///< k_0: forgetting stops at tr(Gamma1^-1 P)/p = k_0.
      double initial_gain = 10.0;         ///< P(0) = initial_gain Gamma1.
      double prediction_weight = 1000.0;  ///< c: the law's prediction-error weight is c kappa.
    } least_squares;
    struct Memory {
      double forgetting = 0.05;  ///< sigma of the regressor memory [1/s].
      double weight = 1000.0;    ///< w, weight of the memory's prediction error.
    } memory;
    struct Gains {
      Mat Lambda;               ///< Sliding-surface slope (n × n) [1/s].
      Mat K_D;                  ///< Damping on s (n × n) [N·m·s/rad].
      double lambda_f = 130.0;  ///< Swapping-filter bandwidth [rad/s].
      Mat Gamma1;               ///< Adaptation gain of θ̂ (p × p).
      Mat kappa;                ///< Weight of the prediction error (n × n).
      Mat Gamma2;               ///< Adaptation gain of the Coulomb estimates (n × n).
      Mat Gamma3;               ///< Adaptation gain of the viscous estimates (n × n).
      Mat Kp;                   ///< pd_gravity (n × n) [N m/rad].
      Mat Kv;                   ///< pd_gravity (n × n) [N m s/rad].
      Mat Lambda_ct;            ///< computed_torque (n × n) [1/s].
    } gains;
    struct Projection {
      bool enabled = false;      ///< Box projection of every estimate (docs/theory.md §5.3).
      Vec theta_min, theta_max;  ///< (p)
      Vec fc_min, fc_max;        ///< (n) [N·m]
      Vec fv_min, fv_max;        ///< (n) [N·m·s/rad]
    } projection;
    struct Initial {
      enum class Theta { kZero, kNominal };  ///< theta_from: zero | nominal.
      /// θ̂(0) where `theta` is left empty: zero, or the truth perturbed by nominal_error.
      Theta theta_from = Theta::kZero;
      double nominal_error = 0.2;  ///< nominal: relative error of each parameter [-].
      int nominal_seed = 1;        ///< nominal: seed of the perturbation.
      Vec theta;                   ///< θ̂(0) (p).
      Vec fc;                      ///< θ̂_C(0) (n) [N·m].
      Vec fv;                      ///< θ̂_v(0) (n) [N·m·s/rad].
    } initial;
  } controller;

  struct Trajectory {
    /// smooth_multisine (the paper's (51)) | sine | multisine (amplitudes and phases per
    /// harmonic: c, c3, c5 and phase1, phase3, phase5).
    enum class Type { kSmoothMultisine, kSine, kMultisine };
    Type type = Type::kSmoothMultisine;  ///< Desired trajectory.
    Vec b;                               ///< (n) [rad].
    Vec c;                               ///< (n) [rad].
    Vec d;                               ///< (n) [s⁻³].
    Vec omega;                           ///< (n) [rad/s].
    Vec c3, c5;                  ///< multisine: amplitudes of the 3ω and 5ω harmonics (n) [rad].
    Vec phase1, phase3, phase5;  ///< multisine: phases of the three harmonics (n) [rad].
  } trajectory;

  struct Log {
    int decimation = 1;  ///< Keep every N-th control period in log.csv.
  } log;

  /// The safety supervisor (include/cadapt/safety/supervisor.hpp).
  struct Safety {
    enum class Action { kDamping, kZeroTorque };  ///< damping | zero_torque.
    bool enabled = true;
    Vec position_min;                  ///< (n) [rad]
    Vec position_max;                  ///< (n) [rad]
    Vec velocity_max;                  ///< (n) [rad/s]
    Vec max_position_step;             ///< per period (n) [rad]
    Vec max_tracking_error;            ///< (n) [rad]
    Vec theta_min, theta_max;          ///< (p)
    Vec fc_min, fc_max;                ///< (n) [N·m]
    Vec fv_min, fv_max;                ///< (n) [N·m·s/rad]
    double max_saturation_time = 0.5;  ///< [s]
    Action action = Action::kDamping;  ///< Safe action after a fault.
    Vec damping;                       ///< (n) [N·m·s/rad]
    double hold_time = 0.5;  ///< Safe action kept this long after a fault before the run ends [s].
  } safety;

  /// One injected fault (joints numbered from 1, as in the paper; times in seconds).
  struct Fault {
    enum class Type { kNan, kGlitch, kDropout, kTorqueLoss, kNoise };  ///< nan | glitch | ….
    Type type = Type::kNan;                                            ///< What goes wrong.
    int joint = 1;                                                     ///< Joint, 1..n.
    double at = 0.0;                                                   ///< Start [s].
    double duration = -1.0;  ///< Length [s]; < 0: to the end (glitch: 0 = one sample).
    double magnitude = 0.0;  ///< glitch: position jump [rad].
    double stddev = 0.0;     ///< noise: standard deviation of the position noise [rad].
    int seed = 1;            ///< noise: seed of its generator.
  };
  std::vector<Fault> faults;  ///< Faults injected in the simulated sensors and actuators.

  struct Realtime {
    double period = 1e-3;      ///< Loop period of `cadapt run` [s] (= simulation.sample_time).
    int priority = 0;          ///< SCHED_FIFO priority 1..99; 0 = default scheduler.
    bool lock_memory = false;  ///< mlockall before the loop.
    int cpu = -1;              ///< CPU to pin the loop thread to; -1 = no pinning.
    int log_ring = 16384;      ///< Capacity of the log ring between loop and writer [rows].
  } realtime;

  struct Hardware {
    struct Udp {
      std::string host = "127.0.0.1";  ///< Robot or simulator address (IPv4).
      int port = 47000;                ///< Its UDP port.
      double timeout = 5e-4;           ///< Longest wait for a reply in a period [s].
      int max_missed = 0;              ///< Consecutive missed replies tolerated.
    } udp;
    struct Comedi {
      std::string device = "/dev/comedi0";  ///< Comedi device file.
      int ao_subdevice = 1;                 ///< Analog-output sub-device.
      int ao_range = 0;                     ///< Analog-output range index.
      int counter_subdevice = 5;            ///< Encoder-counter sub-device.
      Vec ao_channels;                      ///< AO channel per joint (n).
      Vec counter_channels;                 ///< Counter channel per joint (n).
      Vec volts_per_nm;                     ///< Torque scaling (n) [V/(N m)].
      Vec counts_per_rev;                   ///< Encoder counts/rev (n).
      Vec encoder_sign;                     ///< +1 or -1 per joint (n).
      int counter_bits = 24;                ///< Width of the hardware counters [bits].
    } comedi;
  } hardware;
};

// ---------------------------------------------------------------------------------------------
// The names of the choices: one table per enum, read by the reader, the writer, `config --keys`
// and the error messages alike.
// ---------------------------------------------------------------------------------------------

/// One value of a choice key and its name in a configuration file.
template <class E>
struct Choice {
  const char* name;  ///< As written in YAML, e.g. "composite_friction".
  E value;           ///< The enum value.
};

/// The table of a choice enum `E`: `Choices<E>::table`, every value once, in the order
/// `config --keys` lists them (specialized below for each enum of Config).
template <class E>
struct Choices;

/// An enum of Config with a table of names.
template <class E>
concept ConfigChoice = std::is_enum_v<E> && requires {
  Choices<E>::table;
};

/// The name of `value` in a configuration file ("?" for a value outside the table).
template <ConfigChoice E>
constexpr std::string_view to_string(E value) {
  for (const auto& c : Choices<E>::table) {
    if (c.value == value) return c.name;
  }
  return "?";
}

/// The value named `name`; false (and `value` untouched) if no value has that name.
template <ConfigChoice E>
constexpr bool from_string(std::string_view name, E& value) {
  for (const auto& c : Choices<E>::table) {
    if (name == c.name) {
      value = c.value;
      return true;
    }
  }
  return false;
}

/// Every name of `E`, "a | b | c".
template <ConfigChoice E>
std::string choice_list() {
  std::string s;
  for (const auto& c : Choices<E>::table) s += (s.empty() ? "" : " | ") + std::string(c.name);
  return s;
}

template <>
struct Choices<Config::Robot::Model> {
  using E = Config::Robot::Model;
  static constexpr Choice<E> table[] = {{"two_link", E::kTwoLink}, {"urdf", E::kUrdf}};
};
template <>
struct Choices<Config::Robot::InertiaCheck> {
  using E = Config::Robot::InertiaCheck;
  static constexpr Choice<E> table[] = {{"strict", E::kStrict}, {"repair", E::kRepair}};
};
template <>
struct Choices<Config::Plant::Backend> {
  using E = Config::Plant::Backend;
  static constexpr Choice<E> table[] = {{"analytic", E::kAnalytic}, {"mujoco", E::kMujoco}};
};
template <>
struct Choices<Config::Plant::Integrator> {
  using E = Config::Plant::Integrator;
  static constexpr Choice<E> table[] = {
      {"rk4", E::kRK4}, {"euler", E::kEuler}, {"implicit", E::kImplicit}};
};
template <>
struct Choices<Config::Plant::Friction::Model> {
  using E = Config::Plant::Friction::Model;
  static constexpr Choice<E> table[] = {{"none", E::kNone},
                                        {"paper", E::kPaper},
                                        {"stribeck", E::kStribeck},
                                        {"lugre", E::kLugre},
                                        {"sigmoid", E::kSigmoid}};
};
template <>
struct Choices<Config::Plant::Friction::Variation::Type> {
  using E = Config::Plant::Friction::Variation::Type;
  static constexpr Choice<E> table[] = {
      {"none", E::kNone}, {"drift", E::kDrift}, {"step", E::kStep}};
};
template <>
struct Choices<Config::Sensors::Velocity> {
  using E = Config::Sensors::Velocity;
  static constexpr Choice<E> table[] = {{"filtered", E::kFiltered}, {"ideal", E::kIdeal}};
};
template <>
struct Choices<Config::Controller::Type> {
  using E = Config::Controller::Type;
  static constexpr Choice<E> table[] = {{"composite_friction", E::kCompositeFriction},
                                        {"composite", E::kComposite},
                                        {"slotine_li", E::kSlotineLi},
                                        {"pd_gravity", E::kPdGravity},
                                        {"computed_torque", E::kComputedTorque},
                                        {"composite_friction_lumped", E::kCompositeFrictionLumped}};
};
template <>
struct Choices<Config::Controller::Update> {
  using E = Config::Controller::Update;
  static constexpr Choice<E> table[] = {{"implicit", E::kImplicit}, {"euler", E::kEuler}};
};
template <>
struct Choices<Config::Controller::Adaptation> {
  using E = Config::Controller::Adaptation;
  static constexpr Choice<E> table[] = {
      {"gradient", E::kGradient}, {"least_squares", E::kLeastSquares}, {"memory", E::kMemory}};
};
template <>
struct Choices<Config::Controller::Regressor> {
  using E = Config::Controller::Regressor;
  static constexpr Choice<E> table[] = {{"slotine_li", E::kSlotineLi}, {"paper", E::kPaper}};
};
template <>
struct Choices<Config::Controller::FilterArgument> {
  using E = Config::Controller::FilterArgument;
  static constexpr Choice<E> table[] = {{"measured", E::kMeasured}, {"reference", E::kReference}};
};
template <>
struct Choices<Config::Controller::Initial::Theta> {
  using E = Config::Controller::Initial::Theta;
  static constexpr Choice<E> table[] = {{"zero", E::kZero}, {"nominal", E::kNominal}};
};
template <>
struct Choices<Config::Trajectory::Type> {
  using E = Config::Trajectory::Type;
  static constexpr Choice<E> table[] = {
      {"smooth_multisine", E::kSmoothMultisine}, {"sine", E::kSine}, {"multisine", E::kMultisine}};
};
template <>
struct Choices<Config::Safety::Action> {
  using E = Config::Safety::Action;
  static constexpr Choice<E> table[] = {{"damping", E::kDamping}, {"zero_torque", E::kZeroTorque}};
};
template <>
struct Choices<Config::Fault::Type> {
  using E = Config::Fault::Type;
  static constexpr Choice<E> table[] = {{"nan", E::kNan},
                                        {"glitch", E::kGlitch},
                                        {"dropout", E::kDropout},
                                        {"torque_loss", E::kTorqueLoss},
                                        {"noise", E::kNoise}};
};

/// One documented configuration key.
struct ConfigKey {
  std::string path;     ///< Dotted path, e.g. "controller.gains.K_D".
  std::string type;     ///< number | integer | boolean | string | vector | matrix.
  std::string choices;  ///< Allowed values of a string key, "a | b", or empty.
  std::string unit;     ///< Unit, or empty.
  std::string doc;      ///< One-line description.
  std::string size;     ///< Of a vector or matrix key: n, p, n x n or p x p (from the robot).
};

/// Every key of the configuration, in file order.
std::vector<ConfigKey> config_keys();

/// Reads a configuration: the defaults, overridden by the YAML file at `path` (if not empty),
/// overridden by each `key=value` of `overrides` (the value is parsed as YAML), then resolved
/// (every per-joint and per-parameter key left empty is derived from the robot) and validated.
/// Throws ConfigError naming the file (with line and column for YAML syntax errors), or the key.
/// A relative `plant.model_file` or `robot.urdf` in the file is taken relative to the file's
/// folder, one given by an override relative to the working directory; either is returned as an
/// absolute path.
/// The file must be a regular file of at most limits::kConfigBytes (a device, a FIFO or a bigger
/// file is a ConfigError, read no further than the bound; cadapt/io/input_file.hpp) holding one
/// YAML document (a second one is a ConfigError naming its line).
Config load_config(const std::string& path = "", const std::vector<std::string>& overrides = {});

/// Reads several configuration files in order: each key a later file sets overrides the value of
/// the earlier ones (e.g. a full configuration, then the fragment `cadapt identify` writes), then
/// `overrides`, then resolution and validation as for one file. Messages name the file that set
/// the offending value; a relative `plant.model_file` is relative to the folder of the file that
/// sets it. At most limits::kConfigFiles files; all of them and `overrides` together at most
/// limits::kConfigTotalBytes of text and limits::kConfigNodes YAML values (a ConfigError naming
/// the file or override that crosses a bound, before anything after it is read).
Config load_config(const std::vector<std::string>& paths,
                   const std::vector<std::string>& overrides = {});

/// Parses a configuration from YAML text (with overrides), as load_config does for a file.
/// `origin` names the source in error messages. A relative `plant.model_file` or `robot.urdf` is
/// taken relative to the working directory and returned absolute.
Config parse_config(const std::string& yaml_text, const std::vector<std::string>& overrides = {},
                    const std::string& origin = "<string>");

/// `config` with every per-joint and per-parameter key it leaves empty set to its robot's value
/// (robot.model; the robot factory's defaults, include/cadapt/config/factory.hpp); the keys it
/// sets are kept. Checks robot.* first (throws ConfigError naming the key). Idempotent.
Config resolved(Config config);

/// Checks ranges, sizes and consistency of `config` as it would run: its empty keys derived from
/// the robot first (resolved), the sizes n and p taken from the robot's model. Throws
/// ConfigError naming the key.
void validate(const Config& config);

/// Writes the configuration as YAML, every key with its comment (an empty key as `[]`, which
/// reads back as empty); parse_config(to_yaml(c)) reproduces resolved(c) exactly (numbers are
/// written in shortest round-trip form).
std::string to_yaml(const Config& config);

/// As to_yaml, each key of `notes` (a dotted key path) preceded by a comment line
/// `# derived: <note>` (`cadapt config` passes derivations(config): why a derived default is what
/// it is). Comments only: the YAML reads back the same.
std::string to_yaml(const Config& config, const std::map<std::string, std::string>& notes);

}  // namespace cadapt
