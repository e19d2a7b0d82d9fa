// Pinocchio's per-call times for the kernels of `screwbatch bench`, one thread, on one robot:
//
//   bench URDF TIP [SECONDS]           the chain from the base to TIP, on a fixed base
//   bench URDF --tree BASE [SECONDS]   the whole tree, on BASE: fixed, free or planar
//
// The chain's model is Pinocchio's URDF model reduced to the chain from the base to TIP (every
// other joint locked at its neutral value), so that it has screwbatch's coordinates. The tree's
// is the whole URDF model, `buildModel(URDF, JointModelFreeFlyer())` on a free base
// (`JointModelPlanar()` on a planar one, no root joint on a fixed one), mimic joints as joints
// of their own (Pinocchio 4.1 refuses some files' mimic joints, TALOS's among them), and the
// root joint's translation sampled in [-1, 1] (the URDF parser leaves it unbounded).
//
// Each kernel runs over 1000 random configurations (`randomConfiguration`, within the limits;
// velocities and accelerations or torques in [-1, 1]) again and again for SECONDS (default 1)
// after a warm-up, in rounds of the 1000; the median round gives the time per call. One JSON
// object per kernel on stdout:
//   {"kernel": "crba", "ns_per_call": 381.2, "calls": 2620000, "nq": 7, "build": "..."}
// where "build" is BENCH_BUILD, which build.sh sets to say how Pinocchio was compiled. A tree's
// objects also give "nv", "base", "bodies" (its links' frames), "frames" (all of Pinocchio's
// frames: links, joints, fixed joints, the universe) and "leaves".
//
// Built with BENCH_MODEL_TEXT (`build.sh --native`), the first argument is instead the reduced
// model as export_model.py writes it, built here with Pinocchio's headers alone: the wheel's
// parser library compiles the model's type for a generic x86-64, and a -march=native program
// does not share its layout (README.md). That build times chains only: it refuses --tree.
//
// The chain's kernels: fk (forwardKinematics + updateFramePlacement of TIP), jacobian
// (computeFrameJacobian, LOCAL_WORLD_ALIGNED, which runs the forward kinematics itself), rnea,
// crba (Pinocchio fills the upper triangle) and aba.
// The tree's: fk (forwardKinematics + updateFramePlacements: every frame), jacobian
// (computeJointJacobians, then per leaf updateFramePlacement and getFrameJacobian,
// LOCAL_WORLD_ALIGNED: the leaves' poses and Jacobians), rnea, crba and aba. A leaf is a link's
// frame (BODY) that no other link's frame hangs from.
#include <algorithm>
#include <chrono>
#include <cmath>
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

// The random inputs of every kernel: n configurations within the model's limits, and
// velocities and accelerations (or torques) in [-1, 1].
struct Inputs {
  std::vector<Eigen::VectorXd> q, v, a;
  Inputs(const pin::Model& model, int n) : q(n), v(n), a(n) {
    std::srand(0);
    for (int i = 0; i < n; ++i) {
      q[i] = pin::randomConfiguration(model);
      v[i] = Eigen::VectorXd::Random(model.nv);
      a[i] = Eigen::VectorXd::Random(model.nv);
    }
  }
};

// Times `call(i)` over the n inputs, in rounds until `seconds` are spent (at least 5), and prints
// the median round's time per call as one JSON line; `fields` are the model's ("nq": 7, ...).
template <class Call>
static void measure(const char* name, int n, double seconds, const std::string& fields, Call&& call) {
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
  std::printf("{\"kernel\": \"%s\", \"ns_per_call\": %.2f, \"calls\": %ld, %s, \"build\": \"%s\", \"sink\": %.3g}\n",
              name, rounds[rounds.size() / 2], calls, fields.c_str(), BENCH_BUILD, sink);
}

// The rnea, crba and aba kernels, the same on a chain and a tree.
static void dynamics(const pin::Model& model, pin::Data& data, const Inputs& in, int n, double seconds,
                     const std::string& fields) {
  measure("rnea", n, seconds, fields, [&](int i) { return pin::rnea(model, data, in.q[i], in.v[i], in.a[i])[0]; });
  measure("crba", n, seconds, fields, [&](int i) { return pin::crba(model, data, in.q[i])(0, 0); });
  measure("aba", n, seconds, fields, [&](int i) { return pin::aba(model, data, in.q[i], in.v[i], in.a[i])[0]; });
}

#ifndef BENCH_MODEL_TEXT
// `bench URDF --tree BASE [SECONDS]`: the whole tree.
static int bench_tree(const std::string& urdf, const std::string& base, double seconds) {
  pin::Model model;
  if (base == "free") {
    pin::urdf::buildModel(urdf, pin::JointModelFreeFlyer(), model);
  } else if (base == "planar") {
    pin::urdf::buildModel(urdf, pin::JointModelPlanar(), model);
  } else if (base == "fixed") {
    pin::urdf::buildModel(urdf, model);
  } else {
    std::fprintf(stderr, "error: --tree %s: the base is fixed, free or planar\n", base.c_str());
    return 2;
  }
  // Finite limits to sample within: the root joint's translation in [-1, 1] (x y z, or x y),
  // any other unbounded coordinate in [-pi, pi] (a free joint's quaternion is drawn uniformly
  // whatever its bounds say).
  if (base != "fixed") {
    const int at = model.joints[1].idx_q(), translation = base == "free" ? 3 : 2;
    model.lowerPositionLimit.segment(at, translation).setConstant(-1.0);
    model.upperPositionLimit.segment(at, translation).setConstant(1.0);
  }
  for (int k = 0; k < model.nq; ++k) {
    if (!(std::abs(model.lowerPositionLimit[k]) < 1e10)) model.lowerPositionLimit[k] = -M_PI;
    if (!(std::abs(model.upperPositionLimit[k]) < 1e10)) model.upperPositionLimit[k] = M_PI;
  }
  pin::Data data(model);

  // The leaves: links' frames that no other link's frame hangs from.
  std::vector<bool> inner(model.nframes, false);
  int bodies = 0;
  for (pin::FrameIndex f = 0; f < (pin::FrameIndex)model.nframes; ++f) {
    if (model.frames[f].type != pin::BODY) continue;
    ++bodies;
    for (pin::FrameIndex p = model.frames[f].parentFrame;; p = model.frames[p].parentFrame) {
      inner[p] = true;
      if (p == 0) break;
    }
  }
  std::vector<pin::FrameIndex> leaves;
  for (pin::FrameIndex f = 0; f < (pin::FrameIndex)model.nframes; ++f)
    if (model.frames[f].type == pin::BODY && !inner[f]) leaves.push_back(f);

  const int n = 1000;
  const Inputs in(model, n);
  // One Jacobian per leaf, zero once: getFrameJacobian writes the columns of the leaf's support
  // and leaves the others as they are.
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> J(leaves.size(), Eigen::MatrixXd::Zero(6, model.nv));
  char fields[256];
  std::snprintf(fields, sizeof fields,
                "\"nq\": %d, \"nv\": %d, \"base\": \"%s\", \"bodies\": %d, \"frames\": %d, \"leaves\": %zu",
                model.nq, model.nv, base.c_str(), bodies, (int)model.nframes, leaves.size());
  measure("fk", n, seconds, fields, [&](int i) {
    pin::forwardKinematics(model, data, in.q[i]);
    pin::updateFramePlacements(model, data);
    return data.oMf.back().translation()[0];
  });
  measure("jacobian", n, seconds, fields, [&](int i) {
    pin::computeJointJacobians(model, data, in.q[i]);
    double s = 0;
    for (size_t l = 0; l < leaves.size(); ++l) {
      s += pin::updateFramePlacement(model, data, leaves[l]).translation()[0];
      pin::getFrameJacobian(model, data, leaves[l], pin::LOCAL_WORLD_ALIGNED, J[l]);
      s += J[l](0, model.nv - 1);
    }
    return s;
  });
  dynamics(model, data, in, n, seconds, fields);
  return 0;
}
#endif

int main(int argc, char** argv) {
  const bool tree = argc > 2 && std::string(argv[2]) == "--tree";
  if (argc < (tree ? 4 : 3)) {
    std::fprintf(stderr, "usage: %s URDF TIP [SECONDS]\n       %s URDF --tree fixed|free|planar [SECONDS]\n",
                 argv[0], argv[0]);
    return 2;
  }
  const int at_seconds = tree ? 4 : 3;
  const double seconds = argc > at_seconds ? std::atof(argv[at_seconds]) : 1.0;
  const std::string urdf = argv[1], tip = argv[2];

#ifdef BENCH_MODEL_TEXT
  if (tree) {
    std::fprintf(stderr, "error: this build (build.sh --native) times chains only; build.sh without --native times --tree\n");
    return 2;
  }
  const pin::Model model = read_model(argv[1]);
  if (!model.existFrame(tip)) {
    std::fprintf(stderr, "error: %s has no frame '%s'\n", argv[1], tip.c_str());
    return 1;
  }
#else
  if (tree) return bench_tree(urdf, argv[3], seconds);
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
  const Inputs in(model, n);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model.nv);
  const std::string fields = "\"nq\": " + std::to_string(model.nq);
  measure("fk", n, seconds, fields, [&](int i) {
    pin::forwardKinematics(model, data, in.q[i]);
    return pin::updateFramePlacement(model, data, frame).translation()[0];
  });
  measure("jacobian", n, seconds, fields, [&](int i) {
    pin::computeFrameJacobian(model, data, in.q[i], frame, pin::LOCAL_WORLD_ALIGNED, J);
    return J(0, 0);
  });
  dynamics(model, data, in, n, seconds, fields);
  return 0;
}
