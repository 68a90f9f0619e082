// Quick start, "Score a sensor pose and a multi-pose action" (docs/quickstart.md): CSQMI of what
// an RGB-D camera would see from a pose (Charrow et al. 2015, Alg. 1), on a building map.
//   score_poses data/worlds/geb079.bt
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "check.hpp"
// [quickstart:score]
#include "csqmi/core/robot_model.hpp"
#include "csqmi/information/action_information.hpp"
#include "csqmi/io/map_export.hpp"
using namespace csqmi;
// [/quickstart]

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: score_poses MAP.bt\n");
    return 2;
  }
  const std::string map_path = argv[1];
  // [quickstart:score]
  const mapping::OccupancyMap map = io::importBt(map_path);  // or mapping::loadMap(".csqmi")

  // The sensor: the paper's RGB-D camera (58 x 48 deg, 20 x 20 beams, 0.5-4.5 m, sigma 3 cm).
  information::ActionConfig config;  // gamma = 0.1 (eq. 14), CSQMI per beam
  config.compute_independent_sum = true;  // also report the sum over all beams
  const information::ActionEvaluator evaluator(information::SensorModel::rgbd(), config);

  // A sensor pose is x-forward (SensorPose). Here: a camera 0.5 m above a robot base standing in
  // a corridor of geb079, looking along +x. (A PCD cloud's pose is the optical frame, z forward:
  // score it as toSensor(OpticalPose(T_W_C)).)
  SensorMount mount;
  mount.R_t_S = Eigen::Vector3d(0.0, 0.0, 0.5);
  const SensorPose pose = sensorPoseOf(RobotPose(-5.4, -0.44, 0.0, 0.0), mount);
  const information::ActionResult one = evaluator.evaluatePose(map, pose);
  // one.nats, one.beams_used of one.beams_total
  // [/quickstart]
  std::printf("one pose: %.3f nats from %zu of %zu beams (all beams, as if independent: %.3f)\n",
              one.nats, one.beams_used, one.beams_total, one.independent_sum_nats);

  // [quickstart:score]
  // A multi-pose action: the poses a robot passes through (here it turns on the spot), scored
  // together by Alg. 1 so that beams seeing the same cells are not counted twice.
  const double deg = std::acos(-1.0) / 180.0;
  std::vector<SensorPose> action;
  for (const double yaw_deg : {0.0, 60.0, 120.0}) {
    action.push_back(sensorPoseOf(RobotPose(-5.4, -0.44, 0.0, yaw_deg * deg), mount));
  }
  const information::ActionResult turn = evaluator.evaluate(map, action);
  // [/quickstart]
  std::printf("3-pose action: %.3f nats from %zu of %zu beams\n", turn.nats, turn.beams_used,
              turn.beams_total);

  // What Alg. 1 implies: the action visits the first pose's beams first, exactly as the pose
  // alone, and only adds non-negative terms after them; the accepted beams are a subset of all.
  example::check(map.state(map.coordToKey(pose.position())) == mapping::CellState::kFree,
                 "the camera stands in a free cell of the map");
  example::check(one.beams_total == 400 && turn.beams_total == 1200, "400 beams per pose");
  example::check(std::isfinite(one.nats) && one.nats > 0.0 && one.beams_used >= 1,
                 "the pose has positive information");
  example::check(one.nats <= one.independent_sum_nats + 1e-9,
                 "Alg. 1's subset carries at most the sum over all beams");
  example::check(turn.nats >= one.nats - 1e-9 && turn.beams_used >= one.beams_used,
                 "the action is worth at least its first pose");
  // The frame conversion is lossless: optical and back gives the same score.
  const double round_trip = evaluator.evaluatePose(map, toSensor(toOptical(pose))).nats;
  example::check(std::abs(round_trip - one.nats) <= 1e-9 * std::max(1.0, one.nats),
                 "toSensor(toOptical(pose)) scores the same");
  return example::result();
}
