#include "ranking.hpp"

#include <omp.h>

#include <algorithm>
#include <exception>

#include "csqmi/planning/roadmap.hpp"
#include "stage_configs.hpp"

namespace csqmi::planning {

namespace {
information::ActionConfig actionConfig(const PlannerConfig& c) {
  information::ActionConfig ac;
  ac.gamma = c.gamma;
  ac.metric =
      c.policy == Policy::kMi ? information::BeamMetric::kFsmi : information::BeamMetric::kCsqmi;
  ac.record_used_beams = false;
  return ac;
}
}  // namespace

Ranker::Ranker(const PlannerConfig& config)
    : config_(config),
      with_information_(config.policy != Policy::kFrontier),
      evaluator_(config.sensor, actionConfig(config)) {}

void Ranker::score(const mapping::OccupancyMap& map, Candidate& c) const {
  c.sensing =
      sensingPoses(config_.robot, c.path, config_.sensing_spacing_m, config_.sensing_turn_deg);
  const double D = std::max(c.duration_s, config_.min_duration_s);
  if (!with_information_) {
    c.score = -D;  // nearest frontier: the smallest D wins
    return;
  }
  std::vector<SensorPose> S;
  S.reserve(c.sensing.size());
  for (const TimedPose& p : c.sensing) S.push_back(config_.robot.sensorPose(p.pose));
  const information::ActionResult a = evaluator_.evaluate(map, S);  // Alg. 1
  c.information_nats = a.nats;
  c.beams_used = a.beams_used;
  c.beams_total = a.beams_total;
  c.score = a.nats / D;  // eq. (3)
}

void Ranker::scoreAll(const mapping::OccupancyMap& map, const std::vector<size_t>& ranked,
                      std::vector<Candidate>* candidates) const {
  const int n = static_cast<int>(ranked.size());
  const int threads = static_cast<int>(resolvedThreads(config_.num_threads));
  // One OpenMP pool for the process (its threads persist across calls): no threads spawned per
  // step. Each candidate writes only its own slot, so the result does not depend on the order.
  std::exception_ptr error;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (int i = 0; i < n; ++i) {
    try {
      score(map, (*candidates)[ranked[static_cast<size_t>(i)]]);
    } catch (...) {
#pragma omp critical
      error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
}

void Ranker::sortBestFirst(std::vector<size_t>* ranked, const std::vector<Candidate>& candidates) {
  std::sort(ranked->begin(), ranked->end(), [&](size_t a, size_t b) {
    const Candidate &x = candidates[a], &y = candidates[b];
    if (x.score != y.score) return x.score > y.score;
    return x.id < y.id;  // deterministic ties
  });
}

void Ranker::simplifyBest(const mapping::OccupancyMap& map, const Roadmap& roadmap,
                          const CollisionChecker& checker, std::vector<size_t>* ranked,
                          std::vector<Candidate>* candidates) const {
  sortBestFirst(ranked, *candidates);
  for (size_t i = 0; i < std::min(config_.simplify_top, ranked->size()); ++i) {
    Candidate& c = (*candidates)[(*ranked)[i]];
    Waypoints s = roadmap.simplify(checker, c.path);
    const double d = pathDuration(config_.robot, s);
    if (d < c.duration_s - 1e-9) {
      c.path = std::move(s);
      c.duration_s = d;
      c.length_m = pathLength(c.path);
      c.simplified = true;
      score(map, c);
    }
  }
  sortBestFirst(ranked, *candidates);
}

}  // namespace csqmi::planning
