#pragma once
/// @file urdf.hpp
/// A serial chain from a URDF description (urdfdom), docs/theory.md §10.6.
///
/// The chain runs from the base link (default: the URDF root) to the tip link (default: follow
/// the moving joints from the base while there is exactly one; stop at the link where they
/// branch, e.g. a gripper's fingers, or at the last one). Revolute, continuous and prismatic
/// joints with any origin and axis; fixed joints merge their child into the parent body; every
/// joint off the chain (fingers, mimic joints, other branches) is locked at 0 and its links are
/// merged into the chain body they hang from (they are still attached mass). Links above or
/// beside the base are the ground. Visual, collision, transmission and Gazebo elements are
/// ignored (meshes are never opened).
///
/// Loading is not real-time code; it throws UrdfError for anything that is not a usable arm.

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

#include "cadapt/model/chain.hpp"

namespace cadapt {

/// A URDF that cannot be loaded as an arm: the message names the file, link or joint, the value
/// found and what was expected (the command line maps it to exit status 2).
class UrdfError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Largest URDF file or string accepted [bytes].
inline constexpr std::size_t kMaxUrdfBytes = std::size_t{16} << 20;
/// Deepest nesting of XML elements accepted (a URDF needs about 6).
inline constexpr std::size_t kMaxUrdfNesting = 64;
/// Most moving joints on a chain (the base parameters' QR grows as the cube of it).
inline constexpr int kMaxChainJoints = 64;

/// The range of a link's mass accepted [kg] (0 too: a massless frame). A microgram to a thousand
/// tonnes covers every arm; beyond, the mass matrix and the gains derived from it leave what
/// double precision holds (1e150 kg overflows M's Cholesky factor, 1e-300 kg underflows it).
inline constexpr double kLinkMassMin = 1e-9;
inline constexpr double kLinkMassMax = 1e6;
/// Largest principal moment of a link's inertia accepted [kg·m²] (the same reasoning).
inline constexpr double kLinkInertiaMax = 1e6;
/// Least inertia (or mass, for a slide) a chain joint must move at q = 0 [kg·m² or kg]: a
/// milligram at a millimetre. Below, the arm has nothing to control at that joint.
inline constexpr double kJointInertiaMin = 1e-12;

/// What loading does with a link inertia outside the physical set (docs/theory.md §10.6): the
/// principal moments must satisfy the triangle inequality (which makes them ≥ 0 too).
enum class InertiaCheck {
  strict,  ///< Refuse any violation beyond round-off (relative 1e-9).
  repair,  ///< Replace a small one (≤ kInertiaRepairLimit) by the nearest physical inertia.
};

/// Largest violation `InertiaCheck::repair` repairs: the repair's change of the inertia relative
/// to the inertia, ‖I′ − I‖_F / ‖I‖_F (CAD exports are off by a few per cent; beyond 10 % the
/// numbers are not an inertia with a rounding error but something else).
inline constexpr double kInertiaRepairLimit = 0.1;

/// Choices for building the chain from a URDF.
struct UrdfOptions {
  std::string base_link;  ///< Fixed link the chain starts at (empty: the root link).
  std::string tip_link;   ///< Link the chain ends at (empty: the default rule above).
  /// Acceleration of gravity in the root link's frame [m/s²] (URDF has none; −z, 9.81).
  spatial::Vector3 gravity = spatial::Vector3(0.0, 0.0, -9.81);
  /// Rotor inertia per chain joint, base to tip (empty: zeros) [kg·m² or kg].
  std::vector<double> armature;
  /// Link inertias outside the physical set: refused, or repaired with a warning
  /// (ChainSpec::warnings).
  InertiaCheck inertia_check = InertiaCheck::repair;
};

/// The chain description of a URDF document (before ChainModel's precomputation, so a caller
/// can adjust it, e.g. the armature). `source` names the document in messages. Throws UrdfError.
ChainSpec urdf_chain_spec(const std::string& xml, const UrdfOptions& options = {},
                          const std::string& source = "URDF");

/// The chain of a URDF document. Throws UrdfError.
ChainModel load_urdf_string(const std::string& xml, const UrdfOptions& options = {});

/// The chain of a URDF file (at most kMaxUrdfBytes). Throws UrdfError (also for a missing,
/// unreadable or oversized file).
ChainModel load_urdf_file(const std::string& path, const UrdfOptions& options = {});

/// The contents of a URDF file: a regular file of at most kMaxUrdfBytes, read as
/// cadapt/io/input_file.hpp reads every input file (a FIFO or a device is refused without
/// blocking on it). Throws UrdfError naming the file.
std::string read_urdf_file(const std::string& path);

}  // namespace cadapt
