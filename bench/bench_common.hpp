// Shared setup of the C++ benchmarks: the LWR 4+, a ring of configurations near the paper's posture
// (so that no call is served from a cache of the previous q), and a reference 10 cm away.
#pragma once

#include <random>
#include <vector>

#include <Eigen/LU>

#include "seaic/model/kdl_dynamics.hpp"
#include "seaic/model/lwr4.hpp"
#include "seaic/model/robot_data.hpp"
#include "seaic/model/robot_model.hpp"

namespace seaic_bench {

struct Fixture {
  Fixture()
      : model(seaic::RobotModel::from_urdf_file(SEAIC_LWR4_URDF, "lwr_base_link", "lwr_7_link")),
        data(model),
        kdl(model) {
    q0 = seaic::lwr4::elbow_low();
    qd = Eigen::VectorXd::Constant(7, 0.2);
    std::mt19937 rng(1);
    std::normal_distribution<double> n(0, 0.05);
    for (int i = 0; i < 64; ++i) {
      Eigen::VectorXd q = q0;
      for (int j = 0; j < 7; ++j) q(j) += n(rng);
      ring.push_back(q);
    }
    data.compute_forward_kinematics(q0);
    reference = data.tip_pose;
    reference(1, 3) += 0.1;
    relative_pose = reference.inverse() * data.tip_pose;
  }
  const Eigen::VectorXd& next_q() {
    index = (index + 1) & 63;
    return ring[index];
  }
  seaic::RobotModel model;
  seaic::RobotData data;
  seaic::KdlDynamics kdl;
  Eigen::VectorXd q0, qd;
  std::vector<Eigen::VectorXd> ring;
  std::size_t index = 0;
  Eigen::Matrix4d reference, relative_pose;
};

}  // namespace seaic_bench
