#pragma once
// Pieces of the URDF loader shared by src/model/urdf.cpp and urdf_chain.cpp (not installed).

#include <urdf_model/model.h>

#include <string>
#include <vector>

#include "cadapt/model/urdf.hpp"

namespace cadapt::detail {

/// Revolute, continuous or prismatic.
bool is_moving(const urdf::Joint& j);
/// ᴸX_P of a child frame L whose pose in its parent P is `pose`.
spatial::Transform pose_transform(const urdf::Pose& pose);
/// π of a link in its own frame (zero without inertia); throws UrdfError if unphysical. An
/// inertia slightly outside the physical set is repaired (physical_inertia) unless `check` is
/// strict; the repair's message is appended to `warnings`.
spatial::Params10 link_parameters(const urdf::Link& link, const std::string& source,
                                  InertiaCheck check, std::vector<std::string>& warnings);
/// The rotational inertia `I` (about the centre of mass) if its principal moments satisfy the
/// triangle inequality within round-off (a point mass, all zero, does); else, if `check` is
/// repair and the nearest physical inertia (Frobenius norm: the same principal axes, the moments
/// projected, nearest_physical_moments) differs by at most kInertiaRepairLimit, that one, with a
/// warning naming `where`, the moments found and made; otherwise throws UrdfError.
spatial::Matrix3 physical_inertia(const spatial::Matrix3& I, InertiaCheck check,
                                  const std::string& where, std::vector<std::string>& warnings);
/// The Euclidean projection of principal moments onto {λ : λ_i + λ_j ≥ λ_k for all i, j, k}.
spatial::Vector3 nearest_physical_moments(const spatial::Vector3& l);
/// 'a', 'b', 'c' for messages.
std::string join_names(const std::vector<std::string>& names);
/// A number for messages (6 significant digits).
std::string number(double x);
/// The chain of a parsed (and joint-checked) URDF.
ChainSpec build_chain_spec(const urdf::ModelInterface& model, const UrdfOptions& options,
                           const std::string& source);
/// ChainModel(spec) with its errors as UrdfError, then the check that M(q0) is positive
/// definite (q0: zero clamped into the limits), naming the first joint that moves no inertia.
ChainModel checked_model(ChainSpec spec, const std::string& source);

}  // namespace cadapt::detail
