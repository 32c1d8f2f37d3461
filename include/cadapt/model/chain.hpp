#pragma once
/// @file chain.hpp
/// A serial arm of n moving joints (revolute, continuous, prismatic) and its rigid-body
/// algorithms, Pinocchio style: a constant `ChainModel` (what the arm is), a `ChainData`
/// workspace sized once from it (everything a call writes), and free functions
/// `algorithm(model, data, inputs...)` that write into the data and return a reference to
/// their output. docs/theory.md §10 states the mathematics.
///
/// Conventions: body i is the link moved by joint i (i = 0 … n−1, base to tip); its frame is
/// the joint's frame (the URDF child-link frame), in which its axis and its ten standard
/// parameters are expressed. The base (body "−1") is fixed; gravity is given in its frame.
///
/// Real-time contract: every algorithm below is real-time safe (no allocation, no locks, no
/// I/O) once the data is constructed; q, dq, v, a, tau must have n entries (debug-asserted).

#include <Eigen/Core>
#include <limits>
#include <string>
#include <vector>

#include "cadapt/model/spatial.hpp"

namespace cadapt {

/// Read-only view of a joint-space vector (n): binds to an Eigen::VectorXd, a block or a
/// cadapt::VecCRef without copying.
using VectorCRef = Eigen::Ref<const Eigen::VectorXd>;

/// Kind of a moving joint.
enum class JointType {
  revolute,    ///< Rotation about the axis, with position limits [rad].
  continuous,  ///< Rotation about the axis, no position limits [rad].
  prismatic,   ///< Translation along the axis [m].
};

/// Limits of one joint, as read from URDF (`has_*` false when absent).
struct JointLimits {
  bool has_position = false;                                  ///< lower/upper present.
  double lower = -std::numeric_limits<double>::infinity();    ///< Lower position [rad or m].
  double upper = std::numeric_limits<double>::infinity();     ///< Upper position [rad or m].
  bool has_velocity = false;                                  ///< velocity present.
  double velocity = std::numeric_limits<double>::infinity();  ///< |q̇| bound [rad/s or m/s].
  bool has_effort = false;                                    ///< effort present.
  double effort = std::numeric_limits<double>::infinity();    ///< |τ| bound [N·m or N].
};

/// One moving joint of the chain.
struct ChainJoint {
  std::string name;                                   ///< Joint name (URDF).
  JointType type = JointType::revolute;               ///< Kind.
  spatial::Vector3 axis = spatial::Vector3::UnitZ();  ///< Unit axis in the joint frame [-].
  /// Joint frame at q = 0 relative to the frame of the previous body (or the base):
  /// ʲX_λ as (E, r), r = the joint origin in the parent's coordinates [m].
  spatial::Transform origin;
  JointLimits limits;     ///< Limits (URDF).
  double armature = 0.0;  ///< Rotor inertia reflected to the joint, added to M_ii [kg·m² or kg].
};

/// One moving body: the link moved by its joint, with every link locked to it merged in.
struct ChainBody {
  std::string link;  ///< Link name (URDF), used in parameter names.
  spatial::Params10 inertia = spatial::Params10::Zero();  ///< π in the body frame (spatial.hpp).
  std::vector<std::string> merged_links;  ///< Other links merged into this body (report only).
};

/// The description a ChainModel is built from (plain data; the URDF loader fills it).
struct ChainSpec {
  std::string name;                ///< Robot name.
  std::string base_link;           ///< Fixed link the chain starts from.
  std::string tip_link;            ///< Link the chain ends at.
  std::vector<ChainJoint> joints;  ///< n moving joints, base to tip.
  std::vector<ChainBody> bodies;   ///< n bodies; bodies[i] is moved by joints[i].
  /// Acceleration of gravity in the base frame [m/s²] (the URDF root's −z, 9.81).
  spatial::Vector3 gravity = spatial::Vector3(0.0, 0.0, -9.81);
  std::vector<std::string> locked_joints;  ///< Off-chain joints locked at 0 (report only).
  std::vector<std::string> warnings;       ///< What loading changed, e.g. a repaired inertia.
};

/// The constant model of a serial chain: a validated ChainSpec plus what the algorithms
/// precompute from it. Immutable after construction; share it between threads freely.
class ChainModel {
 public:
  /// Per-joint constants the algorithms use.
  struct JointCache {
    JointType type = JointType::revolute;
    spatial::Matrix3 E0;           ///< Origin rotation (E of `origin`).
    spatial::Vector3 r0;           ///< Origin translation [m].
    spatial::Matrix3 P, Q;         ///< E(q) = E0 + sin q·P + (1 − cos q)·Q (revolute).
    spatial::Vector3 axis_parent;  ///< Axis in the parent's coordinates (prismatic) [-].
    spatial::Vector6 S;            ///< Motion subspace in the body frame (6).
  };

  /// Validates `spec` (n ≥ 1, as many bodies as joints, unit axes, orthonormal rotations,
  /// finite numbers, m ≥ 0, armature ≥ 0, unique names) and precomputes; throws
  /// std::invalid_argument naming the joint or body otherwise.
  explicit ChainModel(ChainSpec spec);

  /// Number of joints n.
  int num_joints() const { return n_; }
  /// Number of standard parameters p_std = 10 n + n (ten per body, then one armature per joint).
  int num_parameters() const { return 11 * n_; }
  /// The description this model was built from.
  const ChainSpec& spec() const { return spec_; }
  /// Joint i (0 … n−1).
  const ChainJoint& joint(int i) const { return spec_.joints[static_cast<std::size_t>(i)]; }
  /// Body i (0 … n−1).
  const ChainBody& body(int i) const { return spec_.bodies[static_cast<std::size_t>(i)]; }
  /// Constants of joint i.
  const JointCache& cache(int i) const { return cache_[static_cast<std::size_t>(i)]; }
  /// Gravity as the base's spatial acceleration a_g (6) [m/s²]; recursions start at −a_g.
  const spatial::Vector6& gravity_acceleration() const { return a_grav_; }
  /// Armature of every joint (n) [kg·m² or kg].
  const Eigen::VectorXd& armature() const { return armature_; }
  /// Standard parameters π_std (p_std): body 0's ten, …, body n−1's ten, then the armatures.
  const Eigen::VectorXd& parameters() const { return parameters_; }
  /// Names of the standard parameters, e.g. "panda_link3.Ixz", "panda_joint3.armature".
  const std::vector<std::string>& parameter_names() const { return names_; }
  /// Joint names, base to tip.
  std::vector<std::string> joint_names() const;

 private:
  ChainSpec spec_;
  int n_ = 0;
  std::vector<JointCache> cache_;
  spatial::Vector6 a_grav_;
  Eigen::VectorXd armature_, parameters_;
  std::vector<std::string> names_;
};

/// Workspace and outputs of the algorithms, sized once for one ChainModel. Not shared between
/// threads: give every thread its own. An algorithm writes its own output and may overwrite
/// others it uses on the way (forward_dynamics and forward_dynamics_cholesky also write M, L,
/// ldl_* and nle) and the workspace (every algorithm writes X); an input may be another
/// algorithm's output (e.g. forward_dynamics(model, data, q, dq, data.tau)) but not one of its own.
struct ChainData {
  /// Sizes everything for `model` (allocates; not real-time).
  explicit ChainData(const ChainModel& model);

  int n = 0;  ///< Number of joints.
  // Kinematics (forward_kinematics and every algorithm's forward pass).
  std::vector<spatial::Transform> X;   ///< ⁱX_λ(i)(q_i): parent (or base) → body i (n).
  std::vector<spatial::Transform> X0;  ///< ⁱX_base(q): base → body i (n) (forward_kinematics).
  std::vector<spatial::Vector6> v, acc, f;  ///< Body velocities, accelerations, forces (n each).
  std::vector<spatial::Params10> Ic;        ///< Composite inertias (crba) (n).
  Eigen::Matrix<double, 6, Eigen::Dynamic> J, Jd;  ///< Jacobian columns and their rates (6×n).
  // ABA and Coriolis workspace.
  std::vector<spatial::Matrix6> IA, BC;    ///< Articulated / composite 6×6 matrices (n each).
  std::vector<spatial::Vector6> pA, U, c;  ///< Bias forces, IA·S, velocity products (n each).
  Eigen::VectorXd D, u;                    ///< ABA pivots and reduced torques (n).
  Eigen::VectorXd zero;                    ///< Zeros (n): the RNEA's q̈ in nonlinear_effects.

  // Outputs.
  Eigen::VectorXd tau;  ///< rnea: M ddq + C dq + g (n) [N·m or N].
  Eigen::VectorXd g;    ///< gravity: g(q) (n) [N·m or N].
  Eigen::VectorXd nle;  ///< nonlinear_effects: C(q, dq) dq + g(q) (n).
  Eigen::VectorXd ddq;  ///< forward_dynamics: M⁻¹(tau − C dq − g) (n) [rad/s² or m/s²].
  Eigen::MatrixXd M;    ///< crba: M(q) (n×n, both triangles) [kg·m²].
  /// forward_dynamics_cholesky: M = L D Lᵀ, L unit lower triangular; its strictly lower part
  /// (n×n; the diagonal and upper part are not used).
  Eigen::MatrixXd L;
  Eigen::VectorXd ldl_d, ldl_d_inv;  ///< forward_dynamics_cholesky: D and 1/D (n).
  Eigen::VectorXd ldl_row;           ///< forward_dynamics_cholesky workspace (n).
  Eigen::MatrixXd C;                 ///< coriolis_matrix: C(q, dq), Christoffel form (n×n).
  /// Regressors (n × p_std). Entries that are structurally zero (row k, body i < k; the
  /// armature columns off the diagonal) are set at construction and never written.
  Eigen::MatrixXd Y_SL;  ///< Y_SL π = M a + C(q, dq) v + g.
  Eigen::MatrixXd Y_p;   ///< Y_p π = M dq.
  Eigen::MatrixXd Y_h;   ///< Y_h π = g − Cᵀ(q, dq) dq.
};

/// Joint transforms X and absolute placements X0 at q (n). Returns data.X0.
const std::vector<spatial::Transform>& forward_kinematics(const ChainModel& model, ChainData& data,
                                                          const VectorCRef& q);

/// Inverse dynamics (recursive Newton–Euler with gravity): τ = M ddq + C dq + g, armature
/// included. Returns data.tau.
const Eigen::VectorXd& rnea(const ChainModel& model, ChainData& data, const VectorCRef& q,
                            const VectorCRef& dq, const VectorCRef& ddq);

/// C(q, dq) dq + g(q) (RNEA with ddq = 0). Returns data.nle.
const Eigen::VectorXd& nonlinear_effects(const ChainModel& model, ChainData& data,
                                         const VectorCRef& q, const VectorCRef& dq);

/// Gravity torque g(q). Returns data.g.
const Eigen::VectorXd& gravity(const ChainModel& model, ChainData& data, const VectorCRef& q);

/// Joint-space inertia M(q) (composite rigid body algorithm), armature on the diagonal, both
/// triangles written. Returns data.M.
const Eigen::MatrixXd& crba(const ChainModel& model, ChainData& data, const VectorCRef& q);

/// Coriolis matrix C(q, dq) in Christoffel form (Ṁ = C + Cᵀ, C(q, x) y = C(q, y) x), by the
/// O(n²) algorithm of Echeandia & Wensing (docs/theory.md §10.3). Returns data.C.
const Eigen::MatrixXd& coriolis_matrix(const ChainModel& model, ChainData& data,
                                       const VectorCRef& q, const VectorCRef& dq);

/// Forward dynamics ddq = M⁻¹ (tau − C dq − g): forward_dynamics_cholesky, the faster of the two
/// on the Panda (n = 7, docs/performance.md); leaves M in data.M. Returns data.ddq.
const Eigen::VectorXd& forward_dynamics(const ChainModel& model, ChainData& data,
                                        const VectorCRef& q, const VectorCRef& dq,
                                        const VectorCRef& tau);

/// Forward dynamics by the articulated-body algorithm (Featherstone). Returns data.ddq.
const Eigen::VectorXd& aba(const ChainModel& model, ChainData& data, const VectorCRef& q,
                           const VectorCRef& dq, const VectorCRef& tau);

/// Forward dynamics by CRBA, RNEA (ddq = 0) and a square-root-free Cholesky (L D Lᵀ) solve;
/// leaves M in data.M and its factors in data.L and data.ldl_d. Returns data.ddq.
const Eigen::VectorXd& forward_dynamics_cholesky(const ChainModel& model, ChainData& data,
                                                 const VectorCRef& q, const VectorCRef& dq,
                                                 const VectorCRef& tau);

/// Slotine–Li regressor Y_SL(q, dq, v, a) (n × p_std): Y_SL π = M a + C(q, dq) v + g.
/// With v = dq it is the classic torque regressor. Returns data.Y_SL.
const Eigen::MatrixXd& slotine_li_regressor(const ChainModel& model, ChainData& data,
                                            const VectorCRef& q, const VectorCRef& dq,
                                            const VectorCRef& v, const VectorCRef& a);

/// Momentum regressor Y_p(q, dq) (n × p_std): Y_p π = M dq. Returns data.Y_p.
const Eigen::MatrixXd& momentum_regressor(const ChainModel& model, ChainData& data,
                                          const VectorCRef& q, const VectorCRef& dq);

/// Remainder regressor Y_h(q, dq) (n × p_std): Y_h π = g − Cᵀ(q, dq) dq (so that
/// d/dt(M dq) = τ − Y_h π). Returns data.Y_h.
const Eigen::MatrixXd& remainder_regressor(const ChainModel& model, ChainData& data,
                                           const VectorCRef& q, const VectorCRef& dq);

/// Y_SL, Y_p and Y_h from one forward pass (cheaper than the three calls): writes data.Y_SL,
/// data.Y_p and data.Y_h.
void regressors(const ChainModel& model, ChainData& data, const VectorCRef& q, const VectorCRef& dq,
                const VectorCRef& v, const VectorCRef& a);

}  // namespace cadapt
