#include "candidates.hpp"

#include <algorithm>
#include <map>
#include <string>

namespace csqmi::planning {

namespace {
/// A row for a cluster that gets no action: its goal is the cluster's centroid.
Candidate unplannedRow(Candidate row, CandidateStatus status, std::string reason) {
  const Eigen::Vector3d& c = row.cluster_centroid;
  row.status = status;
  row.goal = RobotPose(c.x(), c.y(), c.z(), 0.0);
  row.reason = std::move(reason);
  return row;
}
}  // namespace

CandidateSet buildCandidates(const FrontierTracker& frontiers, const ViewPoseTable& view_poses,
                             const GoalBlacklist& blacklist, const PlannerConfig& config,
                             PlanResult* R) {
  CandidateSet set;
  for (const FrontierCluster& c : frontiers.clusters()) {
    ++R->clusters;
    Candidate base;
    base.cluster_id = c.id;
    base.cluster_cells = c.cells.size();
    base.cluster_centroid = c.centroid;
    if (c.small) {
      ++R->small_clusters;
      R->candidates.push_back(unplannedRow(
          base, CandidateStatus::kSmallCluster,
          "cluster of " + std::to_string(c.cells.size()) + " cells is below " +
              std::to_string(config.frontiers.min_cluster_cells)));
      continue;
    }
    if (blacklist.covers(c.centroid)) {
      ++R->blacklisted;
      R->candidates.push_back(unplannedRow(
          base, CandidateStatus::kBlacklisted,
          "goal failed " + std::to_string(config.blacklist_after_failures) + " times"));
      continue;
    }
    const std::vector<ViewPose>& vps = view_poses.poses(c.id);
    if (vps.empty()) {
      R->candidates.push_back(unplannedRow(base, CandidateStatus::kNoViewPose,
                                           "no collision-free pose sees the cluster"));
      continue;
    }
    for (const ViewPose& vp : vps) {
      Candidate cand = base;
      cand.goal = vp.base;
      set.goal_candidate.push_back(R->candidates.size());
      set.goals.push_back(vp.base);
      R->candidates.push_back(cand);
    }
  }
  for (size_t i = 0; i < R->candidates.size(); ++i) R->candidates[i].id = i;
  return set;
}

std::vector<size_t> attachTravel(const CandidateSet& set, const std::vector<TravelResult>& travel,
                                 const FrontierTracker& frontiers, const PlannerConfig& config,
                                 GoalBlacklist* blacklist, PlanResult* R) {
  std::map<uint64_t, int> reached_per_cluster;
  for (size_t g = 0; g < set.goals.size(); ++g) {
    reached_per_cluster[R->candidates[set.goal_candidate[g]].cluster_id] +=
        travel[g].status == ReachStatus::kReached ? 1 : 0;
  }
  for (const auto& [id, n] : reached_per_cluster) {
    const FrontierCluster* c = frontiers.cluster(id);
    if (n == 0 && c != nullptr) blacklist->reportFailure(c->centroid);
  }
  std::vector<size_t> reachable;
  for (size_t g = 0; g < set.goals.size(); ++g) {
    Candidate& c = R->candidates[set.goal_candidate[g]];
    const TravelResult& tr = travel[g];
    if (tr.status != ReachStatus::kReached) {
      c.status = CandidateStatus::kUnreachable;
      c.reason = std::string(toString(tr.status)) + (tr.reason.empty() ? "" : ": " + tr.reason);
      continue;
    }
    c.path = tr.waypoints;
    c.duration_s = tr.duration_s;
    c.length_m = tr.length_m;
    reachable.push_back(set.goal_candidate[g]);
  }
  // Nearest first; beyond max_candidates reported, not ranked.
  std::stable_sort(reachable.begin(), reachable.end(), [&](size_t a, size_t b) {
    return R->candidates[a].duration_s < R->candidates[b].duration_s;
  });
  if (reachable.size() > config.max_candidates) {
    for (size_t i = config.max_candidates; i < reachable.size(); ++i) {
      R->candidates[reachable[i]].status = CandidateStatus::kNotRanked;
      R->candidates[reachable[i]].reason = "beyond max_candidates nearest";
    }
    reachable.resize(config.max_candidates);
  }
  return reachable;
}

}  // namespace csqmi::planning
