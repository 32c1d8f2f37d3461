// The MuJoCo backend (compiled only when find_package(mujoco) succeeds; otherwise
// src/sim/mujoco_plant_stub.cpp).
#include "cadapt/sim/mujoco_plant.hpp"

#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <vector>

#include "cadapt/io/input_file.hpp"

namespace cadapt {

bool mujoco_available() { return true; }

struct MujocoPlant::Impl {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::vector<int> qadr, vadr;  // qpos / qvel address of each joint
  int bad_warnings = 0;         // MuJoCo's bad-qpos/qvel/qacc warnings seen so far

  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  int bad_count() const {
    return d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number +
           d->warning[mjWARN_BADQACC].number;
  }
};

std::unique_ptr<MujocoPlant::Impl> MujocoPlant::load(const std::string& xml,
                                                     const std::string& file,
                                                     const std::string& origin) {
  if (xml.size() > kMaxMjcfBytes) {
    throw std::invalid_argument(fmt::format("{}: {} bytes of MJCF; at most {} bytes (16 MiB)",
                                            origin, xml.size(), kMaxMjcfBytes));
  }
  // From memory through a one-file virtual file system (about 2 MB: on the heap). A model read
  // from a file is named as if it were in that file's folder, where MuJoCo looks for the files
  // it includes and its meshes; the name's own part is one no included file has (MuJoCo's file
  // system keys its files by that part alone).
  const std::string name =
      file.empty() ? std::string("cadapt_model.xml")
                   : (std::filesystem::path(file).parent_path() /
                      (".cadapt-vfs-" + std::filesystem::path(file).filename().string()))
                         .string();
  auto impl = std::make_unique<Impl>();
  char error[1024] = "";
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("MuJoCo: cannot create a virtual file for " + origin);
  }
  const int i = mj_findFileVFS(vfs.get(), name.c_str());
  if (i < 0) throw std::runtime_error("MuJoCo: cannot find the virtual file of " + origin);
  std::memcpy(vfs->filedata[i], xml.data(), xml.size());
  impl->m = mj_loadXML(name.c_str(), vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (!impl->m) {
    // MuJoCo's message spans lines ("XML Error: ...\n\nElement 'x', line 3\n"): make it one.
    std::string msg;
    for (const char* c = error; *c; ++c) {
      const bool space = *c == '\n' || *c == '\r' || *c == ' ' || *c == '\t';
      if (!space) {
        msg += *c;
      } else if (!msg.empty() && msg.back() != ' ') {
        msg += ' ';
      }
    }
    while (!msg.empty() && msg.back() == ' ') msg.pop_back();
    throw std::invalid_argument(fmt::format("{}: MuJoCo: {}", origin, msg));
  }
  impl->d = mj_makeData(impl->m);
  if (!impl->d) throw std::runtime_error("MuJoCo: mj_makeData failed for " + origin);
  return impl;
}

MujocoPlant::MujocoPlant(const std::string& xml, std::shared_ptr<const FrictionModel> friction,
                         Vec torque_limits, const std::string& origin)
    : MujocoPlant(load(xml, "", origin), std::move(friction), std::move(torque_limits), origin) {}

std::unique_ptr<MujocoPlant> MujocoPlant::from_file(const std::string& path,
                                                    std::shared_ptr<const FrictionModel> friction,
                                                    Vec torque_limits) {
  const std::string origin = "plant.model_file: " + printable_name(path);
  std::string xml;
  try {
    // Read here, as every input file is (a FIFO or a device is refused without blocking), and
    // handed to MuJoCo as text: MuJoCo never opens the path itself.
    xml = read_input_file(path, "MJCF file", kMaxMjcfBytes);
  } catch (const InputFileError& e) {
    throw std::invalid_argument("plant.model_file: " + std::string(e.what()));
  }
  return std::unique_ptr<MujocoPlant>(new MujocoPlant(load(xml, path, origin), std::move(friction),
                                                      std::move(torque_limits), origin));
}

MujocoPlant::MujocoPlant(std::unique_ptr<Impl> impl, std::shared_ptr<const FrictionModel> friction,
                         Vec torque_limits, const std::string& origin)
    : impl_(std::move(impl)), friction_(std::move(friction)), limits_(std::move(torque_limits)) {
  mjModel* m = impl_->m;
  const int n = static_cast<int>(limits_.size());
  if (friction_->num_joints() != n) {
    throw std::invalid_argument(fmt::format("plant: friction model has {} joints, robot has {}",
                                            friction_->num_joints(), n));
  }
  check_torque_limits(limits_, n);
  if (m->njnt != n || m->nv != n) {
    throw std::invalid_argument(
        fmt::format("{}: expected {} hinge or slide joints ({} degrees of freedom), found {} "
                    "joints and {} degrees "
                    "of freedom",
                    origin, n, n, m->njnt, m->nv));
  }
  for (int j = 0; j < n; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE && m->jnt_type[j] != mjJNT_SLIDE) {
      throw std::invalid_argument(fmt::format(
          "{}: joint {} is neither a hinge nor a slide (only those are supported)", origin, j));
    }
    impl_->qadr.push_back(m->jnt_qposadr[j]);
    impl_->vadr.push_back(m->jnt_dofadr[j]);
  }
  // Our integrator; the torque goes in through qfrc_applied, so actuators are switched off.
  m->opt.integrator = mjINT_RK4;
  m->opt.disableflags |= mjDSBL_ACTUATION;
  q_ = dq_ = tau_applied_ = v_ = f_ = Vec::Zero(n);
  reset(q_, dq_, 0.0);
}

MujocoPlant::~MujocoPlant() = default;

void MujocoPlant::set_integrator(MujocoIntegrator integrator) {
  impl_->m->opt.integrator = integrator == MujocoIntegrator::kEuler      ? mjINT_EULER
                             : integrator == MujocoIntegrator::kImplicit ? mjINT_IMPLICIT
                                                                         : mjINT_RK4;
}

void MujocoPlant::reset(const VecCRef& q0, const VecCRef& dq0, double t0) {
  mjData* d = impl_->d;
  mj_resetData(impl_->m, d);
  for (int j = 0; j < num_joints(); ++j) {
    d->qpos[impl_->qadr[j]] = q0[j];
    d->qvel[impl_->vadr[j]] = dq0[j];
  }
  d->time = t0;
  q_ = q0;
  dq_ = dq0;
  t_ = t0;
  tau_applied_.setZero();
  friction_->reset();  // LuGre's bristle state; a no-op for static models
  impl_->bad_warnings = impl_->bad_count();
}

void MujocoPlant::step(const VecCRef& tau, double dt, int substeps) {
  mjModel* m = impl_->m;
  mjData* d = impl_->d;
  const int n = num_joints();
  const int* vadr = impl_->vadr.data();
  tau_applied_ = tau.cwiseMax(-limits_).cwiseMin(limits_);
  const double h = dt / substeps;
  m->opt.timestep = h;
  for (int i = 0; i < substeps; ++i) {
    // Friction from the velocity at the start of the step, held over its RK4 stages.
    for (int j = 0; j < n; ++j) v_[j] = d->qvel[vadr[j]];
    friction_->torque(t_, v_, f_);
    for (int j = 0; j < n; ++j) d->qfrc_applied[vadr[j]] = tau_applied_[j] - f_[j];
    mj_step(m, d);
    // Friction state (LuGre) over the step at the new velocity, as the analytic plant does.
    for (int j = 0; j < n; ++j) v_[j] = d->qvel[vadr[j]];
    friction_->advance(t_, v_, h);
    t_ += h;
  }
  for (int j = 0; j < n; ++j) {
    q_[j] = d->qpos[impl_->qadr[j]];
    dq_[j] = d->qvel[vadr[j]];
  }
  if (impl_->bad_count() != impl_->bad_warnings) {
    // MuJoCo found a non-finite or huge state and reset its data: report divergence instead.
    impl_->bad_warnings = impl_->bad_count();
    q_.setConstant(std::numeric_limits<double>::quiet_NaN());
    dq_.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
}

void MujocoPlant::dynamics(const VecCRef& q, const VecCRef& dq, MatRef M, VecRef bias) {
  mjModel* m = impl_->m;
  mjData* d = impl_->d;
  const int n = num_joints();
  const std::vector<double> qpos(d->qpos, d->qpos + m->nq), qvel(d->qvel, d->qvel + m->nv);
  for (int j = 0; j < n; ++j) {
    d->qpos[impl_->qadr[j]] = q[j];
    d->qvel[impl_->vadr[j]] = dq[j];
  }
  mj_forward(m, d);
  std::vector<mjtNum> full(static_cast<std::size_t>(m->nv) * m->nv);
  mj_fullM(m, full.data(), d->qM);
  for (int r = 0; r < n; ++r) {
    bias[r] = d->qfrc_bias[impl_->vadr[r]];
    for (int c = 0; c < n; ++c) {
      M(r, c) = full[static_cast<std::size_t>(impl_->vadr[r]) * m->nv + impl_->vadr[c]];
    }
  }
  std::copy(qpos.begin(), qpos.end(), d->qpos);
  std::copy(qvel.begin(), qvel.end(), d->qvel);
}

}  // namespace cadapt
