#include "csqmi/planning/view_poses.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "csqmi/internal/constants.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"
#include "csqmi/mapping/ray_traversal.hpp"

namespace csqmi::planning {

namespace {
using internal::kPi;
const std::vector<ViewPose> kNoPoses;

bool intersects(const Eigen::AlignedBox3d& a, const Eigen::AlignedBox3d& b) {
  return !a.isEmpty() && !b.isEmpty() && (a.min().array() <= b.max().array()).all() &&
         (b.min().array() <= a.max().array()).all();
}
}  // namespace

void ViewPoseConfig::validate() const {
  Validator v("ViewPoseConfig");
  v.requirePositive(min_distance_m, "min_distance_m");
  v.requirePositive(max_distance_m, "max_distance_m");
  v.check(!(max_distance_m < min_distance_m), "max_distance_m", "must not be below min_distance_m");
  v.check(samples_per_cluster >= 1, "samples_per_cluster", "must be at least 1");
  v.check(poses_per_cluster >= 1, "poses_per_cluster", "must be at least 1");
  v.requireNonNegative(min_visible_cells, "min_visible_cells");
  v.check(max_cells_checked >= 1, "max_cells_checked", "must be at least 1");
  v.throwIfInvalid();
}

ViewPoseTable::ViewPoseTable(const RobotModel& robot, information::SensorModel sensor,
                             ViewPoseConfig config)
    : robot_(robot), sensor_(std::move(sensor)), config_(config) {
  robot_.validate();
  sensor_.validate();
  config_.validate();
  // The footprint: the angular extent of the beams (sector centres: slightly conservative).
  double h = 0.0, v = 0.0;
  for (const Eigen::Vector3d& d : sensor_.S_directions) {
    h = std::max(h, std::abs(std::atan2(d.y(), d.x())));
    v = std::max(v, std::abs(std::atan2(d.z(), std::hypot(d.x(), d.y()))));
  }
  tan_half_h_ = std::tan(std::min(h, 0.499 * kPi));
  tan_half_v_ = std::tan(std::min(v, 0.499 * kPi));
}

void ViewPoseTable::setGroundHeight(double z_m) {
  if (!std::isfinite(z_m)) {
    throw InvalidArgument("ViewPoseTable::setGroundHeight: z_m is not finite");
  }
  ground_z_m_ = z_m;
}

double ViewPoseTable::expectedVisible(const mapping::OccupancyMap& map, const SensorPose& sensor,
                                      const std::vector<mapping::VoxelKey>& cells,
                                      size_t* in_footprint) const {
  const Pose T_S_W = sensor.T_W_S().inverse();
  const Eigen::Vector3d o = sensor.position();
  // From outside the key range no ray could be walked, so every cell in the footprint counted as
  // seen with probability 1.
  mapping::VoxelKey origin_key;
  if (!map.coordToKeyChecked(o, &origin_key)) {
    std::ostringstream os;
    os << "ViewPoseTable::expectedVisible: the sensor (" << o.transpose()
       << ") is outside the map's key range";
    throw OutOfRange(os.str());
  }
  const double res = map.resolution();
  const double z_min = sensor_.beam.z_min_m, z_max = sensor_.beam.z_max_m;
  mapping::OccupancyMap::ConstAccessor acc(map);
  double sum = 0.0;
  size_t inside = 0;
  for (const mapping::VoxelKey& k : cells) {
    const Eigen::Vector3d c = map.keyToCenter(k);
    const Eigen::Vector3d p = T_S_W * c;
    const double range = p.norm();
    if (!(p.x() > 0.0) || range < z_min || range > z_max) continue;
    const double planar = std::hypot(p.x(), p.y());
    if (std::abs(p.y()) > tan_half_h_ * p.x() || std::abs(p.z()) > tan_half_v_ * planar) continue;
    ++inside;
    // Probability that a ray from the sensor reaches the cell: prod (1 - o_i) over the cells in
    // between (Sect. V: "the probability that the ray reaches the cluster is high").
    const Eigen::Vector3d dir = (c - o) / range;
    double pass = 1.0;
    bool first = true;
    mapping::forEachBeamCell(o, dir, range, res, [&](const mapping::VoxelKey& q, double, double) {
      if (q == k) return false;
      if (first) {  // the sensor's own cell
        first = false;
        return true;
      }
      pass *= 1.0 - acc.probability(q);
      return pass > 1e-4;
    });
    sum += pass;
  }
  if (in_footprint) *in_footprint = inside;
  return sum;
}

std::vector<ViewPose> ViewPoseTable::sample(const mapping::OccupancyMap& map,
                                            const CollisionChecker& checker,
                                            const FrontierCluster& c, ViewPoseStats* stats) const {
  // One generator per (seed, cluster): the same cluster gets the same samples whatever the order.
  const uint64_t attempt = attempts_[c.id]++;
  std::mt19937_64 rng(config_.seed * 0x9E3779B97F4A7C15ull ^
                      (c.id + 0x632BE59BD9B4E019ull + attempt * 0xD1B54A32D192ED03ull));
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  // Evenly spread subset of the cluster's cells for the ray tests.
  std::vector<mapping::VoxelKey> probe;
  const size_t n = c.cells.size();
  const size_t m = std::min(n, config_.max_cells_checked);
  for (size_t i = 0; i < m; ++i) probe.push_back(c.cells[i * n / m]);
  const double scale = static_cast<double>(n) / static_cast<double>(m);
  const double need = std::min(config_.min_visible_cells, 0.5 * static_cast<double>(n));
  const bool has_side = c.free_side.squaredNorm() > 0.25;
  const double side_angle = has_side ? std::atan2(c.free_side.y(), c.free_side.x()) : 0.0;
  const double ground_z = ground_z_m_;
  std::vector<ViewPose> kept;
  // Draws whose sensor point lies in a cell not known to be free are redrawn (cheaply, up to
  // kDrawsPerSample per sample): near a frontier most of the annulus is still unknown, and a pose
  // there fails the collision test anyway (unknown = obstacle), so counting those draws as samples
  // left most clusters without any pose.
  constexpr size_t kDrawsPerSample = 8;
  const size_t max_draws = kDrawsPerSample * config_.samples_per_cluster;
  size_t draws = 0;
  for (size_t s = 0; s < config_.samples_per_cluster && draws < max_draws; ++draws) {
    const double r = config_.min_distance_m +
                     (config_.max_distance_m - config_.min_distance_m) * std::sqrt(u01(rng));
    double a = 2.0 * kPi * u01(rng);
    if (has_side && u01(rng) < 0.75) a = side_angle + (u01(rng) - 0.5) * kPi;  // free half-plane
    Eigen::Vector3d W_p_S(c.centroid.x() + r * std::cos(a), c.centroid.y() + r * std::sin(a), 0.0);
    RobotPose base;
    if (robot_.kind == RobotKind::kGround) {
      W_p_S.z() = ground_z + robot_.mount.R_t_S.z();
    } else {
      const double lo = std::max(robot_.min_altitude_m, c.centroid.z() - 1.5);
      const double hi = std::min(robot_.max_altitude_m, c.centroid.z() + 1.5);
      const double z = lo <= hi ? lo + (hi - lo) * u01(rng)
                                : robot_.min_altitude_m +
                                      (robot_.max_altitude_m - robot_.min_altitude_m) * u01(rng);
      W_p_S.z() = z + robot_.mount.R_t_S.z();
    }
    // Point the sensor (not the base: the mount may carry a yaw offset) at the centroid.
    const double yaw =
        wrapAngle(std::atan2(c.centroid.y() - W_p_S.y(), c.centroid.x() - W_p_S.x()) -
                  robot_.mount.yaw_offset_rad);
    mapping::VoxelKey sk;
    if (!map.coordToKeyChecked(W_p_S, &sk) || map.state(sk) != mapping::CellState::kFree) {
      ++stats->rejected_unknown;
      continue;
    }
    ++s;
    ++stats->samples;
    base = robot_.baseFromSensor(W_p_S, yaw);
    if (robot_.kind == RobotKind::kGround) base.z = ground_z;
    if (!checker.isValid(base)) {
      ++stats->rejected_collision;
      continue;
    }
    const double seen = scale * expectedVisible(map, robot_.sensorPose(base), probe);
    if (seen < need || seen <= 0.0) {
      ++stats->rejected_visibility;
      continue;
    }
    kept.push_back(ViewPose{base, seen, c.id});
  }
  std::stable_sort(kept.begin(), kept.end(), [](const ViewPose& x, const ViewPose& y) {
    return x.expected_visible > y.expected_visible;
  });
  if (kept.size() > config_.poses_per_cluster) kept.resize(config_.poses_per_cluster);
  return kept;
}

ViewPoseStats ViewPoseTable::refresh(const mapping::OccupancyMap& map,
                                     const CollisionChecker& checker,
                                     const FrontierTracker& frontiers,
                                     const std::vector<Eigen::AlignedBox3d>& changed) {
  ViewPoseStats stats;
  // Drop clusters that no longer exist.
  for (auto it = table_.begin(); it != table_.end();) {
    if (frontiers.cluster(it->first) == nullptr) {
      regions_.erase(it->first);
      attempts_.erase(it->first);
      it = table_.erase(it);
    } else {
      ++it;
    }
  }
  // Changes within this distance of a cluster can change what its view poses see or hit.
  const double reach = config_.max_distance_m + 0.5;
  for (const FrontierCluster& c : frontiers.clusters()) {
    auto it = table_.find(c.id);
    // New clusters, and clusters that have no pose: the free space around them may have grown
    // since (each attempt draws new samples), otherwise a cluster first sampled while its
    // surroundings were unknown would stay without a pose for ever.
    bool resample = it == table_.end() || it->second.empty();
    if (!resample) {
      const Eigen::AlignedBox3d& region = regions_[c.id];
      for (const Eigen::AlignedBox3d& b : changed) {
        if (intersects(region, b)) {
          resample = true;
          break;
        }
      }
    }
    if (!resample) {
      // Kept: re-check collisions only (cheap), the map may have grown obstacles nearby.
      auto& v = it->second;
      v.erase(std::remove_if(v.begin(), v.end(),
                             [&](const ViewPose& p) { return !checker.isValid(p.base); }),
              v.end());
      ++stats.clusters_kept;
      if (v.empty()) ++stats.clusters_without_pose;
      continue;
    }
    ++stats.clusters_sampled;
    table_[c.id] = sample(map, checker, c, &stats);
    Eigen::AlignedBox3d region = c.bounds;
    region.extend(c.bounds.min() - Eigen::Vector3d::Constant(reach));
    region.extend(c.bounds.max() + Eigen::Vector3d::Constant(reach));
    regions_[c.id] = region;
    if (table_[c.id].empty()) ++stats.clusters_without_pose;
  }
  return stats;
}

const std::vector<ViewPose>& ViewPoseTable::poses(uint64_t cluster_id) const {
  auto it = table_.find(cluster_id);
  return it == table_.end() ? kNoPoses : it->second;
}

size_t ViewPoseTable::numPoses() const {
  size_t n = 0;
  for (const auto& [id, v] : table_) n += v.size();
  return n;
}

}  // namespace csqmi::planning
