#include "blacklist.hpp"

namespace csqmi::planning {

void GoalBlacklist::reportFailure(const Eigen::Vector3d& goal) {
  for (FailedGoal& f : failed_) {
    if ((f.position - goal).norm() <= radius_m_) {
      if (++f.failures >= failures_to_blacklist_) f.blacklisted = true;
      return;
    }
  }
  failed_.push_back(FailedGoal{goal, 1, failures_to_blacklist_ <= 1});
}

bool GoalBlacklist::covers(const Eigen::Vector3d& p) const {
  for (const FailedGoal& f : failed_) {
    if (f.blacklisted && (f.position - p).norm() <= radius_m_) return true;
  }
  return false;
}

}  // namespace csqmi::planning
