// `cadapt model --urdf`: the JSON object agrees with the library and with itself, --summary
// reads as a table, the twin's URDF gives the 2-DOF form's M, C, g, and every rejected URDF is
// exit status 2 with its link or joint named and nothing on standard output.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cadapt/model/base_parameters.hpp"
#include "cadapt/model/urdf.hpp"
#include "test_support.hpp"
#include "urdf_builder.hpp"

namespace fs = std::filesystem;

namespace cadapt {
namespace {

namespace u = test::urdf;
using Eigen::MatrixXd;
using Eigen::VectorXd;

const std::string kModels = std::string(CADAPT_SOURCE_DIR) + "/models/";

struct Result {
  int status = -1;
  std::string out, err;
};

using cadapt::test::read_text;

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

MatrixXd to_mat(const YAML::Node& n) {
  MatrixXd m(static_cast<Eigen::Index>(n.size()), static_cast<Eigen::Index>(n[0].size()));
  for (std::size_t i = 0; i < n.size(); ++i)
    for (std::size_t j = 0; j < n[i].size(); ++j)
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = n[i][j].as<double>();
  return m;
}
VectorXd to_vec(const YAML::Node& n) {
  VectorXd v(static_cast<Eigen::Index>(n.size()));
  for (std::size_t i = 0; i < n.size(); ++i) v[static_cast<Eigen::Index>(i)] = n[i].as<double>();
  return v;
}

class ModelCli : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/cadapt_model_cli_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result run(const std::string& args) {
    const fs::path out = dir_ / "stdout", err = dir_ / "stderr";
    const std::string cmd = quote(CADAPT_CLI) + " " + args + " > " + quote(out.string()) + " 2> " +
                            quote(err.string()) + " < /dev/null";
    const int raw = std::system(cmd.c_str());
    return {raw != -1 && WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, read_text(out), read_text(err)};
  }
  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  fs::path dir_;
};

TEST_F(ModelCli, PandaJsonAgreesWithTheLibrary) {
  const std::string q = "0.1,-0.3,0.5,-1.2,0.4,1.6,-0.7", dq = "0.9,-0.4,0.3,1.1,-2,0.5,1.5";
  const std::string v = "0.2,0.1,-0.3,0.4,0.5,-0.6,0.7", a = "1,-2,3,-1,0.5,2,-3";
  const Result r = run("model --urdf " + quote(kModels + "panda.urdf") + " --q " + q + " --dq " +
                       dq + " --v " + v + " --a " + a);
  ASSERT_EQ(r.status, 0) << r.err;
  const YAML::Node j = YAML::Load(r.out);
  EXPECT_EQ(j["model"].as<std::string>(), "panda");
  ASSERT_EQ(j["joints"].size(), 7u);
  EXPECT_EQ(j["joints"][6].as<std::string>(), "panda_joint7");
  ASSERT_EQ(j["parameter_names"].size(), 77u);
  EXPECT_EQ(j["parameter_names"][27].as<std::string>(), "panda_link3.Ixz");
  const MatrixXd M = to_mat(j["M"]), C = to_mat(j["C"]);
  const VectorXd g = to_vec(j["g"]), theta = to_vec(j["theta"]);
  const VectorXd Q = to_vec(j["q"]), DQ = to_vec(j["dq"]), V = to_vec(j["v"]), A = to_vec(j["a"]);
  // The library at the same state (shortest round-trip numbers: bit-identical).
  const ChainModel model = load_urdf_file(kModels + "panda.urdf");
  ChainData d(model);
  EXPECT_EQ(M, crba(model, d, Q));
  EXPECT_EQ(C, coriolis_matrix(model, d, Q, DQ));
  EXPECT_EQ(g, gravity(model, d, Q));
  EXPECT_EQ(theta, model.parameters());
  // Its own identities, standard and base.
  const YAML::Node base = j["base"];
  const int r_b = base["rank"].as<int>();
  EXPECT_EQ(r_b, base_parameters(model).rank);
  const VectorXd beta = to_vec(base["theta"]);
  ASSERT_EQ(beta.size(), r_b);
  ASSERT_EQ(base["names"].size(), static_cast<std::size_t>(r_b));
  const VectorXd expected[] = {M * A + C * V + g, M * DQ, g - C.transpose() * DQ};
  const char* keys[] = {"Y_SL", "Y_p", "Y_h"};
  for (int k = 0; k < 3; ++k) {
    const MatrixXd Y = to_mat(j[keys[k]]), Yb = to_mat(base[keys[k]]);
    ASSERT_EQ(Y.cols(), 77);
    ASSERT_EQ(Yb.cols(), r_b);
    EXPECT_LE(test::max_abs_diff(Y * theta, expected[k]), 1e-12) << keys[k];
    EXPECT_LE(test::max_abs_diff(Yb * beta, expected[k]), 1e-12) << keys[k];
  }
}

TEST_F(ModelCli, SummaryIsATable) {
  const Result r = run("model --urdf " + quote(kModels + "panda.urdf") + " --summary");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* s :
       {"7 joints from panda_link0 to panda_link7", "panda_finger_joint1", "panda_joint4",
        "-3.0718", "+ panda_hand", "base parameters: ", "of 77 standard", "panda_link1.Izz",
        // The derived defaults explained (the rule and the number, as cadapt config writes).
        "derived defaults", "  controller.gains.K_D: omega_D M_bar, omega_D = ",
        "  controller.gains.Lambda: 20/s on every joint", "  safety.velocity_max: the URDF's"}) {
    EXPECT_NE(r.out.find(s), std::string::npos) << "missing '" << s << "' in\n" << r.out;
  }
}

TEST_F(ModelCli, TwinUrdfGivesTheTwoLinkModel) {
  const std::string state = " --q 0.3,-0.7 --dq 1.1,0.4";
  const Result twin = run("model" + state);
  const Result urdf = run("model --urdf " + quote(kModels + "two_link.urdf") + state);
  ASSERT_EQ(twin.status, 0) << twin.err;
  ASSERT_EQ(urdf.status, 0) << urdf.err;
  const YAML::Node a = YAML::Load(twin.out), b = YAML::Load(urdf.out);
  for (const char* k : {"M", "C"}) {
    EXPECT_LE(test::max_abs_diff(to_mat(a[k]), to_mat(b[k])), 1e-12) << k;
  }
  EXPECT_LE(test::max_abs_diff(to_vec(a["g"]), to_vec(b["g"])), 1e-12);
}

TEST_F(ModelCli, TwoLinkFormUnchanged) {
  EXPECT_EQ(run("model --q 0.3,-0.7 --dq 1.1,0.4").status, 0);
  const Result r = run("model --summary");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--summary needs --urdf"), std::string::npos) << r.err;
}

TEST_F(ModelCli, BadInputIsExitStatusTwo) {
  const std::string arm =
      u::link("base") + u::link("l1", u::inertial(1.0)) + u::joint("j1", "revolute", "base", "l1");
  const struct {
    std::string file, args, needle;
  } cases[] = {
      {"", "--urdf /nonexistent.urdf --summary", "/nonexistent.urdf"},
      {"malformed.urdf", "", "malformed"},
      {"mass.urdf", "", "link 'l2'"},
      {"loop.urdf", "", "loop"},
      {"axis.urdf", "", "joint 'j2'"},
      {"fixed.urdf", "", "no moving joint"},
      {"massless_tip.urdf", "", "joint 'j2'"},
      {"nan.urdf", "", "nan"},
      {"", "--urdf " + quote(kModels + "panda.urdf") + " --tip-link panda_rightfinger --summary",
       "panda_finger_joint2"},
      {"", "--urdf " + quote(kModels + "panda.urdf") + " --q 1,2 --dq 1,2", "--q"},
      {"", "--urdf " + quote(kModels + "panda.urdf") + " --tip-link nope --summary",
       "tip link 'nope'"},
  };
  write("malformed.urdf", "<robot name='r'><link name='a'>");
  write("mass.urdf", u::robot(arm + u::link("l2", u::inertial(-2.0)) +
                              u::joint("j2", "revolute", "l1", "l2", "0 0 0.1", "0 0 0", "0 1 0")));
  write("loop.urdf",
        u::robot(arm + u::link("l2", u::inertial(1.0)) + u::joint("j2", "revolute", "l1", "l2") +
                 u::joint("j3", "revolute", "base", "l2")));
  write("axis.urdf", u::robot(arm + u::link("l2", u::inertial(1.0)) +
                              u::joint("j2", "revolute", "l1", "l2", "0 0 0", "0 0 0", "0 0 0")));
  write("fixed.urdf", u::robot(u::link("base") + u::link("l1", u::inertial(1.0)) +
                               u::joint("j1", "fixed", "base", "l1")));
  write("massless_tip.urdf",
        u::robot(u::link("base") + u::link("l1") + u::joint("j1", "revolute", "base", "l1") +
                 u::link("l2") + u::joint("j2", "revolute", "l1", "l2")));
  write("nan.urdf", u::robot(arm + u::link("l2", u::inertial(1.0, "nan 0 0")) +
                             u::joint("j2", "revolute", "l1", "l2")));
  for (const auto& c : cases) {
    const std::string args =
        c.file.empty() ? c.args : "--urdf " + quote((dir_ / c.file).string()) + " --summary";
    const Result r = run("model " + args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << args << ": " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
    EXPECT_TRUE(r.out.empty()) << args << ": wrote\n" << r.out;
  }
}

TEST_F(ModelCli, RepairedInertiaIsShownAndStrictRefusesIt) {
  // l1's principal moments 0.01, 0.01, 0.0205: 2.5 % beyond the triangle inequality.
  write("flat.urdf",
        u::robot(u::link("base") +
                 u::link("l1", u::inertial(1.0, "0 0 0", "0 0 0", 0.01, 0.01, 0.0205, 0, 0, 0)) +
                 u::joint("j1", "revolute", "base", "l1") + u::link("l2", u::inertial(1.0)) +
                 u::joint("j2", "revolute", "l1", "l2", "0 0 0.1", "0 0 0", "0 1 0")));
  const std::string file = quote((dir_ / "flat.urdf").string());
  const Result summary = run("model --urdf " + file + " --summary");
  EXPECT_EQ(summary.status, 0) << summary.err;
  EXPECT_NE(summary.out.find("warning: "), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find("link 'l1'"), std::string::npos) << summary.out;
  EXPECT_NE(summary.out.find("repaired to the nearest physical inertia"), std::string::npos)
      << summary.out;
  const Result json = run("model --urdf " + file + " --q 0,0 --dq 0,0");
  EXPECT_EQ(json.status, 0) << json.err;
  EXPECT_NE(json.err.find("warning: "), std::string::npos) << json.err;
  const Result strict = run("model --urdf " + file + " --summary --inertia-check strict");
  EXPECT_EQ(strict.status, 2);
  EXPECT_NE(strict.err.find("strict inertia check"), std::string::npos) << strict.err;
  EXPECT_TRUE(strict.out.empty()) << strict.out;
  EXPECT_EQ(run("model --q 0,0 --dq 0,0 --inertia-check strict").status, 2);
}

}  // namespace
}  // namespace cadapt
