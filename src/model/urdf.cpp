// URDF → ChainSpec/ChainModel with urdfdom (docs/theory.md §10.6): parsing with urdfdom's
// messages captured, validation of every number, the choice of the chain, merging of fixed and
// locked links, and the final check that the arm's mass matrix is positive definite.

#include "cadapt/model/urdf.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <sstream>

#include "cadapt/io/input_file.hpp"
#include "urdf_internal.hpp"

namespace cadapt {
namespace {

using spatial::Matrix3;
using spatial::Params10;
using spatial::Transform;
using spatial::Vector3;

// urdfdom reports problems through console_bridge; collect its errors instead of printing them.
class CaptureErrors : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors.push_back(text);
  }
  std::vector<std::string> errors;
};

std::string join(const std::vector<std::string>& items, const std::string& sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

// The deepest nesting of elements in `xml` (comments, CDATA, declarations and quoted attribute
// values skipped). urdfdom's XML parser recurses once per level: a hostile file of nested tags
// would overflow the stack, so the depth is bounded before it parses.
std::size_t nesting_depth(const std::string& xml) {
  std::size_t depth = 0, deepest = 0, i = 0;
  const auto skip_past = [&](const char* end) {
    const std::size_t at = xml.find(end, i);
    i = at == std::string::npos ? xml.size() : at + std::strlen(end);
  };
  while ((i = xml.find('<', i)) != std::string::npos) {
    if (xml.compare(i, 4, "<!--") == 0) {
      skip_past("-->");
    } else if (xml.compare(i, 9, "<![CDATA[") == 0) {
      skip_past("]]>");
    } else if (xml.compare(i, 2, "<?") == 0) {
      skip_past("?>");
    } else if (xml.compare(i, 2, "<!") == 0) {
      skip_past(">");
    } else {
      const bool closing = xml.compare(i, 2, "</") == 0;
      char quote = 0;
      std::size_t k = i + 1;
      for (; k < xml.size() && (quote || xml[k] != '>'); ++k) {
        if (quote ? xml[k] == quote : (xml[k] == '"' || xml[k] == '\'')) quote = quote ? 0 : xml[k];
      }
      const bool self_closing = k < xml.size() && xml[k - 1] == '/';
      if (closing) {
        depth -= depth > 0 ? 1 : 0;
      } else if (!self_closing) {
        deepest = std::max(deepest, ++depth);
      }
      i = k;
    }
  }
  return deepest;
}

urdf::ModelInterfaceSharedPtr parse(const std::string& xml, const std::string& source) {
  if (xml.size() > kMaxUrdfBytes) {
    throw UrdfError(source + ": " + std::to_string(xml.size()) + " bytes, more than the " +
                    std::to_string(kMaxUrdfBytes) + " accepted");
  }
  if (const std::size_t depth = nesting_depth(xml); depth > kMaxUrdfNesting) {
    throw UrdfError(source + ": malformed URDF: elements nested " + std::to_string(depth) +
                    " deep, more than the " + std::to_string(kMaxUrdfNesting) + " accepted");
  }
  // console_bridge's handler is process-wide: one parse at a time.
  static std::mutex mutex;
  const std::lock_guard<std::mutex> lock(mutex);
  CaptureErrors capture;
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    capture.errors.push_back(e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  // urdfdom goes on after some errors (an unreadable number becomes 0): every error is fatal.
  if (!capture.errors.empty() || !model) {
    std::string what = capture.errors.empty() ? "not a URDF document" : join(capture.errors, "; ");
    if (what.find("No root link") != std::string::npos) what += " (a closed loop?)";
    throw UrdfError(source + ": malformed URDF: " + what);
  }
  return model;
}

template <class... T>
bool all_finite(T... x) {
  return (std::isfinite(x) && ...);
}

// Every joint: finite origin, axis and limits, a non-zero axis if it moves, one parent per
// child link (a tree, no closed loop).
void check_joints(const urdf::ModelInterface& model, const std::string& source) {
  std::map<std::string, std::string> parent_of;
  for (const auto& [name, j] : model.joints_) {
    const std::string where = source + ": joint '" + name + "'";
    const auto& p = j->parent_to_joint_origin_transform;
    if (!all_finite(p.position.x, p.position.y, p.position.z, p.rotation.x, p.rotation.y,
                    p.rotation.z, p.rotation.w)) {
      throw UrdfError(where + ": origin has a non-finite number");
    }
    if (!all_finite(j->axis.x, j->axis.y, j->axis.z)) {
      throw UrdfError(where + ": axis has a non-finite number");
    }
    if (detail::is_moving(*j) &&
        std::sqrt(j->axis.x * j->axis.x + j->axis.y * j->axis.y + j->axis.z * j->axis.z) < 1e-12) {
      throw UrdfError(where + ": axis (0 0 0): expected a non-zero direction");
    }
    if (j->limits &&
        !all_finite(j->limits->lower, j->limits->upper, j->limits->velocity, j->limits->effort)) {
      throw UrdfError(where + ": limit has a non-finite number");
    }
    if (j->parent_link_name == j->child_link_name) {
      throw UrdfError(where + ": link '" + j->child_link_name + "' is its own parent (a loop)");
    }
    const auto [it, fresh] = parent_of.emplace(j->child_link_name, name);
    if (!fresh) {
      throw UrdfError(source + ": link '" + j->child_link_name + "' is the child of joints '" +
                      it->second + "' and '" + name + "': a closed loop, not a tree");
    }
  }
}

// Rotation of urdf's (normalized) quaternion.
Matrix3 rotation(const urdf::Rotation& r) {
  Eigen::Quaterniond q(r.w, r.x, r.y, r.z);
  q.normalize();
  return q.toRotationMatrix();
}

}  // namespace

namespace detail {

bool is_moving(const urdf::Joint& j) {
  return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS ||
         j.type == urdf::Joint::PRISMATIC;
}

Transform pose_transform(const urdf::Pose& pose) {
  return Transform::from_pose(rotation(pose.rotation),
                              Vector3(pose.position.x, pose.position.y, pose.position.z));
}

Params10 link_parameters(const urdf::Link& link, const std::string& source, InertiaCheck check,
                         std::vector<std::string>& warnings) {
  if (!link.inertial) return Params10::Zero();
  const urdf::Inertial& in = *link.inertial;
  const std::string where = source + ": link '" + link.name + "'";
  const auto& o = in.origin;
  if (!all_finite(in.mass, in.ixx, in.ixy, in.ixz, in.iyy, in.iyz, in.izz, o.position.x,
                  o.position.y, o.position.z, o.rotation.x, o.rotation.y, o.rotation.z,
                  o.rotation.w)) {
    throw UrdfError(where + ": inertial has a non-finite number");
  }
  Matrix3 I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (in.mass < 0.0) {
    throw UrdfError(where + ": mass " + detail::number(in.mass) + " kg: expected > 0");
  }
  if (in.mass == 0.0) {
    // A massless frame (panda_link8, tool0): mass and inertia all zero, as if absent.
    if (I.isZero(0.0)) return Params10::Zero();
    throw UrdfError(where + ": mass 0 kg with a non-zero inertia: expected a mass > 0");
  }
  if (!(in.mass >= kLinkMassMin && in.mass <= kLinkMassMax)) {
    throw UrdfError(where + ": mass " + detail::number(in.mass) + " kg: expected 0 (a massless " +
                    "frame) or a mass in [" + detail::number(kLinkMassMin) + ", " +
                    detail::number(kLinkMassMax) + "] kg");
  }
  // Positive semi-definite and the triangle inequality: within round-off as it is; a small
  // violation repaired (with a warning) unless `check` is strict; otherwise refused.
  I = physical_inertia(I, check, where, warnings);
  const Vector3 l = Eigen::SelfAdjointEigenSolver<Matrix3>(I, Eigen::EigenvaluesOnly).eigenvalues();
  if (!(l[2] <= kLinkInertiaMax)) {
    throw UrdfError(where + ": inertia too large (principal moments " + detail::number(l[0]) +
                    ", " + detail::number(l[1]) + ", " + detail::number(l[2]) +
                    " kg m^2): expected principal moments of at most " +
                    detail::number(kLinkInertiaMax) + " kg m^2");
  }
  // π in the inertial frame (about the centre of mass), then in the link frame.
  const Params10 at_com = spatial::inertia_parameters(in.mass, Vector3::Zero(), I);
  return spatial::inertia_to_parent(pose_transform(in.origin), at_com);
}

std::string number(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

}  // namespace detail

std::string read_urdf_file(const std::string& path) {
  try {
    return read_input_file(path, "URDF file", kMaxUrdfBytes);
  } catch (const InputFileError& e) {
    throw UrdfError(e.what());
  }
}

ChainSpec urdf_chain_spec(const std::string& xml, const UrdfOptions& options,
                          const std::string& source) {
  const urdf::ModelInterfaceSharedPtr model = parse(xml, source);
  check_joints(*model, source);
  return detail::build_chain_spec(*model, options, source);
}

ChainModel load_urdf_string(const std::string& xml, const UrdfOptions& options) {
  return detail::checked_model(urdf_chain_spec(xml, options, "URDF"), "URDF");
}

ChainModel load_urdf_file(const std::string& path, const UrdfOptions& options) {
  const std::string source = "URDF file '" + printable_name(path) + "'";
  return detail::checked_model(urdf_chain_spec(read_urdf_file(path), options, source), source);
}

}  // namespace cadapt
