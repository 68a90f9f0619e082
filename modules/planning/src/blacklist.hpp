#pragma once
/// @file Goals that failed repeatedly (m-explore#40: a robot that retries a goal it cannot reach
/// rotates forever; NOTES.md). A goal position collects failures within a radius; after a number
/// of them it is blacklisted and the clusters near it are reported, not planned.
#include <Eigen/Core>
#include <vector>

namespace csqmi::planning {

class GoalBlacklist {
 public:
  /// `failures_to_blacklist` >= 1 failures within `radius_m` of one another blacklist a goal.
  GoalBlacklist(int failures_to_blacklist, double radius_m)
      : failures_to_blacklist_(failures_to_blacklist), radius_m_(radius_m) {}

  /// One more failure near `goal` (the first earlier goal within the radius collects it).
  void reportFailure(const Eigen::Vector3d& goal);
  /// True when a blacklisted goal lies within the radius of `p`.
  [[nodiscard]] bool covers(const Eigen::Vector3d& p) const;
  [[nodiscard]] int failuresToBlacklist() const { return failures_to_blacklist_; }

 private:
  struct FailedGoal {
    Eigen::Vector3d position;
    int failures = 0;
    bool blacklisted = false;
  };
  int failures_to_blacklist_;
  double radius_m_;
  std::vector<FailedGoal> failed_;
};

}  // namespace csqmi::planning
