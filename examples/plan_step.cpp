// Quick start, "Plan the next action" (docs/quickstart.md): one planning step of a ground robot
// on a building map, ranked by CSQMI per second of travel (Charrow et al. 2015, eq. 3, Alg. 1),
// and the same step by nearest frontier (the paper's baseline).
//   plan_step data/worlds/geb079.bt
#include <cmath>
#include <cstdio>
#include <limits>

#include "check.hpp"
// [quickstart:plan]
#include "csqmi/io/map_export.hpp"
#include "csqmi/planning/planner.hpp"
using namespace csqmi;
// [/quickstart]

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: plan_step MAP.bt\n");
    return 2;
  }
  const std::string map_path = argv[1];
  // [quickstart:plan]
  // Planning needs the planning clamping (clamp_min 0.03 < gamma 0.1): a .bt import has
  // OctoMap's (0.1192), which conditionForPlanning moves; Planner::plan refuses it otherwise.
  std::string note;
  const mapping::OccupancyMap map = planning::conditionForPlanning(
      io::importBt(map_path), planning::planningOccupancy(), &note);

  planning::PlannerConfig config;  // the paper's defaults: RGB-D, gamma 0.1, 3 m / 50 deg
  config.robot = planning::RobotModel::ground(0.5);  // camera 0.5 m above the base
  config.policy = planning::Policy::kCsqmi;
  planning::Planner planner(config);  // keep it across steps: its stages work incrementally

  // The planner works on the robot's BASE pose (x, y, z of the base, yaw). The CLI's --pose is
  // the SENSOR's position and yaw; baseFromSensor converts (mount height and offsets).
  const RobotPose start =
      config.robot.baseFromSensor(Eigen::Vector3d(-5.4, -0.44, 0.5), /*sensor yaw*/ 0.0);
  // The robot stands there, so its body (grown by 0.3 m) is free even where the map is unknown.
  planner.addTraversed(start, 0.3);

  const planning::PlanResult result = planner.plan(map, start);
  // result.status: kPlanned, or why not (kNoFrontiers, kNoViewPose, ...); result.reason says more
  if (const planning::Candidate* best = result.chosenCandidate()) {
    std::printf("go to (%.2f, %.2f): %.1f nats in %.1f s\n", best->goal.x, best->goal.y,
                best->information_nats, best->duration_s);
    // best->path: base waypoints; result.motion: the timed motion; best->sensing: sensing poses
  }
  // [/quickstart]
  std::printf("%s: %s (%zu candidates, %zu clusters)\n", planning::toString(result.status),
              result.reason.c_str(), result.candidates.size(), result.clusters);
  if (!note.empty()) std::printf("note: %s\n", note.c_str());

  example::check(result.status == planning::PlanStatus::kPlanned, "a CSQMI action is planned");
  const planning::Candidate* best = result.chosenCandidate();
  if (best == nullptr) return example::result();
  // The chosen action has the best score of every ranked candidate (eq. 3: information / D).
  double best_score = -std::numeric_limits<double>::infinity();
  for (const planning::Candidate& c : result.candidates)
    if (c.status == planning::CandidateStatus::kRanked) best_score = std::max(best_score, c.score);
  example::check(best->score == best_score, "the chosen action has the highest CSQMI / D");
  example::check(std::abs(best->score - best->information_nats /
                                            std::max(best->duration_s, config.min_duration_s)) <
                     1e-9 * std::max(1.0, best->score),
                 "its score is its information over its duration");
  // Independent of the roadmap: every timed pose of the motion is collision-free on this map.
  const planning::CollisionChecker checker(map, config.robot, config.collision,
                                           &planner.freeVolume());
  bool free = !result.motion.empty();
  for (const planning::TimedPose& p : planning::timedPath(config.robot, best->path, 0.05))
    free = free && checker.isValid(p.pose);
  example::check(free, "every pose along the chosen path is collision-free");
  example::check(std::abs(result.motion.back().t_s - best->duration_s) < 1e-6,
                 "the motion takes the action's duration");

  // Nearest frontier on the same map and seed: the same candidates, the smallest D chosen.
  planning::PlannerConfig frontier_config = config;
  frontier_config.policy = planning::Policy::kFrontier;
  planning::Planner frontier(frontier_config);
  frontier.addTraversed(start, 0.3);
  const planning::PlanResult near = frontier.plan(map, start);
  bool same = near.candidates.size() == result.candidates.size();
  double smallest_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; same && i < near.candidates.size(); ++i) {
    same = near.candidates[i].cluster_id == result.candidates[i].cluster_id &&
           near.candidates[i].status == result.candidates[i].status;
    if (near.candidates[i].status == planning::CandidateStatus::kRanked)
      smallest_d = std::min(smallest_d, near.candidates[i].duration_s);
  }
  example::check(same, "nearest frontier sees the same candidates");
  example::check(near.chosenCandidate() != nullptr &&
                     near.chosenCandidate()->duration_s == smallest_d,
                 "nearest frontier picks the smallest travel time");
  return example::result();
}
