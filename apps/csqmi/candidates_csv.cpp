#include "candidates_csv.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <string>

namespace csqmi::app {

namespace {
std::string num(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}
std::string csvText(const std::string& s) {
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}
}  // namespace

void writeCandidatesHeader(std::ostream& os, bool with_step) {
  if (with_step) os << "step,";
  os << "id,chosen,status,reason,score,information_nats,duration_s,length_m,beams_used,"
        "beams_total,sensing_poses,goal_x,goal_y,goal_z,goal_yaw,cluster_id,cluster_cells,"
        "cluster_x,cluster_y,cluster_z,simplified\n";
}

void writeCandidateRow(std::ostream& os, const planning::Candidate& c, long step) {
  namespace pl = csqmi::planning;
  if (step >= 0) os << step << ',';
  os << c.id << ',' << (c.chosen ? 1 : 0) << ',' << pl::toString(c.status) << ','
     << csvText(c.reason) << ',' << num(c.score) << ',' << num(c.information_nats) << ','
     << num(c.duration_s) << ',' << num(c.length_m) << ',' << c.beams_used << ',' << c.beams_total
     << ',' << c.sensing.size() << ',' << num(c.goal.x) << ',' << num(c.goal.y) << ','
     << num(c.goal.z) << ',' << num(c.goal.yaw_rad) << ',' << c.cluster_id << ',' << c.cluster_cells
     << ',' << num(c.cluster_centroid.x()) << ',' << num(c.cluster_centroid.y()) << ','
     << num(c.cluster_centroid.z()) << ',' << (c.simplified ? 1 : 0) << '\n';
}

void writeClustersCsv(std::ostream& os, const std::vector<planning::FrontierCluster>& clusters,
                      const planning::PlanResult& plan) {
  os << "id,cells,small,centroid_x,centroid_y,centroid_z,min_x,min_y,min_z,max_x,max_y,max_z,"
        "free_side_x,free_side_y,free_side_z,candidates,ranked,chosen\n";
  for (const planning::FrontierCluster& c : clusters) {
    size_t n = 0, ranked = 0;
    bool chosen = false;
    for (const planning::Candidate& k : plan.candidates) {
      if (k.cluster_id != c.id) continue;
      ++n;
      ranked += k.status == planning::CandidateStatus::kRanked ? 1 : 0;
      chosen = chosen || k.chosen;
    }
    os << c.id << ',' << c.cells.size() << ',' << (c.small ? 1 : 0) << ',' << num(c.centroid.x())
       << ',' << num(c.centroid.y()) << ',' << num(c.centroid.z()) << ',' << num(c.bounds.min().x())
       << ',' << num(c.bounds.min().y()) << ',' << num(c.bounds.min().z()) << ','
       << num(c.bounds.max().x()) << ',' << num(c.bounds.max().y()) << ','
       << num(c.bounds.max().z()) << ',' << num(c.free_side.x()) << ',' << num(c.free_side.y())
       << ',' << num(c.free_side.z()) << ',' << n << ',' << ranked << ',' << (chosen ? 1 : 0)
       << '\n';
  }
}

}  // namespace csqmi::app
