// seaic: reading a robot's base→tip chain from a URDF document (internal to the model; RobotModel::from_urdf_*
// is the public way in).
#pragma once

#include <kdl/chain.hpp>
#include <string>
#include <utility>
#include <vector>

#include "seaic/errors.hpp"
#include "seaic/model/robot_model.hpp"

namespace seaic::detail {

/// Every problem found in one document, raised together as one ModelError naming the source.
class Problems {
 public:
  explicit Problems(std::string source) : source_(std::move(source)) {}
  void add(const std::string& what) { list_.push_back(what); }
  bool empty() const { return list_.empty(); }
  [[noreturn]] void raise() const {
    if (list_.size() == 1) throw ModelError(source_ + ": " + list_.front());
    std::string s = source_ + ": " + std::to_string(list_.size()) + " problems:";
    for (const std::string& p : list_) s += "\n  " + p;
    throw ModelError(s);
  }
  void raise_if_any() const {
    if (!empty()) raise();
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::vector<std::string> list_;
};

/// A movable joint of the chain as the URDF declares it (limits in rad or m, rad/s or m/s, N·m or N).
struct JointRecord {
  std::string name;
  double lower = -INFINITY, upper = INFINITY, velocity = 0.0, effort = 0.0;
};

/// The chain read from a document: the KDL chain (branches lumped, tool and payload appended), its movable joints
/// base first, the lumped links, the inertia repairs made, the joints locked and every link's frame.
struct UrdfChain {
  KDL::Chain chain;
  std::vector<JointRecord> joints;
  std::vector<std::string> lumped, repairs;
  std::vector<std::pair<std::string, double>> locked;
  std::vector<std::pair<std::string, LinkFrame>> frames;
};

/// Reads the chain from `base` to `tip` of the URDF text `xml`: the document checked element by element (every
/// problem of the selected links and joints collected), parsed by urdfdom, and built into a KDL chain.
/// @throws ModelError listing every problem found (through `problems`); InvalidParameter("locked_joints") for a
/// locked joint that is not a movable joint off the chain.
UrdfChain read_urdf_chain(const std::string& xml, const std::string& base, const std::string& tip,
                          const LoadOptions& options, Problems& problems);

}  // namespace seaic::detail
