#pragma once
// The candidates.csv columns of `csqmi plan`, shared with `csqmi explore`'s step_candidates.csv
// (the same columns after a leading `step`).
#include <ostream>
#include <vector>

#include "csqmi/planning/frontiers.hpp"
#include "csqmi/planning/planner.hpp"

namespace csqmi::app {
/// The header line (with a leading "step," when `with_step`).
void writeCandidatesHeader(std::ostream& os, bool with_step);
/// One candidate's row (with a leading step number when `step` >= 0).
void writeCandidateRow(std::ostream& os, const planning::Candidate& c, long step = -1);
/// clusters.csv: one row per frontier cluster of a planning step (id, cells, small, centroid,
/// bounds, the side of its free space, its candidates: all, ranked, and whether one was chosen).
void writeClustersCsv(std::ostream& os, const std::vector<planning::FrontierCluster>& clusters,
                      const planning::PlanResult& plan);
}  // namespace csqmi::app
