#pragma once
/// @file Between the view-pose table and the ranking: one candidate per view pose of every
/// plannable cluster (plus a row for each cluster that is not planned, with its reason), then the
/// roadmap's travel times attached to them (Charrow et al. 2015, Sect. VI-C: the candidate actions
/// are paths to poses that view frontier clusters).
#include <cstddef>
#include <vector>

#include "blacklist.hpp"
#include "csqmi/planning/planner.hpp"

namespace csqmi::planning {

/// The candidates of one step and the goals (view poses) the roadmap is asked to reach.
struct CandidateSet {
  std::vector<RobotPose> goals;       ///< One per view pose, in candidate order.
  std::vector<size_t> goal_candidate;  ///< goals[g] belongs to candidates[goal_candidate[g]].
};

/// Fills R->candidates (ids in order) and R's cluster counters (clusters, small_clusters,
/// blacklisted) from the tracker's clusters and the table's view poses.
[[nodiscard]] CandidateSet buildCandidates(const FrontierTracker& frontiers,
                                           const ViewPoseTable& view_poses,
                                           const GoalBlacklist& blacklist,
                                           const PlannerConfig& config, PlanResult* R);

/// Attaches the travel results: reached candidates get their path, duration and length;
/// unreached ones the status kUnreachable and the roadmap's reason. A cluster none of whose view
/// poses is reached counts one failure in `blacklist` (after blacklist_after_failures steps in a
/// row it is blacklisted, so it is never retried forever). Returns the reached candidates
/// nearest first (stable), at most max_candidates of them; those beyond are marked kNotRanked.
[[nodiscard]] std::vector<size_t> attachTravel(const CandidateSet& set,
                                               const std::vector<TravelResult>& travel,
                                               const FrontierTracker& frontiers,
                                               const PlannerConfig& config,
                                               GoalBlacklist* blacklist, PlanResult* R);

}  // namespace csqmi::planning
