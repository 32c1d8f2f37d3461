// From a parsed URDF tree to a ChainSpec (docs/theory.md §10.6): choose the base and the tip,
// walk the tree once giving every link the chain body it is rigidly attached to (fixed joints
// and off-chain joints locked at 0), merge the links' inertias into those bodies, and express
// gravity in the base frame.

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>

#include "urdf_internal.hpp"

namespace cadapt::detail {
namespace {

using spatial::Matrix3;
using spatial::Params10;
using spatial::Transform;
using spatial::Vector3;
using urdf::Joint;
using urdf::Link;

const Link& link_named(const urdf::ModelInterface& model, const std::string& name,
                       const std::string& role, const std::string& source) {
  const auto it = model.links_.find(name);
  if (it == model.links_.end()) {
    throw UrdfError(source + ": " + role + " '" + name + "' is not a link of robot '" +
                    model.getName() + "'");
  }
  return *it->second;
}

const Link& child_of(const urdf::ModelInterface& model, const Joint& j) {
  return *model.links_.at(j.child_link_name);
}

// The moving joints below `link` reached through non-moving joints only. (Iterative, as every
// walk over the tree here: a hostile file can nest links as deep as its size allows.)
void next_moving(const urdf::ModelInterface& model, const Link& link,
                 std::vector<const Joint*>& out) {
  std::vector<const Link*> todo{&link};
  while (!todo.empty()) {
    const Link* l = todo.back();
    todo.pop_back();
    for (const auto& j : l->child_joints) {
      if (is_moving(*j)) {
        out.push_back(j.get());
      } else {
        todo.push_back(&child_of(model, *j));
      }
    }
  }
}

// Links below `link` that a chain could end at: children of a moving joint with no moving
// joint below them.
void moving_leaves(const urdf::ModelInterface& model, const Link& link,
                   std::vector<std::string>& out) {
  std::vector<const Link*> todo{&link};
  while (!todo.empty()) {
    const Link* l = todo.back();
    todo.pop_back();
    std::vector<const Joint*> next;
    next_moving(model, *l, next);
    for (const Joint* j : next) {
      const Link& child = child_of(model, *j);
      std::vector<const Joint*> below;
      next_moving(model, child, below);
      if (below.empty()) {
        out.push_back(child.name);
      } else {
        todo.push_back(&child);
      }
    }
  }
}

// Default tip: follow the moving joints from the base while there is exactly one; stop where
// they branch (a gripper's fingers) or end. A branch before the first joint is an error.
std::string default_tip(const urdf::ModelInterface& model, const Link& base,
                        const std::string& source) {
  const Link* link = &base;
  int joints = 0;
  for (;;) {
    std::vector<const Joint*> next;
    next_moving(model, *link, next);
    if (next.empty()) break;
    if (next.size() > 1) {
      if (joints > 0) break;
      std::vector<std::string> leaves;
      moving_leaves(model, base, leaves);
      throw UrdfError(source + ": the moving joints branch at link '" + link->name +
                      "' (no single tip): choose the tip link among " + join_names(leaves));
    }
    link = &child_of(model, *next.front());
    ++joints;
  }
  if (joints == 0) {
    throw UrdfError(source + ": no moving joint below base link '" + base.name + "'");
  }
  return link->name;
}

// Joints from `base` down to `tip`, in that order.
std::vector<const Joint*> path_joints(const urdf::ModelInterface& model, const Link& base,
                                      const Link& tip, const std::string& source) {
  std::vector<const Joint*> path;
  for (const Link* l = &tip; l != &base;) {
    if (!l->parent_joint) {
      throw UrdfError(source + ": tip link '" + tip.name + "' is not below base link '" +
                      base.name + "'");
    }
    path.push_back(l->parent_joint.get());
    l = &*model.links_.at(l->parent_joint->parent_link_name);
  }
  std::reverse(path.begin(), path.end());
  return path;
}

JointLimits limits_of(const Joint& j, const std::string& where) {
  JointLimits l;
  if (!j.limits) return l;
  const auto& u = *j.limits;
  if (j.type != Joint::CONTINUOUS && u.lower < u.upper) {
    l.has_position = true;
    l.lower = u.lower;
    l.upper = u.upper;
  } else if (j.type != Joint::CONTINUOUS && u.lower > u.upper) {
    throw UrdfError(where + ": lower limit " + number(u.lower) + " > upper limit " +
                    number(u.upper) + ": expected lower <= upper");
  }
  if (u.velocity < 0.0 || u.effort < 0.0) {
    throw UrdfError(where + ": negative velocity or effort limit: expected >= 0");
  }
  l.has_velocity = u.velocity > 0.0;  // urdfdom reads an absent value as 0
  if (l.has_velocity) l.velocity = u.velocity;
  l.has_effort = u.effort > 0.0;
  if (l.has_effort) l.effort = u.effort;
  return l;
}

ChainJoint chain_joint(const Joint& j, const Transform& parent_in_owner,
                       const std::string& source) {
  const std::string where = source + ": joint '" + j.name + "'";
  if (j.mimic) {
    throw UrdfError(where + " mimics joint '" + j.mimic->joint_name +
                    "': a mimic joint cannot be on the chain (choose another tip link)");
  }
  ChainJoint c;
  c.name = j.name;
  c.type = j.type == Joint::PRISMATIC
               ? JointType::prismatic
               : (j.type == Joint::CONTINUOUS ? JointType::continuous : JointType::revolute);
  c.axis = Vector3(j.axis.x, j.axis.y, j.axis.z).normalized();
  c.origin = pose_transform(j.parent_to_joint_origin_transform) * parent_in_owner;
  c.limits = limits_of(j, where);
  return c;
}

// Where every link below the base sits: the chain body it is attached to (−1: the ground) and
// its frame relative to that body's frame.
struct Placement {
  int owner = -1;
  Transform X;  // ᴸX_owner
};

struct Walk {
  const urdf::ModelInterface& model;
  const std::map<const Joint*, int>& chain_index;
  const std::string& source;
  ChainSpec& spec;
  std::map<std::string, Placement> placed;

  void visit(const Link& base) {
    std::vector<std::pair<const Link*, Placement>> todo{{&base, Placement{}}};
    while (!todo.empty()) {
      const auto [link, here] = todo.back();
      todo.pop_back();
      placed[link->name] = here;
      for (const auto& j : link->child_joints) {
        const auto it = chain_index.find(j.get());
        Placement child;
        if (it != chain_index.end()) {
          spec.joints[static_cast<std::size_t>(it->second)] = chain_joint(*j, here.X, source);
          child.owner = it->second;
        } else {
          // Fixed, or off the chain and locked at 0: rigidly part of the same body.
          if (j->type != Joint::FIXED) spec.locked_joints.push_back(j->name);
          child.owner = here.owner;
          child.X = pose_transform(j->parent_to_joint_origin_transform) * here.X;
        }
        todo.emplace_back(&child_of(model, *j), child);
      }
    }
  }
};

// Gravity given in the root frame, expressed in the base frame (joints above the base at 0).
Vector3 gravity_in_base(const urdf::ModelInterface& model, const Link& base, const Vector3& g) {
  Matrix3 R = Matrix3::Identity();  // base axes in root coordinates
  for (const Link* l = &base; l->parent_joint;) {
    R = pose_transform(l->parent_joint->parent_to_joint_origin_transform).E.transpose() * R;
    l = &*model.links_.at(l->parent_joint->parent_link_name);
  }
  return R.transpose() * g;
}

}  // namespace

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", '" : "'") + names[i] + "'";
  return out;
}

ChainSpec build_chain_spec(const urdf::ModelInterface& model, const UrdfOptions& options,
                           const std::string& source) {
  if (!model.getRoot()) throw UrdfError(source + ": no root link");
  const std::string base_name =
      options.base_link.empty() ? model.getRoot()->name : options.base_link;
  const Link& base = link_named(model, base_name, "base link", source);
  const std::string tip_name =
      options.tip_link.empty() ? default_tip(model, base, source) : options.tip_link;
  const Link& tip = link_named(model, tip_name, "tip link", source);

  // The chain: the moving joints on the path from the base to the tip.
  std::map<const Joint*, int> chain_index;
  for (const Joint* j : path_joints(model, base, tip, source)) {
    if (j->type == Joint::FLOATING || j->type == Joint::PLANAR || j->type == Joint::UNKNOWN) {
      throw UrdfError(source + ": joint '" + j->name +
                      "' on the chain is floating, planar or of unknown type: expected "
                      "revolute, continuous, prismatic or fixed");
    }
    if (is_moving(*j)) chain_index.emplace(j, static_cast<int>(chain_index.size()));
  }
  if (chain_index.empty()) {
    throw UrdfError(source + ": no moving joint between base link '" + base.name +
                    "' and tip link '" + tip.name + "'");
  }
  if (chain_index.size() > static_cast<std::size_t>(kMaxChainJoints)) {
    throw UrdfError(source + ": " + std::to_string(chain_index.size()) +
                    " moving joints between base link '" + base.name + "' and tip link '" +
                    tip.name + "': at most " + std::to_string(kMaxChainJoints) + " supported");
  }
  ChainSpec spec;
  spec.name = model.getName();
  spec.base_link = base.name;
  spec.tip_link = tip.name;
  spec.joints.resize(chain_index.size());
  spec.bodies.resize(chain_index.size());
  Walk walk{model, chain_index, source, spec, {}};
  walk.visit(base);

  // Bodies: every link's π carried into the frame of the body it belongs to.
  for (const auto& [j, i] : chain_index)
    spec.bodies[static_cast<std::size_t>(i)].link = j->child_link_name;
  for (const auto& [name, where] : walk.placed) {
    if (where.owner < 0) continue;  // the ground
    ChainBody& body = spec.bodies[static_cast<std::size_t>(where.owner)];
    const Params10 pi =
        link_parameters(*model.links_.at(name), source, options.inertia_check, spec.warnings);
    body.inertia += spatial::inertia_to_parent(where.X, pi);
    if (name != body.link) body.merged_links.push_back(name);
  }
  spec.gravity = gravity_in_base(model, base, options.gravity);
  if (!options.armature.empty()) {
    if (options.armature.size() != spec.joints.size()) {
      throw UrdfError(source + ": " + std::to_string(options.armature.size()) +
                      " armature values for a chain of " + std::to_string(spec.joints.size()) +
                      " joints");
    }
    for (std::size_t i = 0; i < spec.joints.size(); ++i)
      spec.joints[i].armature = options.armature[i];
  }
  return spec;
}

ChainModel checked_model(ChainSpec spec, const std::string& source) {
  const auto n = spec.joints.size();
  // Each joint must move some mass (a massless link is fine when a link beyond it has mass).
  double beyond = 0.0;
  for (std::size_t i = n; i-- > 0;) {
    beyond += spec.bodies[i].inertia[0];
    if (!(beyond > 0.0)) {
      throw UrdfError(source + ": joint '" + spec.joints[i].name + "' moves no mass: link '" +
                      spec.bodies[i].link +
                      "' and the links beyond it have no inertia (expected an <inertial> with "
                      "a mass > 0 on one of them)");
    }
  }
  std::unique_ptr<ChainModel> model;
  try {
    model = std::make_unique<ChainModel>(std::move(spec));
  } catch (const std::invalid_argument& e) {
    throw UrdfError(source + ": " + e.what());
  }
  // M(q0) must be positive definite; the first failing pivot names the joint.
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(model->num_joints());
  for (int i = 0; i < model->num_joints(); ++i) {
    const JointLimits& l = model->joint(i).limits;
    if (l.has_position) q0[i] = std::clamp(0.0, l.lower, l.upper);
  }
  ChainData data(*model);
  const Eigen::MatrixXd M = crba(*model, data, q0);
  const double scale = M.diagonal().cwiseAbs().maxCoeff();
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(M.rows(), M.cols());
  for (Eigen::Index j = 0; j < M.rows(); ++j) {
    const double d = M(j, j) - L.row(j).head(j).squaredNorm();
    if (!(d > 1e-12 * scale) || !(d > kJointInertiaMin)) {
      // The pivot is the inertia joint j moves with the joints before it held: none (relative
      // to the arm, or below kJointInertiaMin) leaves that joint nothing to control.
      throw UrdfError(source + ": joint '" + model->joint(static_cast<int>(j)).name +
                      "' moves no inertia about its axis at q = 0 (" + number(d) + " kg m^2, " +
                      "the mass matrix is singular; expected more than " +
                      number(std::max(1e-12 * scale, kJointInertiaMin)) +
                      "): the links it moves have no mass or inertia that turns about it");
    }
    L(j, j) = std::sqrt(d);
    for (Eigen::Index i = j + 1; i < M.rows(); ++i) {
      L(i, j) = (M(i, j) - L.row(i).head(j).dot(L.row(j).head(j))) / L(j, j);
    }
  }
  return std::move(*model);
}

}  // namespace cadapt::detail
