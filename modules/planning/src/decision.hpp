#pragma once
/// @file The decision stage: from the ranked candidates to the step's status and chosen action.
/// An interface, so that another rule (a tour over the clusters, commitment to the current action
/// with hysteresis) replaces this one without touching the stages before it.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "csqmi/planning/planner.hpp"

namespace csqmi::planning {

/// What the stages before the decision found.
struct DecisionInput {
  const std::vector<size_t>& ranked;  ///< Ranked candidates (indices), best first.
  size_t view_pose_goals = 0;         ///< Goals asked of the roadmap (view poses of this step).
  bool with_information = false;      ///< The policy evaluated information (csqmi, mi).
  /// When nothing was reachable because no path left the start: what boxes it in
  /// (describeStartClearance), appended to the kNoReachableViewPose reason. Empty otherwise.
  std::string start_detail;
};

class DecisionStage {
 public:
  virtual ~DecisionStage() = default;
  /// Sets R->status, R->reason and, when an action is chosen, R->chosen, its `chosen` flag and
  /// R->motion. R->frontier_cells, clusters and candidates are filled in already.
  virtual void decide(const DecisionInput& in, PlanResult* R) const = 0;
};

/// The paper's rule (Charrow et al. 2015, Sect. VI-C): the best score wins; the CSQMI policy
/// stops when the best information is below min_information_nats (MI: min_information_mi_nats);
/// otherwise the status says why there is nothing to choose (no frontiers, no view pose, none
/// reachable).
class BestScoreDecision final : public DecisionStage {
 public:
  explicit BestScoreDecision(const PlannerConfig& config) : config_(config) {}
  void decide(const DecisionInput& in, PlanResult* R) const override;

 private:
  const PlannerConfig& config_;
};

}  // namespace csqmi::planning
