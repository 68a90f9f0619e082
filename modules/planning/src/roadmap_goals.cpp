#include "roadmap_goals.hpp"

#include <algorithm>
#include <cmath>

#include "roadmap_common.hpp"

namespace csqmi::planning::roadmap_detail {

GoalConnection::GoalConnection(const RoadmapContext& ctx, const RoadmapGraph& graph,
                               const ValidityOracle& oracle, const RobotPose& start,
                               const std::vector<RobotPose>& goals)
    : ctx_(ctx),
      graph_(graph),
      oracle_(oracle),
      start_(start),
      goals_(goals),
      ps_(start.position()),
      check_transitions_(!ctx.body.rotationInvariant() && !ctx.ground()),
      gcand_(goals.size()),
      goal_ok_(goals.size(), 0),
      goal_motion_cache_(goals.size()),
      chosen_(goals.size(), Option{kInf, kNone, kNone}),
      has_choice_(goals.size(), 0),
      why_(goals.size()) {}

// --- start arcs ---

std::vector<uint32_t> GoalConnection::nearVertices(const Eigen::Vector3d& p) const {
  std::vector<uint32_t> near;
  for (uint32_t q : graph_.index().nearestK(p, ctx_.cfg.connection_candidates)) {
    const Eigen::Vector3d& pv = graph_.position(q);
    if ((pv - p).norm() > ctx_.cfg.goal_connection_radius_m) break;
    if (planarDistance(pv, p) <= kTinyMove) continue;
    near.push_back(q);
  }
  return near;
}

void GoalConnection::connectStart() {
  const std::vector<uint32_t> cand = nearVertices(ps_);
  std::vector<char> ok(cand.size(), 0);
  parallelFor(cand.size(), ctx_.cfg.num_threads, [&](size_t i) {
    const Eigen::Vector3d& pv = graph_.position(cand[i]);
    const double h = headingOf(ps_.x(), ps_.y(), pv.x(), pv.y());
    ok[i] = oracle_.isMotionValid(start_, poseAt(pv, h)) ? 1 : 0;
  });
  for (size_t i = 0; i < cand.size(); ++i) {
    if (!ok[i]) continue;
    const Eigen::Vector3d& pv = graph_.position(cand[i]);
    const double h = headingOf(ps_.x(), ps_.y(), pv.x(), pv.y());
    sa_.push_back({cand[i], h, segmentDuration(ctx_.robot, start_, poseAt(pv, h), false)});
  }
  const uint32_t na = graph_.numArcs();
  for (size_t i = 0; i < sa_.size(); ++i) {
    start_in_[sa_[i].target].push_back(static_cast<uint32_t>(na + i));
  }
}

void GoalConnection::inStates(uint32_t v, std::vector<uint32_t>& in) const {
  const RoadmapGraph::Csr& csr = graph_.csr();
  in.clear();
  for (uint32_t j = csr.first[v]; j < csr.first[v + 1]; ++j) in.push_back(csr.rev[j]);
  auto it = start_in_.find(v);
  if (it != start_in_.end()) in.insert(in.end(), it->second.begin(), it->second.end());
}

// --- goal candidates and needed states ---

void GoalConnection::findGoalCandidates(std::vector<TravelResult>& out) {
  for (size_t g = 0; g < goals_.size(); ++g) {
    const RobotPose& goal = goals_[g];
    TravelResult& r = out[g];
    if (!goal.isFinite()) {
      r.status = ReachStatus::kGoalInvalid;
      r.reason = "goal pose is not finite";
      continue;
    }
    if (ctx_.ground() && std::abs(goal.z - ctx_.cfg.ground_z_m) > kGroundZTolerance_m) {
      r.status = ReachStatus::kGoalInvalid;
      r.reason = "goal z " + std::to_string(goal.z) + " differs from the roadmap's ground z " +
                 std::to_string(ctx_.cfg.ground_z_m);
      continue;
    }
    goal_ok_[g] = 1;
    gcand_[g] = nearVertices(goal.position());
  }
  std::vector<char> goal_valid(goals_.size(), 0);
  parallelFor(goals_.size(), ctx_.cfg.num_threads, [&](size_t g) {
    if (goal_ok_[g]) goal_valid[g] = oracle_.isValid(goals_[g]) ? 1 : 0;
  });
  for (size_t g = 0; g < goals_.size(); ++g) {
    if (goal_ok_[g] && !goal_valid[g]) {
      goal_ok_[g] = 0;
      out[g].status = ReachStatus::kGoalInvalid;
      out[g].reason = "goal pose collides";
    }
  }
}

std::vector<char> GoalConnection::neededStates(size_t& count) const {
  // The search may stop once the in-states of every candidate vertex are final.
  std::vector<char> needed(states().size(), 0);
  count = 0;
  std::vector<uint32_t> in;
  for (size_t g = 0; g < goals_.size(); ++g) {
    if (!goal_ok_[g]) continue;
    for (uint32_t v : gcand_[g]) {
      inStates(v, in);
      for (uint32_t s : in) {
        if (!needed[s]) {
          needed[s] = 1;
          ++count;
        }
      }
    }
  }
  return needed;
}

// --- option ranking ---

bool GoalConnection::vertexOptions(size_t g, size_t rank, const SearchResult& search,
                                   std::vector<uint32_t>& in, std::vector<Option>& opts) const {
  const RobotPose& goal = goals_[g];
  const uint32_t v = gcand_[g][rank];
  const bool ground = ctx_.ground();
  const MotionLimits& L = ctx_.robot.limits;
  const SearchStates states = this->states();
  inStates(v, in);
  Option best{kInf, kNone, v, static_cast<uint32_t>(rank)};
  bool any = false;
  // segmentDuration(v at the incoming heading, goal, true), with the parts that do not depend on
  // the incoming heading computed once per vertex.
  const Eigen::Vector3d& pv = graph_.position(v);
  const double h_vg = headingOf(pv.x(), pv.y(), goal.x, goal.y);
  const double final_s = std::abs(angleDiff(h_vg, goal.yaw_rad)) / L.yaw_rate_radps;
  const double drive_s = ground ? planarDistance(pv, goal.position()) / L.speed_mps
                                : std::max((goal.position() - pv).norm() / L.speed_mps,
                                           std::abs(goal.z - pv.z()) / L.climb_rate_mps);
  for (uint32_t s : in) {
    if (!(search.dist[s] < kInf)) continue;
    any = true;
    const double turn_s = std::abs(headingDiff(states.heading(s), h_vg)) / L.yaw_rate_radps;
    const double seg_s = ground ? turn_s + drive_s : std::max(drive_s, turn_s);
    const double c = search.dist[s] + (seg_s + final_s);
    if (check_transitions_) {
      opts.push_back({c, s, v, best.rank});
    } else if (c < best.cost_s) {
      best.cost_s = c;
      best.state = s;
    }
  }
  if (!check_transitions_ && best.cost_s < kInf) opts.push_back(best);
  return any;
}

std::string GoalConnection::unreachedReason(size_t g, size_t reached_candidates) const {
  if (gcand_[g].empty()) {
    return "no roadmap vertex within " + std::to_string(ctx_.cfg.goal_connection_radius_m) +
           " m of the goal";
  }
  if (sa_.empty()) return "no collision-free motion from the start to its nearest roadmap vertices";
  if (reached_candidates == 0) {
    return "the " + std::to_string(gcand_[g].size()) +
           " roadmap vertices near the goal are not connected to the start";
  }
  return "no collision-free motion to the goal from the " + std::to_string(reached_candidates) +
         " nearest reached roadmap vertices";
}

std::vector<std::vector<Option>> GoalConnection::rankOptions(const SearchResult& search) {
  std::vector<std::vector<Option>> options(goals_.size());
  std::vector<uint32_t> in;
  for (size_t g = 0; g < goals_.size(); ++g) {
    if (!goal_ok_[g]) continue;
    const RobotPose& goal = goals_[g];
    auto& opts = options[g];
    size_t reached_candidates = 0;
    for (size_t rank = 0; rank < gcand_[g].size(); ++rank) {
      if (vertexOptions(g, rank, search, in, opts)) ++reached_candidates;
    }
    if ((goal.position() - ps_).norm() <= ctx_.cfg.goal_connection_radius_m) {
      opts.push_back({segmentDuration(ctx_.robot, start_, goal, true), kNone, kNone});
    }
    std::sort(opts.begin(), opts.end(), [](const Option& a, const Option& b) {
      if (a.cost_s != b.cost_s) return a.cost_s < b.cost_s;
      if (a.vertex != b.vertex) return a.vertex < b.vertex;
      return a.state < b.state;
    });
    why_[g] = unreachedReason(g, reached_candidates);
  }
  return options;
}

// --- lazy goal checks ---

bool GoalConnection::connectionValid(size_t g, const Option& o) {
  const RobotPose& goal = goals_[g];
  RobotPose from;
  double h_arrive;
  if (o.state == kNone) {
    from = start_;
    h_arrive = planarDistance(ps_, goal.position()) > kTinyMove
                   ? headingOf(ps_.x(), ps_.y(), goal.x, goal.y)
                   : start_.yaw_rad;
  } else {
    const Eigen::Vector3d& pv = graph_.position(o.vertex);
    h_arrive = headingOf(pv.x(), pv.y(), goal.x, goal.y);
    // The yaw sweep of the last segment depends on the incoming heading only for an aerial robot
    // whose body is not rotation-invariant.
    from = poseAt(pv, check_transitions_ ? states().heading(o.state) : h_arrive);
  }
  const uint32_t key_state = check_transitions_ ? o.state : kNone;
  const uint64_t key = transitionKey(key_state, o.vertex);
  auto& cache = goal_motion_cache_[g];
  auto it = cache.find(key);
  if (it != cache.end()) return it->second != 0;
  RobotPose to = goal;
  to.yaw_rad = h_arrive;
  const char valid = (oracle_.isMotionValid(from, to) &&
                      ctx_.body.turnValid(oracle_, goal.position(), h_arrive, goal.yaw_rad))
                         ? 1
                         : 0;
  cache.emplace(key, valid);
  return valid != 0;
}

void GoalConnection::lazyCheck(size_t g, const std::vector<Option>& options) {
  has_choice_[g] = 0;
  // The k_neighbors nearest are always tried; farther vertices (a longer, straighter last
  // segment) until goal_connection_checks of them failed.
  size_t failed_far = 0;
  for (const Option& o : options) {
    const bool far = o.rank >= ctx_.cfg.k_neighbors;
    if (far && failed_far >= ctx_.cfg.goal_connection_checks) continue;
    if (connectionValid(g, o)) {
      chosen_[g] = o;
      has_choice_[g] = 1;
      return;
    }
    if (far) ++failed_far;
  }
}

void GoalConnection::lazyChecks(const std::vector<std::vector<Option>>& options) {
  // Per goal, the cheapest option first; goals in parallel (each goal touches only its own
  // slots).
  parallelFor(goals_.size(), ctx_.cfg.num_threads, [&](size_t g) { lazyCheck(g, options[g]); });
}

// --- transition rounds (aerial box) ---

bool GoalConnection::transitionValid(uint32_t p, uint32_t s) {
  const uint64_t key = transitionKey(p, s);
  auto it = transition_cache_.find(key);
  if (it != transition_cache_.end()) return it->second != 0;
  const SearchStates states = this->states();
  const uint32_t u = states.target(p);
  const uint32_t w = states.target(s);
  const char valid = oracle_.isMotionValid(poseAt(graph_.position(u), states.heading(p)),
                                           poseAt(graph_.position(w), states.heading(s)))
                         ? 1
                         : 0;
  transition_cache_.emplace(key, valid);
  return valid != 0;
}

bool GoalConnection::banBlockedTransitions(const SearchResult& search) {
  // Aerial box: check each transition of the chosen paths with its real yaw sweep; ban the
  // blocked ones and search again.
  bool banned_more = false;
  for (size_t g = 0; g < goals_.size(); ++g) {
    if (!has_choice_[g] || chosen_[g].state == kNone) continue;
    for (uint32_t s = chosen_[g].state; search.parent[s] != kNone; s = search.parent[s]) {
      const uint32_t p = search.parent[s];
      if (!transitionValid(p, s) && banned_.insert(transitionKey(p, s)).second) {
        banned_more = true;
      }
    }
  }
  return banned_more;
}

void GoalConnection::dropBlockedPaths(const SearchResult& search) {
  for (size_t g = 0; g < goals_.size(); ++g) {
    if (!has_choice_[g] || chosen_[g].state == kNone) continue;
    for (uint32_t s = chosen_[g].state; search.parent[s] != kNone; s = search.parent[s]) {
      if (banned_.count(transitionKey(search.parent[s], s))) {
        has_choice_[g] = 0;
        why_[g] = "the yaw sweep of every path found collides (aerial box body)";
        break;
      }
    }
  }
}

}  // namespace csqmi::planning::roadmap_detail
