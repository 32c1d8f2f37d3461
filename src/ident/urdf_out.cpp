// identified_urdf (docs/identification.md, --urdf-out): the configured URDF with the feasible
// fit's inertials and friction, edited with tinyxml2.

#include "cadapt/ident/urdf_out.hpp"

#include <fmt/format.h>
#include <tinyxml2.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>

namespace cadapt {
namespace {

using tinyxml2::XMLElement;

std::string num(double v) { return fmt::format("{:.17g}", v); }

std::map<std::string, XMLElement*> children(XMLElement* robot, const char* tag) {
  std::map<std::string, XMLElement*> m;
  for (XMLElement* e = robot->FirstChildElement(tag); e; e = e->NextSiblingElement(tag)) {
    if (const char* name = e->Attribute("name")) m[name] = e;
  }
  return m;
}

void remove_children(XMLElement* e, const char* tag) {
  while (XMLElement* c = e->FirstChildElement(tag)) e->DeleteChild(c);
}

XMLElement* find(const std::map<std::string, XMLElement*>& m, const std::string& name,
                 const char* what) {
  const auto it = m.find(name);
  if (it == m.end()) {
    throw std::invalid_argument(
        fmt::format("--urdf-out: the URDF has no {} '{}' of the identified chain", what, name));
  }
  return it->second;
}

// <inertial> of π (about the link frame's origin): the centre of mass as the origin, the
// inertia about it in the link frame's axes.
XMLElement* inertial(tinyxml2::XMLDocument& doc, const spatial::Params10& pi) {
  const double m = pi[0];
  const Eigen::Vector3d c = pi.segment<3>(1) / m;
  const Eigen::Matrix3d Io = spatial::rotational_inertia(pi);
  const Eigen::Matrix3d Ic =
      Io - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  XMLElement* in = doc.NewElement("inertial");
  XMLElement* origin = in->InsertNewChildElement("origin");
  origin->SetAttribute("xyz", fmt::format("{} {} {}", num(c[0]), num(c[1]), num(c[2])).c_str());
  origin->SetAttribute("rpy", "0 0 0");
  in->InsertNewChildElement("mass")->SetAttribute("value", num(m).c_str());
  XMLElement* I = in->InsertNewChildElement("inertia");
  I->SetAttribute("ixx", num(Ic(0, 0)).c_str());
  I->SetAttribute("ixy", num(Ic(0, 1)).c_str());
  I->SetAttribute("ixz", num(Ic(0, 2)).c_str());
  I->SetAttribute("iyy", num(Ic(1, 1)).c_str());
  I->SetAttribute("iyz", num(Ic(1, 2)).c_str());
  I->SetAttribute("izz", num(Ic(2, 2)).c_str());
  return in;
}

}  // namespace

std::string identified_urdf(const std::string& xml, const StandardMap& map,
                            const FeasibleResult& fit) {
  const int n = map.chain->num_joints();
  if (fit.standard.size() != 11 * n || fit.fc.size() != n || fit.fv.size() != n) {
    throw std::invalid_argument("--urdf-out: the feasible fit is not of this chain");
  }
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw std::invalid_argument(fmt::format("--urdf-out: the URDF does not parse: {}",
                                            doc.ErrorStr() ? doc.ErrorStr() : "?"));
  }
  XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw std::invalid_argument("--urdf-out: the document has no <robot>");
  const auto links = children(robot, "link");
  const auto joints = children(robot, "joint");
  std::string armatures;
  for (int b = 0; b < n; ++b) {
    const ChainBody& body = map.chain->body(b);
    XMLElement* link = find(links, body.link, "link");
    remove_children(link, "inertial");
    link->InsertFirstChild(inertial(doc, fit.standard.segment<10>(10 * b)));
    link->InsertFirstChild(doc.NewComment(
        " cadapt identify --feasible: this body's identified inertial (physically consistent) "));
    for (const std::string& merged : body.merged_links) {
      XMLElement* other = find(links, merged, "link");
      const XMLElement* in = other->FirstChildElement("inertial");
      const XMLElement* mass = in ? in->FirstChildElement("mass") : nullptr;
      if (in && !(mass && mass->DoubleAttribute("value", 1.0) == 0.0)) {  // not a massless frame
        remove_children(other, "inertial");
        other->InsertFirstChild(doc.NewComment(
            fmt::format(" cadapt identify: this link's inertia is part of {}'s identified "
                        "inertial (rigidly attached, not separable from the data) ",
                        body.link)
                .c_str()));
      }
    }
    const std::string& jname = map.chain->joint(b).name;
    XMLElement* joint = find(joints, jname, "joint");
    // An existing <dynamics> keeps its other attributes (a simulator's own, e.g. Gazebo's).
    XMLElement* dyn = joint->FirstChildElement("dynamics");
    if (!dyn) dyn = joint->InsertNewChildElement("dynamics");
    dyn->SetAttribute("damping", num(fit.fv[b]).c_str());
    dyn->SetAttribute("friction", num(fit.fc[b]).c_str());
    armatures += fmt::format("{}{}", b ? ", " : "", num(fit.standard[10 * n + b]));
  }
  robot->InsertFirstChild(doc.NewComment(
      fmt::format(
          " Written by cadapt identify --urdf-out: the inertials of the chain's links are the "
          "feasible fit's (every pseudo-inertia positive definite), <dynamics> carries the fitted "
          "viscous (damping, N m s/rad) and Coulomb (friction, N m) coefficients. What the log "
          "could not determine (the null space of the base parameters) keeps this URDF's values: "
          "the feasible fit is regularized toward them. The fitted armatures (rotor inertias, no "
          "URDF field; cadapt's robot.armature), base to tip: [{}]. Everything else is the input "
          "file's. ",
          armatures)
          .c_str()));
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

void check_urdf_out(const std::string& file, bool urdf_arm, const std::string& input) {
  namespace fs = std::filesystem;
  if (!urdf_arm) {
    throw std::invalid_argument(fmt::format(
        "--urdf-out {}: needs a URDF arm (robot.model: urdf, robot.urdf: FILE); the configured "
        "robot is the two-link twin, which has no URDF to write the fit into",
        file));
  }
  std::error_code ec;
  const fs::path out(file), in(input);
  if (fs::equivalent(out, in, ec) ||
      fs::weakly_canonical(out, ec) == fs::weakly_canonical(in, ec)) {
    throw std::invalid_argument(
        fmt::format("--urdf-out {}: that is the input URDF (robot.urdf); give another file", file));
  }
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (!fs::is_directory(parent, ec)) {
    throw std::invalid_argument(
        fmt::format("--urdf-out {}: the folder {} does not exist", file, parent.string()));
  }
  if (fs::is_directory(out, ec)) {
    throw std::invalid_argument(fmt::format("--urdf-out {}: is a folder; give a file name", file));
  }
}

void write_file_atomically(const std::string& file, const std::string& text) {
  namespace fs = std::filesystem;
  const fs::path tmp = fs::path(file).concat(fmt::format(".tmp-{}", ::getpid()));
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.close();
    if (!f) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error(fmt::format("cannot write {}", tmp.string()));
    }
  }
  fs::rename(tmp, file);
}

}  // namespace cadapt
