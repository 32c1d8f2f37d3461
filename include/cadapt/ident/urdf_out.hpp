#pragma once
/// @file urdf_out.hpp
/// `cadapt identify --urdf-out FILE` (docs/identification.md): the configured URDF with the
/// feasible fit's bodies and friction, for MuJoCo, Pinocchio or Gazebo. Not real-time code.

#include <string>

#include "cadapt/ident/feasible.hpp"

namespace cadapt {

/// The URDF document `xml` (the one `map.chain` was loaded from) with, for every chain body b,
/// the `<inertial>` of its link replaced by the feasible fit's body (mass, centre of mass as
/// the origin, rpy 0, the inertia about the centre of mass in the link frame's axes), the
/// `<inertial>` of the links merged into it (fixed joints, locked branches) removed (their mass
/// is part of the body's), and `damping="fv_i" friction="fc_i"` on joint i's `<dynamics>` (made
/// if missing, its other attributes kept; fc: the mean of the two levels when asymmetric).
/// Everything else is kept; XML comments say what was changed, that the unidentifiable directions
/// keep the URDF's values and the armatures (URDF has no field for them). Throws
/// std::invalid_argument for a document that is not a URDF or lacks a link or joint of the chain.
std::string identified_urdf(const std::string& xml, const StandardMap& map,
                            const FeasibleResult& fit);

/// The checks of `--urdf-out FILE` before anything runs: the configuration is a URDF arm
/// (`urdf_arm`), FILE is not the input URDF `input` (the same file by path or by identity), its
/// folder exists and FILE is not a folder. Throws std::invalid_argument naming --urdf-out.
void check_urdf_out(const std::string& file, bool urdf_arm, const std::string& input);

/// `text` into `file` through a temporary file beside it (FILE.tmp-<pid>) renamed into place:
/// a reader never sees a partial file. Throws std::runtime_error if it cannot be written.
void write_file_atomically(const std::string& file, const std::string& text);

}  // namespace cadapt
