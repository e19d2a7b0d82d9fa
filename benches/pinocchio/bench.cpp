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
#include <pinocchio/parsers/urdf.hpp>

namespace pin = pinocchio;
using Clock = std::chrono::steady_clock;

#ifndef BENCH_BUILD
#define BENCH_BUILD "unknown"
#endif

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s URDF TIP [SECONDS]\n", argv[0]);
    return 2;
  }
  const std::string urdf = argv[1], tip = argv[2];
  const double seconds = argc > 3 ? std::atof(argv[3]) : 1.0;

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
