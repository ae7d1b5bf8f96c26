// Loads the installed LWR 4+ URDF and prints M(q) and G(q) at the well-conditioned posture.
#include <seaic/model/lwr4.hpp>
#include <seaic/model/robot_data.hpp>
#include <seaic/model/robot_model.hpp>

#include <cmath>
#include <iostream>

int main(int argc, char** argv) {
  const std::string urdf = argc > 1 ? argv[1] : std::string(SEAIC_URDF_DIR) + "/kuka_lwr4plus.urdf";
  try {
    const auto model = seaic::RobotModel::from_urdf_file(urdf, "lwr_base_link", "lwr_7_link");
    seaic::RobotData data(model);
    const Eigen::VectorXd q = seaic::lwr4::elbow_low();
    if (!data.compute_all(q)) return 1;
    std::cout << "M(q) =\n" << data.mass_matrix << "\nG(q) = " << data.gravity_torques.transpose() << "\n";
  } catch (const seaic::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
