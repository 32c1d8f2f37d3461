// ChainModel (validation, precomputation), ChainData, forward kinematics.

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "chain_internal.hpp"

namespace cadapt {
namespace {

using spatial::Matrix3;
using spatial::Vector3;

void check(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

template <class Derived>
bool finite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

void validate_joint(const ChainJoint& j, const std::string& what) {
  check(!j.name.empty(), what + ": empty name");
  check(finite(j.axis) && std::abs(j.axis.norm() - 1.0) < 1e-9,
        what + " '" + j.name + "': axis must be a unit vector");
  check(finite(j.origin.E) && finite(j.origin.r),
        what + " '" + j.name + "': origin must be finite");
  check((j.origin.E.transpose() * j.origin.E - Matrix3::Identity()).cwiseAbs().maxCoeff() < 1e-9 &&
            j.origin.E.determinant() > 0.0,
        what + " '" + j.name + "': origin rotation must be orthonormal");
  check(std::isfinite(j.armature) && j.armature >= 0.0,
        what + " '" + j.name + "': armature must be finite and >= 0");
  const JointLimits& l = j.limits;
  check(!l.has_position || (std::isfinite(l.lower) && std::isfinite(l.upper) && l.lower <= l.upper),
        what + " '" + j.name + "': position limits must be finite with lower <= upper");
  check(!l.has_velocity || (std::isfinite(l.velocity) && l.velocity >= 0.0),
        what + " '" + j.name + "': velocity limit must be finite and >= 0");
  check(!l.has_effort || (std::isfinite(l.effort) && l.effort >= 0.0),
        what + " '" + j.name + "': effort limit must be finite and >= 0");
}

ChainModel::JointCache make_cache(const ChainJoint& j) {
  ChainModel::JointCache c;
  c.type = j.type;
  c.E0 = j.origin.E;
  c.r0 = j.origin.r;
  const Matrix3 S = spatial::skew(j.axis);
  c.P = -S * c.E0;
  c.Q = S * S * c.E0;
  c.axis_parent = c.E0.transpose() * j.axis;
  c.S.setZero();
  if (j.type == JointType::prismatic) {
    c.S.tail<3>() = j.axis;
  } else {
    c.S.head<3>() = j.axis;
  }
  return c;
}

}  // namespace

ChainModel::ChainModel(ChainSpec spec) : spec_(std::move(spec)) {
  n_ = static_cast<int>(spec_.joints.size());
  check(n_ >= 1, "chain '" + spec_.name + "': no moving joint");
  check(spec_.bodies.size() == spec_.joints.size(),
        "chain '" + spec_.name + "': " + std::to_string(spec_.bodies.size()) + " bodies for " +
            std::to_string(n_) + " joints (expected one body per joint)");
  check(finite(spec_.gravity), "chain '" + spec_.name + "': gravity must be finite");
  std::set<std::string> joint_names, link_names;
  for (int i = 0; i < n_; ++i) {
    const ChainJoint& j = joint(i);
    validate_joint(j, "joint " + std::to_string(i));
    check(joint_names.insert(j.name).second, "joint '" + j.name + "' appears twice");
    const ChainBody& b = body(i);
    check(!b.link.empty(), "body of joint '" + j.name + "': empty link name");
    check(link_names.insert(b.link).second, "link '" + b.link + "' appears twice");
    check(finite(b.inertia), "link '" + b.link + "': inertial parameters must be finite");
    check(b.inertia[0] >= 0.0, "link '" + b.link + "': mass must be >= 0");
  }

  cache_.reserve(static_cast<std::size_t>(n_));
  for (const ChainJoint& j : spec_.joints) cache_.push_back(make_cache(j));
  a_grav_.setZero();
  a_grav_.tail<3>() = spec_.gravity;

  armature_.resize(n_);
  parameters_.resize(num_parameters());
  static const char* const kSuffix[10] = {"m",   "mx",  "my",  "mz",  "Ixx",
                                          "Ixy", "Iyy", "Ixz", "Iyz", "Izz"};
  names_.reserve(static_cast<std::size_t>(num_parameters()));
  for (int i = 0; i < n_; ++i) {
    parameters_.segment<10>(10 * i) = body(i).inertia;
    for (const char* s : kSuffix) names_.push_back(body(i).link + "." + s);
  }
  for (int i = 0; i < n_; ++i) {
    armature_[i] = joint(i).armature;
    parameters_[10 * n_ + i] = armature_[i];
    names_.push_back(joint(i).name + ".armature");
  }
}

std::vector<std::string> ChainModel::joint_names() const {
  std::vector<std::string> out;
  for (const ChainJoint& j : spec_.joints) out.push_back(j.name);
  return out;
}

ChainData::ChainData(const ChainModel& model) : n(model.num_joints()) {
  const auto un = static_cast<std::size_t>(n);
  const int p = model.num_parameters();
  X.resize(un);
  X0.resize(un);
  v.assign(un, spatial::Vector6::Zero());
  acc.assign(un, spatial::Vector6::Zero());
  f.assign(un, spatial::Vector6::Zero());
  Ic.assign(un, spatial::Params10::Zero());
  J.setZero(6, n);
  Jd.setZero(6, n);
  IA.assign(un, spatial::Matrix6::Zero());
  BC.assign(un, spatial::Matrix6::Zero());
  pA.assign(un, spatial::Vector6::Zero());
  U.assign(un, spatial::Vector6::Zero());
  c.assign(un, spatial::Vector6::Zero());
  D.setZero(n);
  u.setZero(n);
  zero.setZero(n);
  tau.setZero(n);
  g.setZero(n);
  nle.setZero(n);
  ddq.setZero(n);
  M.setZero(n, n);
  L.setZero(n, n);
  ldl_d.setZero(n);
  ldl_d_inv.setZero(n);
  ldl_row.setZero(n);
  C.setZero(n, n);
  Y_SL.setZero(n, p);
  Y_p.setZero(n, p);
  Y_h.setZero(n, p);
}

const std::vector<spatial::Transform>& forward_kinematics(const ChainModel& model, ChainData& data,
                                                          const VectorCRef& q) {
  detail::assert_sizes(data, q);
  for (int i = 0; i < data.n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    data.X[ui] = detail::joint_transform(model.cache(i), q[i]);
    data.X0[ui] = i == 0 ? data.X[ui] : data.X[ui] * data.X0[ui - 1];
  }
  return data.X0;
}

}  // namespace cadapt
