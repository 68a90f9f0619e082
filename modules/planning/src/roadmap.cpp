// The persistent roadmap (roadmap.hpp), composed of:
//   roadmap_context   robot, config, sampling box, body checks at vertices, edges and turns
//   roadmap_graph     vertices, edges, adjacency, the arcs (CSR) and the nearest-neighbour index
//   roadmap_growth    sampling, crowding, grow, useful cycles, invalidate
//   roadmap_search    line-graph Dijkstra and the assembly of travelTimes()
//   roadmap_goals     start arcs, goal candidates, lazy goal checks, aerial-box transition rounds
//   roadmap_paths     pathValid() and the greedy duration pass of simplify()
//   roadmap_ompl      the OMPL adapters (GNAT index, validators, seeded simplifier): the one
//                     translation unit of the roadmap that includes OMPL headers
#include "csqmi/planning/roadmap.hpp"

#include <cmath>
#include <utility>

#include "csqmi/core/validate.hpp"
#include "roadmap_common.hpp"
#include "roadmap_context.hpp"
#include "roadmap_graph.hpp"
#include "roadmap_growth.hpp"
#include "roadmap_paths.hpp"
#include "roadmap_search.hpp"

namespace csqmi::planning {

using roadmap_detail::kPi;

const char* toString(ReachStatus s) {
  switch (s) {
    case ReachStatus::kReached:
      return "reached";
    case ReachStatus::kGoalInvalid:
      return "goal_invalid";
    case ReachStatus::kNoConnection:
      return "no_connection";
    case ReachStatus::kStartInvalid:
      return "start_invalid";
  }
  return "?";
}

void RoadmapConfig::validate() const {
  Validator v("RoadmapConfig");
  v.check(k_neighbors >= 1, "k_neighbors", "must be at least 1");
  v.check(connection_candidates >= 1, "connection_candidates", "must be at least 1");
  v.check(goal_connection_checks >= 1, "goal_connection_checks", "must be at least 1");
  v.requirePositive(max_edge_length_m, "max_edge_length_m");
  v.requirePositive(goal_connection_radius_m, "goal_connection_radius_m");
  const bool bounds_finite = bounds.min().allFinite() && bounds.max().allFinite();
  v.check(bounds_finite && !bounds.isEmpty(), "bounds",
          "must be a finite, non-empty box (min <= max on every axis)");
  v.check(std::isnan(ground_z_m) || std::isfinite(ground_z_m), "ground_z_m",
          "must be finite or NaN (unset)");
  v.requireNonNegative(min_vertex_separation_m, "min_vertex_separation_m");
  v.requirePositive(density_radius_m, "density_radius_m");
  v.check(useful_cycle_stretch >= 1.0, "useful_cycle_stretch", "must be at least 1");
  v.requirePositive(useful_cycle_radius_m, "useful_cycle_radius_m");
  v.check(focus_fraction >= 0.0 && focus_fraction <= 1.0, "focus_fraction", "must be in [0, 1]");
  v.check(yaw_check_step_rad > 0.0 && yaw_check_step_rad <= kPi / 4.0, "yaw_check_step_rad",
          "must be in (0, pi/4]");
  v.check(num_threads <= 256, "num_threads", "is implausibly large (> 256)");
  v.throwIfInvalid();
}

// ------------------------------------------------------------------------------------------------

struct Roadmap::Impl {
  roadmap_detail::RoadmapContext ctx;  // never changes after construction
  roadmap_detail::RoadmapGraph graph;
  roadmap_detail::RoadmapGrowth growth;

  Impl(const RobotModel& robot, RoadmapConfig config)
      : ctx(robot, std::move(config)), graph(ctx), growth(ctx, graph) {}
};

Roadmap::Roadmap(const RobotModel& robot, RoadmapConfig config)
    : impl_(std::make_unique<Impl>(robot, std::move(config))) {}
Roadmap::~Roadmap() = default;
Roadmap::Roadmap(Roadmap&&) noexcept = default;
Roadmap& Roadmap::operator=(Roadmap&&) noexcept = default;

GrowStats Roadmap::grow(const ValidityOracle& oracle, size_t samples,
                        const std::vector<Eigen::AlignedBox3d>* focus) {
  return impl_->growth.grow(oracle, samples, focus);
}

GrowStats Roadmap::growStep(const ValidityOracle& oracle,
                            const std::vector<Eigen::AlignedBox3d>* focus) {
  const RoadmapConfig& cfg = impl_->ctx.cfg;
  const size_t n = impl_->growth.grownOnce() ? cfg.samples_per_step : cfg.initial_samples;
  return impl_->growth.grow(oracle, n, focus);
}

size_t Roadmap::invalidate(const ValidityOracle& oracle,
                           const std::vector<Eigen::AlignedBox3d>& changed) {
  return impl_->growth.invalidate(oracle, changed);
}

std::vector<TravelResult> Roadmap::travelTimes(const ValidityOracle& oracle, const RobotPose& start,
                                               const std::vector<RobotPose>& goals) const {
  return roadmap_detail::travelTimes(impl_->ctx, impl_->graph, oracle, start, goals);
}

Waypoints Roadmap::simplify(const ValidityOracle& oracle, const Waypoints& path) const {
  return roadmap_detail::simplifyPath(impl_->ctx, oracle, path);
}

bool Roadmap::pathValid(const ValidityOracle& oracle, const Waypoints& path) const {
  return roadmap_detail::pathValid(impl_->ctx, oracle, path);
}

size_t Roadmap::numVertices() const { return impl_->graph.liveVertices(); }
size_t Roadmap::numEdges() const { return impl_->graph.liveEdges(); }

std::vector<Eigen::Vector3d> Roadmap::vertexPositions() const {
  std::vector<Eigen::Vector3d> out;
  out.reserve(impl_->graph.liveVertices());
  for (const auto& v : impl_->graph.vertices()) {
    if (v.alive) out.push_back(v.p);
  }
  return out;
}

std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> Roadmap::edgeSegments() const {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> out;
  const roadmap_detail::RoadmapGraph& g = impl_->graph;
  out.reserve(g.liveEdges());
  for (const auto& e : g.edges()) {
    if (e.alive) out.emplace_back(g.position(e.a), g.position(e.b));
  }
  return out;
}

const RobotModel& Roadmap::robot() const { return impl_->ctx.robot; }
const RoadmapConfig& Roadmap::config() const { return impl_->ctx.cfg; }

}  // namespace csqmi::planning
