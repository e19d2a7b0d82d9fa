// Pinocchio's per-call times for the kernels of `screwbatch bench`, one thread, on one robot:
//
//   bench URDF TIP [SECONDS]
//
// The model is Pinocchio's URDF model reduced to the chain from the base to TIP (every other
// joint locked at its neutral value), so that it has screwbatch's coordinates. Each kernel runs
// over 1000 random configurations (within the limits; velocities and accelerations or torques
// in [-1, 1]) again and again for SECONDS (default 1) after a warm-up, in rounds of the 1000; the
// median round gives the time per call. One JSON object per kernel on stdout:
//   {"kernel": "crba", "ns_per_call": 381.2, "calls": 2620000, "nq": 7, "build": "..."}
// where "build" is BENCH_BUILD, which build.sh sets to say how Pinocchio was compiled.
//
// Built with BENCH_MODEL_TEXT (`build.sh --native`), the first argument is instead the reduced
// model as export_model.py writes it, built here with Pinocchio's headers alone: the wheel's
// parser library compiles the model's type for a generic x86-64, and a -march=native program
// does not share its layout (README.md).
// The kernels: fk (forwardKinematics + updateFramePlacement of TIP), jacobian
// (computeFrameJacobian, LOCAL_WORLD_ALIGNED, which runs the forward kinematics itself), rnea,
// crba (Pinocchio fills the upper triangle) and aba.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/model.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#ifdef BENCH_MODEL_TEXT
#include <fstream>
#include <sstream>
#else
#include <pinocchio/parsers/urdf.hpp>
#endif

namespace pin = pinocchio;
using Clock = std::chrono::steady_clock;

#ifndef BENCH_BUILD
#define BENCH_BUILD "unknown"
#endif

#ifdef BENCH_MODEL_TEXT
// The model of export_model.py's lines; exits with a message on a line it cannot read.
static pin::Model read_model(const char* path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "error: cannot read %s\n", path);
    std::exit(1);
  }
  auto fail = [&](const std::string& line) {
    std::fprintf(stderr, "error: %s: cannot read the line '%s'\n", path, line.c_str());
    std::exit(1);
  };
  auto se3 = [](std::istringstream& f) {
    Eigen::Matrix3d r;
    Eigen::Vector3d t;
    for (int i = 0; i < 9; ++i) f >> r(i / 3, i % 3);
    for (int i = 0; i < 3; ++i) f >> t(i);
    return pin::SE3(r, t);
  };
  pin::Model model;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    std::string tag, kind;
    f >> tag >> kind;
    if (tag == "joint") {
      pin::JointIndex parent;
      Eigen::Vector3d axis, lever;
      f >> parent >> axis(0) >> axis(1) >> axis(2);
      const pin::SE3 placement = se3(f);
      double mass, lower, upper;
      Eigen::Matrix3d inertia;
      f >> mass >> lever(0) >> lever(1) >> lever(2);
      for (int i = 0; i < 9; ++i) f >> inertia(i / 3, i % 3);
      f >> lower >> upper;
      if (!f) fail(line);
      const std::string name = "joint" + std::to_string(model.njoints);
      pin::JointIndex id;
      if (kind == "JointModelRX") id = model.addJoint(parent, pin::JointModelRX(), placement, name);
      else if (kind == "JointModelRY") id = model.addJoint(parent, pin::JointModelRY(), placement, name);
      else if (kind == "JointModelRZ") id = model.addJoint(parent, pin::JointModelRZ(), placement, name);
      else if (kind == "JointModelRevoluteUnaligned")
        id = model.addJoint(parent, pin::JointModelRevoluteUnaligned(axis), placement, name);
      else if (kind == "JointModelPX") id = model.addJoint(parent, pin::JointModelPX(), placement, name);
      else if (kind == "JointModelPY") id = model.addJoint(parent, pin::JointModelPY(), placement, name);
      else if (kind == "JointModelPZ") id = model.addJoint(parent, pin::JointModelPZ(), placement, name);
      else if (kind == "JointModelPrismaticUnaligned")
        id = model.addJoint(parent, pin::JointModelPrismaticUnaligned(axis), placement, name);
      else fail(line);
      model.addJointFrame(id);
      model.appendBodyToJoint(id, pin::Inertia(mass, lever, inertia), pin::SE3::Identity());
      model.lowerPositionLimit[model.joints[id].idx_q()] = lower;
      model.upperPositionLimit[model.joints[id].idx_q()] = upper;
    } else if (tag == "tip") {
      pin::JointIndex parent;
      f >> parent;
      const pin::SE3 placement = se3(f);
      if (!f) fail(line);
      model.addBodyFrame(kind, parent, placement);
    } else if (!line.empty()) {
      fail(line);
    }
  }
  return model;
}
#endif

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s URDF TIP [SECONDS]\n", argv[0]);
    return 2;
  }
  const std::string urdf = argv[1], tip = argv[2];
  const double seconds = argc > 3 ? std::atof(argv[3]) : 1.0;

#ifdef BENCH_MODEL_TEXT
  const pin::Model model = read_model(argv[1]);
  if (!model.existFrame(tip)) {
    std::fprintf(stderr, "error: %s has no frame '%s'\n", argv[1], tip.c_str());
    return 1;
  }
#else
  pin::Model full;
  pin::urdf::buildModel(urdf, full);
  if (!full.existFrame(tip)) {
    std::fprintf(stderr, "error: %s has no frame '%s'\n", urdf.c_str(), tip.c_str());
    return 1;
  }
  // Keep the joints that support the tip; lock the others at their neutral values.
  const pin::JointIndex tip_joint = full.frames[full.getFrameId(tip)].parentJoint;
  const auto& support = full.supports[tip_joint];
  std::vector<pin::JointIndex> locked;
  for (pin::JointIndex j = 1; j < (pin::JointIndex)full.njoints; ++j)
    if (std::find(support.begin(), support.end(), j) == support.end()) locked.push_back(j);
  const pin::Model model = pin::buildReducedModel(full, locked, pin::neutral(full));
#endif
  pin::Data data(model);
  const pin::FrameIndex frame = model.getFrameId(tip);

  const int n = 1000;
  std::srand(0);
  std::vector<Eigen::VectorXd> q(n), v(n), a(n);
  for (int i = 0; i < n; ++i) {
    q[i] = pin::randomConfiguration(model);
    v[i] = Eigen::VectorXd::Random(model.nv);
    a[i] = Eigen::VectorXd::Random(model.nv);
  }
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model.nv);

  auto measure = [&](const char* name, auto&& call) {
    double sink = 0;
    for (int i = 0; i < n; ++i) sink += call(i);  // warm-up
    std::vector<double> rounds;
    const auto end = Clock::now() + std::chrono::duration<double>(seconds);
    long calls = 0;
    while (Clock::now() < end || rounds.size() < 5) {
      const auto t0 = Clock::now();
      for (int i = 0; i < n; ++i) sink += call(i);
      rounds.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count() / n);
      calls += n;
    }
    std::nth_element(rounds.begin(), rounds.begin() + rounds.size() / 2, rounds.end());
    std::printf("{\"kernel\": \"%s\", \"ns_per_call\": %.2f, \"calls\": %ld, \"nq\": %d, \"build\": \"%s\", \"sink\": %.3g}\n",
                name, rounds[rounds.size() / 2], calls, model.nq, BENCH_BUILD, sink);
  };
  measure("fk", [&](int i) {
    pin::forwardKinematics(model, data, q[i]);
    return pin::updateFramePlacement(model, data, frame).translation()[0];
  });
  measure("jacobian", [&](int i) {
    pin::computeFrameJacobian(model, data, q[i], frame, pin::LOCAL_WORLD_ALIGNED, J);
    return J(0, 0);
  });
  measure("rnea", [&](int i) { return pin::rnea(model, data, q[i], v[i], a[i])[0]; });
  measure("crba", [&](int i) { return pin::crba(model, data, q[i])(0, 0); });
  measure("aba", [&](int i) { return pin::aba(model, data, q[i], v[i], a[i])[0]; });
  return 0;
}
