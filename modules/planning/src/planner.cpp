#include "csqmi/planning/planner.hpp"

#include <omp.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"

namespace csqmi::planning {

namespace {
constexpr double kPi = 3.14159265358979323846;
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

const char* toString(Policy p) {
  switch (p) {
    case Policy::kCsqmi:
      return "csqmi";
    case Policy::kFrontier:
      return "frontier";
    case Policy::kMi:
      return "mi";
  }
  return "?";
}

Policy policyFromString(const std::string& s) {
  if (s == "csqmi") return Policy::kCsqmi;
  if (s == "frontier") return Policy::kFrontier;
  if (s == "mi") return Policy::kMi;
  throw InvalidArgument("unknown policy '" + s + "' (known: csqmi, frontier, mi)");
}

const char* toString(CandidateStatus s) {
  switch (s) {
    case CandidateStatus::kRanked:
      return "ranked";
    case CandidateStatus::kUnreachable:
      return "unreachable";
    case CandidateStatus::kNoViewPose:
      return "no_view_pose";
    case CandidateStatus::kSmallCluster:
      return "small_cluster";
    case CandidateStatus::kBlacklisted:
      return "blacklisted";
    case CandidateStatus::kNotRanked:
      return "not_ranked";
  }
  return "?";
}

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kPlanned:
      return "planned";
    case PlanStatus::kNoFrontiers:
      return "no_frontiers";
    case PlanStatus::kNoReachableViewPose:
      return "no_reachable_view_pose";
    case PlanStatus::kNoViewPose:
      return "no_view_pose";
    case PlanStatus::kBelowThreshold:
      return "below_threshold";
  }
  return "?";
}

mapping::OccupancyParams planningOccupancy() {
  mapping::OccupancyParams p;
  p.prob_hit = 0.7;
  p.prob_miss = 0.4;
  p.clamp_min = 0.03;
  p.clamp_max = 0.97;
  p.occupied_threshold = 0.5;
  return p;
}

mapping::OccupancyMap conditionForPlanning(const mapping::OccupancyMap& map,
                                           const mapping::OccupancyParams& params,
                                           std::string* note) {
  params.validate();
  const mapping::OccupancyParams& in = map.config().occupancy;
  mapping::MapConfig cfg = map.config();
  cfg.occupancy = params;
  mapping::OccupancyMap out(cfg);
  const mapping::LogOddsParams li(in), lo(params);
  size_t moved_free = 0, moved_occ = 0, clamped = 0;
  map.forEachKnown([&](const mapping::VoxelKey& k, float v) {
    const bool occ = v > li.occupied;
    float nv = v;
    // Cells at the input's bounds (within float rounding) move to the planning bounds.
    if (v <= li.min + 1e-4f) {
      nv = lo.min;
      ++moved_free;
    } else if (v >= li.max - 1e-4f) {
      nv = lo.max;
      ++moved_occ;
    } else {
      nv = std::min(std::max(v, lo.min), lo.max);
      if (nv != v) ++clamped;
    }
    // Keep the state (the thresholds may differ).
    if (occ && !(nv > lo.occupied)) nv = std::nextafter(lo.occupied, lo.max);
    if (!occ && nv > lo.occupied) nv = lo.occupied;
    out.setLogOdds(k, nv);
  });
  if (note) {
    note->clear();
    const bool same = in.prob_hit == params.prob_hit && in.prob_miss == params.prob_miss &&
                      in.clamp_min == params.clamp_min && in.clamp_max == params.clamp_max &&
                      in.occupied_threshold == params.occupied_threshold;
    if (!same) {
      std::ostringstream os;
      os << "map occupancy brought to the planning parameters (clamp " << in.clamp_min << " / "
         << in.clamp_max << " -> " << params.clamp_min << " / " << params.clamp_max
         << "): " << moved_free << " free cells at the lower bound and " << moved_occ
         << " occupied cells at the upper bound moved to the new bounds, " << clamped << " clamped";
      *note = os.str();
    }
  }
  return out;
}

void PlannerConfig::validate() const {
  robot.validate();
  sensor.validate();
  collision.validate();
  frontiers.validate();
  view_poses.validate();
  Validator v("PlannerConfig");
  v.check(gamma >= 0.0 && gamma <= 1.0, "gamma", "must lie in [0, 1]");
  v.requirePositive(sensing_spacing_m, "sensing_spacing_m");
  v.check(!(sensing_spacing_m < 1e-3), "sensing_spacing_m", "must be at least 0.001 m");
  v.requirePositive(sensing_turn_deg, "sensing_turn_deg");
  v.requireNonNegative(min_information_nats, "min_information_nats");
  v.requireNonNegative(min_information_mi_nats, "min_information_mi_nats");
  v.requirePositive(min_duration_s, "min_duration_s");
  v.check(max_candidates >= 1, "max_candidates", "must be at least 1");
  v.check(blacklist_after_failures >= 1, "blacklist_after_failures", "must be at least 1");
  v.requireNonNegative(blacklist_radius_m, "blacklist_radius_m");
  v.requireNonNegative(frontier_floor_margin_m, "frontier_floor_margin_m");
  v.check(num_threads <= 256, "num_threads", "is implausibly large (> 256)");
  if (!box.isEmpty()) {
    v.check(box.min().allFinite() && box.max().allFinite(), "box", "must be finite");
  }
  v.throwIfInvalid();
}

std::vector<TimedPose> sensingPoses(const RobotModel& robot, const Waypoints& path,
                                    double spacing_m, double turn_deg) {
  // A spacing of 0 (or below) never advanced the loop below: it appended poses forever. Below a
  // millimetre the output would be millions of poses per metre.
  if (!(std::isfinite(spacing_m) && spacing_m >= 1e-3)) {
    throw InvalidArgument("sensingPoses: spacing_m must be finite and at least 0.001 m (got " +
                          std::to_string(spacing_m) + ")");
  }
  if (!(turn_deg > 0.0)) {
    throw InvalidArgument("sensingPoses: turn_deg must be positive (got " +
                          std::to_string(turn_deg) + ")");
  }
  for (const RobotPose& p : path) {
    if (!p.isFinite()) throw InvalidArgument("sensingPoses: a waypoint is not finite");
  }
  std::vector<TimedPose> out;
  if (path.size() < 2) {
    if (!path.empty()) out.push_back({0.0, path.back()});
    return out;
  }
  const double turn_rad = turn_deg * kPi / 180.0;
  const std::vector<TimedPose> rows = timedPath(robot, path, 0.05);
  double dist = 0.0;                            // travelled since the last sensing pose
  double last_yaw = rows.front().pose.yaw_rad;  // heading at the last sensing pose
  for (size_t i = 1; i < rows.size(); ++i) {
    const TimedPose& a = rows[i - 1];
    const TimedPose& b = rows[i];
    const double seg = (b.pose.position() - a.pose.position()).norm();
    // One every `spacing_m` of travel (interpolated inside straight segments).
    double walked = 0.0;
    while (seg > 0.0 && dist + (seg - walked) >= spacing_m) {
      walked += spacing_m - dist;
      const double f = walked / seg;
      TimedPose p;
      p.t_s = a.t_s + f * (b.t_s - a.t_s);
      p.pose.x = a.pose.x + f * (b.pose.x - a.pose.x);
      p.pose.y = a.pose.y + f * (b.pose.y - a.pose.y);
      p.pose.z = a.pose.z + f * (b.pose.z - a.pose.z);
      p.pose.yaw_rad = wrapAngle(a.pose.yaw_rad + f * angleDiff(a.pose.yaw_rad, b.pose.yaw_rad));
      out.push_back(p);
      last_yaw = p.pose.yaw_rad;
      dist = 0.0;
    }
    dist += seg - walked;
    // ... or when the heading has changed by turn_deg since the last one.
    if (std::abs(angleDiff(last_yaw, b.pose.yaw_rad)) >= turn_rad - 1e-12) {
      out.push_back(b);
      last_yaw = b.pose.yaw_rad;
      dist = 0.0;
    }
  }
  const TimedPose& goal = rows.back();
  const bool have_goal = !out.empty() && std::abs(out.back().t_s - goal.t_s) < 1e-9;
  if (!have_goal) out.push_back(goal);
  return out;
}

double sensingCeilingM(const RobotModel& robot, const information::SensorModel& sensor,
                       double ground_z_m, double range_m) {
  if (!(std::isfinite(range_m) && range_m >= 0.0)) {
    throw InvalidArgument("sensingCeilingM: range_m must be finite and >= 0 (got " +
                          std::to_string(range_m) + ")");
  }
  if (sensor.S_directions.empty()) sensor.validate();  // names S_directions
  const SensorPose S = robot.sensorPose(RobotPose(0.0, 0.0, ground_z_m, 0.0));
  const Eigen::Matrix3d R = S.T_W_S().rotation();
  double up = -1.0;  // sine of the steepest beam (upward when > 0)
  for (const Eigen::Vector3d& d : sensor.S_directions) up = std::max(up, (R * d.normalized()).z());
  // The beams are sector centres: allow half a sector more (half the smallest elevation step
  // between beam rows in the sensor frame; nothing for a planar fan).
  std::vector<double> el;
  for (const Eigen::Vector3d& d : sensor.S_directions)
    el.push_back(std::asin(std::clamp(d.normalized().z(), -1.0, 1.0)));
  std::sort(el.begin(), el.end());
  double step = 0.0;
  for (size_t i = 1; i < el.size(); ++i) {
    const double g = el[i] - el[i - 1];
    if (g > 1e-6 && (step == 0.0 || g < step)) step = g;
  }
  const double a = std::asin(std::min(1.0, up)) + 0.5 * step;
  up = std::sin(std::min(0.5 * kPi, a));
  if (!(up > 0.0)) up = 0.0;
  return S.position().z() + up * range_m;
}

namespace {
struct FailedGoal {
  Eigen::Vector3d position;
  int failures = 0;
  bool blacklisted = false;
};

Eigen::AlignedBox3d blockBox(const mapping::BlockKey& b, double res) {
  const mapping::VoxelKey k0 = mapping::keyOf(b, 0);
  const Eigen::Vector3d lo = mapping::keyToMinCorner(k0, res);
  return Eigen::AlignedBox3d(lo, lo + Eigen::Vector3d::Constant(res * mapping::kBlockEdge));
}
}  // namespace

struct Planner::Impl {
  explicit Impl(const PlannerConfig& c) : free_volume(1.0), frontiers(c.frontiers) {}
  FreeVolume free_volume;
  FrontierTracker frontiers;
  std::unique_ptr<ViewPoseTable> view_poses;
  std::unique_ptr<Roadmap> roadmap;
  struct Traversed {
    RobotPose pose;
    double extra_margin_m;
  };
  std::vector<Traversed> traversed;  // poses whose body is free (added to a FreeVolume per map)
  void addBody(const RobotModel& robot, const RobotPose& pose, double extra) {
    if (extra <= 0.0) {
      free_volume.addBody(robot, pose);
      return;
    }
    RobotModel grown = robot;
    grown.body.margin_m += extra;
    free_volume.addBody(grown, pose);
  }
  double resolution = 0.0;
  uint64_t log_cursor = 0;
  bool have_cursor = false;
  uint64_t last_version = 0;
  std::vector<FailedGoal> failed;
  information::ActionEvaluator evaluator{information::SensorModel::rgbd()};
};

Planner::Planner(PlannerConfig config) : config_(std::move(config)) {
  config_.validate();
  impl_ = std::make_unique<Impl>(config_);
  information::ActionConfig ac;
  ac.gamma = config_.gamma;
  ac.metric = config_.policy == Policy::kMi ? information::BeamMetric::kFsmi
                                            : information::BeamMetric::kCsqmi;
  ac.record_used_beams = false;
  impl_->evaluator = information::ActionEvaluator(config_.sensor, ac);
}

Planner::~Planner() = default;

const FreeVolume& Planner::freeVolume() const { return impl_->free_volume; }
const FrontierTracker& Planner::frontiers() const { return impl_->frontiers; }
uint64_t Planner::consumedLogCursor() const { return impl_->log_cursor; }

void Planner::addTraversed(const RobotPose& pose, double extra_margin_m) {
  if (!pose.isFinite()) throw InvalidArgument("Planner::addTraversed: pose is not finite");
  if (!(extra_margin_m >= 0.0) || extra_margin_m > 5.0) {
    throw InvalidArgument("Planner::addTraversed: extra_margin_m must lie in [0, 5] m");
  }
  impl_->traversed.push_back({pose, extra_margin_m});
  if (impl_->resolution > 0.0) impl_->addBody(config_.robot, pose, extra_margin_m);
}

void Planner::reportFailure(const Eigen::Vector3d& goal) {
  // A NaN goal matched no earlier failure and was never blacklisted.
  if (!goal.allFinite()) {
    throw InvalidArgument("Planner::reportFailure: goal_position is not finite");
  }
  for (FailedGoal& f : impl_->failed) {
    if ((f.position - goal).norm() <= config_.blacklist_radius_m) {
      if (++f.failures >= config_.blacklist_after_failures) f.blacklisted = true;
      return;
    }
  }
  FailedGoal f{goal, 1, config_.blacklist_after_failures <= 1};
  impl_->failed.push_back(f);
}

PlanResult Planner::plan(const mapping::OccupancyMap& map, const RobotPose& current) {
  const auto t_all = Clock::now();
  if (!current.isFinite()) throw InvalidArgument("Planner::plan: current pose is not finite");
  mapping::VoxelKey ck;
  if (!map.coordToKeyChecked(current.position(), &ck)) {
    std::ostringstream os;
    os << "Planner::plan: current pose (" << current.x << ", " << current.y << ", " << current.z
       << ") is outside the map's key range";
    throw OutOfRange(os.str());
  }
  Impl& I = *impl_;
  PlanResult R;
  const double res = map.resolution();
  const bool first = steps_ == 0 || res != I.resolution;
  if (first) {
    I.resolution = res;
    I.free_volume = FreeVolume(res);
    // The frontier search box: the exploration box, for a ground robot no higher than it can
    // look. Set here because a ground robot's floor height is its current z.
    FrontierConfig fc = config_.frontiers;
    if (!fc.bounded() && !config_.box.isEmpty()) fc.box = config_.box;
    if (config_.robot.kind == RobotKind::kGround && config_.limit_frontiers_to_sensing) {
      const double inf = std::numeric_limits<double>::infinity();
      if (!fc.bounded())
        fc.box =
            Eigen::AlignedBox3d(Eigen::Vector3d::Constant(-inf), Eigen::Vector3d::Constant(inf));
      fc.box.max().z() =
          std::min(fc.box.max().z(), sensingCeilingM(config_.robot, config_.sensor, current.z,
                                                     std::min(config_.sensor.beam.z_max_m,
                                                              config_.view_poses.max_distance_m)));
      fc.box.min().z() = std::max(fc.box.min().z(), current.z - config_.frontier_floor_margin_m);
      fc.box.min().z() = std::min(fc.box.min().z(), fc.box.max().z());
    }
    I.frontiers = FrontierTracker(fc);
    for (const Impl::Traversed& p : I.traversed) I.addBody(config_.robot, p.pose, p.extra_margin_m);
  }
  ++steps_;
  if (first) {
    // A start inside an occupied cell is bad input. (Unknown cells are fine: the robot stands
    // there, so its volume is free by definition.) Checked before the body joins the free volume,
    // which overrides every cell it covers.
    const CollisionChecker bare(map, config_.robot, config_.collision, nullptr);
    const CollisionReport rep = bare.check(current);
    if (rep.status == CollisionStatus::kOccupied) {
      const Eigen::Vector3d c = map.keyToCenter(rep.cell);
      std::ostringstream os;
      os << "Planner::plan: the robot at (" << current.x << ", " << current.y << ", " << current.z
         << ") overlaps the occupied cell at (" << c.transpose() << ")";
      throw InvalidArgument(os.str());
    }
  }
  // The robot stands where it is: its body is free (or no plan starts in a fresh map).
  I.free_volume.addBody(config_.robot, current);

  // ---- what changed since the last step ----
  auto t0 = Clock::now();
  std::vector<Eigen::AlignedBox3d> obstacle_regions, free_regions, changed_regions;
  {
    std::set<uint64_t> obstacle_blocks, free_blocks;
    const bool covered = !first && I.have_cursor && map.changeLogCovers(I.log_cursor);
    if (covered) {
      map.forEachStateChangeSince(I.log_cursor, [&](const mapping::VoxelKey& k) {
        const uint64_t b = mapping::packBlockKey(mapping::blockOf(k));
        if (map.state(k) == mapping::CellState::kFree)
          free_blocks.insert(b);
        else
          obstacle_blocks.insert(b);
      });
    } else {
      // No log: every block written since the last look (all of them at the first step).
      map.forEachBlockChangedSince(first ? 0 : I.last_version, [&](mapping::BlockView b) {
        free_blocks.insert(mapping::packBlockKey(b.key()));
        if (!first) obstacle_blocks.insert(mapping::packBlockKey(b.key()));
      });
    }
    auto unpackBlock = [](uint64_t p) {
      constexpr int64_t off = mapping::kKeyLimit >> mapping::kBlockBits;
      return mapping::BlockKey{
          static_cast<int32_t>(static_cast<int64_t>(p & 0x3FFFF) - off),
          static_cast<int32_t>(static_cast<int64_t>((p >> 18) & 0x3FFFF) - off),
          static_cast<int32_t>(static_cast<int64_t>((p >> 36) & 0x3FFFF) - off)};
    };
    for (uint64_t b : obstacle_blocks) obstacle_regions.push_back(blockBox(unpackBlock(b), res));
    // Growth focus: newly free space where the robot's base can be (a ground robot's body band,
    // an aerial robot's altitude band); free blocks elsewhere would only waste samples.
    const RobotModel& rm = config_.robot;
    const double band_lo =
        rm.kind == RobotKind::kGround ? current.z + rm.body.clearance_m : rm.min_altitude_m;
    const double band_hi =
        rm.kind == RobotKind::kGround ? current.z + rm.body.height_m : rm.max_altitude_m;
    for (uint64_t b : free_blocks) {
      const Eigen::AlignedBox3d box = blockBox(unpackBlock(b), res);
      changed_regions.push_back(box);
      if (box.max().z() >= band_lo && box.min().z() <= band_hi) free_regions.push_back(box);
    }
    changed_regions.insert(changed_regions.end(), obstacle_regions.begin(), obstacle_regions.end());
  }
  I.last_version = map.version();

  // ---- frontiers and clusters ----
  const FrontierUpdate fu = I.frontiers.update(map);
  I.log_cursor = I.frontiers.consumedCursor();
  I.have_cursor = map.changeLogging();
  R.frontiers_rebuilt = fu.rebuilt;
  R.frontier_cells = I.frontiers.numFrontierCells();
  R.times.frontiers_s = since(t0);

  // ---- collision checking on this map ----
  const CollisionChecker checker(map, config_.robot, config_.collision, &I.free_volume);

  // ---- view poses ----
  t0 = Clock::now();
  if (!I.view_poses) {
    ViewPoseConfig vc = config_.view_poses;
    vc.seed = config_.seed * 1000003ull + 17;
    I.view_poses = std::make_unique<ViewPoseTable>(config_.robot, config_.sensor, vc);
  }
  I.view_poses->setGroundHeight(current.z);
  const ViewPoseStats vs = I.view_poses->refresh(map, checker, I.frontiers, changed_regions);
  R.view_poses = I.view_poses->numPoses();
  R.clusters_without_view_pose = vs.clusters_without_pose;
  R.view_pose_stats = vs;
  R.times.view_poses_s = since(t0);

  // ---- roadmap: kept across steps, re-validated where obstacles appeared, grown into new space
  t0 = Clock::now();
  if (!I.roadmap) {
    RoadmapConfig rc = config_.roadmap;
    rc.seed = config_.seed * 7919ull + 3;
    Eigen::AlignedBox3d bounds = config_.box;
    if (bounds.isEmpty()) {
      mapping::VoxelKey lo, hi;
      if (map.knownBounds(&lo, &hi)) {
        bounds =
            Eigen::AlignedBox3d(mapping::keyToMinCorner(lo, res),
                                mapping::keyToMinCorner(hi, res) + Eigen::Vector3d::Constant(res));
      } else {
        bounds = Eigen::AlignedBox3d(current.position(), current.position());
      }
      bounds.min() -= Eigen::Vector3d::Constant(1.0);
      bounds.max() += Eigen::Vector3d::Constant(1.0);
    }
    if (config_.robot.kind == RobotKind::kAerial) {
      bounds.min().z() = std::max(bounds.min().z(), config_.robot.min_altitude_m);
      bounds.max().z() = std::min(bounds.max().z(), config_.robot.max_altitude_m);
    }
    rc.bounds = bounds;
    rc.ground_z_m = current.z;
    I.roadmap = std::make_unique<Roadmap>(config_.robot, rc);
    I.roadmap->growStep(checker, &free_regions);
  } else {
    if (!obstacle_regions.empty()) {
      R.roadmap_invalidated = I.roadmap->invalidate(checker, obstacle_regions);
    }
    I.roadmap->growStep(checker, free_regions.empty() ? nullptr : &free_regions);
  }
  R.roadmap_vertices = I.roadmap->numVertices();
  R.roadmap_edges = I.roadmap->numEdges();
  R.times.roadmap_s = since(t0);

  // ---- candidates: one per view pose (plus rows for clusters without one) ----
  auto blacklistedNear = [&](const Eigen::Vector3d& p) {
    for (const FailedGoal& f : I.failed)
      if (f.blacklisted && (f.position - p).norm() <= config_.blacklist_radius_m) return true;
    return false;
  };
  std::vector<RobotPose> goals;
  std::vector<size_t> goal_candidate;
  for (const FrontierCluster& c : I.frontiers.clusters()) {
    ++R.clusters;
    Candidate base;
    base.cluster_id = c.id;
    base.cluster_cells = c.cells.size();
    base.cluster_centroid = c.centroid;
    if (c.small) {
      ++R.small_clusters;
      base.status = CandidateStatus::kSmallCluster;
      base.goal = RobotPose(c.centroid.x(), c.centroid.y(), c.centroid.z(), 0.0);
      base.reason = "cluster of " + std::to_string(c.cells.size()) + " cells is below " +
                    std::to_string(config_.frontiers.min_cluster_cells);
      R.candidates.push_back(base);
      continue;
    }
    if (blacklistedNear(c.centroid)) {
      ++R.blacklisted;
      base.status = CandidateStatus::kBlacklisted;
      base.goal = RobotPose(c.centroid.x(), c.centroid.y(), c.centroid.z(), 0.0);
      base.reason = "goal failed " + std::to_string(config_.blacklist_after_failures) + " times";
      R.candidates.push_back(base);
      continue;
    }
    const std::vector<ViewPose>& vps = I.view_poses->poses(c.id);
    if (vps.empty()) {
      base.status = CandidateStatus::kNoViewPose;
      base.goal = RobotPose(c.centroid.x(), c.centroid.y(), c.centroid.z(), 0.0);
      base.reason = "no collision-free pose sees the cluster";
      R.candidates.push_back(base);
      continue;
    }
    for (const ViewPose& vp : vps) {
      Candidate cand = base;
      cand.goal = vp.base;
      goal_candidate.push_back(R.candidates.size());
      goals.push_back(vp.base);
      R.candidates.push_back(cand);
    }
  }
  for (size_t i = 0; i < R.candidates.size(); ++i) R.candidates[i].id = i;

  t0 = Clock::now();
  const std::vector<TravelResult> travel = I.roadmap->travelTimes(checker, current, goals);
  R.times.travel_s = since(t0);
  std::vector<size_t> reachable;
  std::map<uint64_t, int> reached_per_cluster;
  for (size_t g = 0; g < goals.size(); ++g) {
    reached_per_cluster[R.candidates[goal_candidate[g]].cluster_id] +=
        travel[g].status == ReachStatus::kReached ? 1 : 0;
  }
  // A cluster none of whose view poses can be reached counts as a failed goal; after
  // blacklist_after_failures steps in a row it is blacklisted (never retried forever).
  for (const auto& [id, n] : reached_per_cluster) {
    const FrontierCluster* c = I.frontiers.cluster(id);
    if (n == 0 && c != nullptr) reportFailure(c->centroid);
  }
  for (size_t g = 0; g < goals.size(); ++g) {
    Candidate& c = R.candidates[goal_candidate[g]];
    const TravelResult& tr = travel[g];
    if (tr.status != ReachStatus::kReached) {
      c.status = CandidateStatus::kUnreachable;
      c.reason = std::string(toString(tr.status)) + (tr.reason.empty() ? "" : ": " + tr.reason);
      continue;
    }
    c.path = tr.waypoints;
    c.duration_s = tr.duration_s;
    c.length_m = tr.length_m;
    reachable.push_back(goal_candidate[g]);
  }
  // Nearest first; beyond max_candidates reported, not ranked.
  std::stable_sort(reachable.begin(), reachable.end(), [&](size_t a, size_t b) {
    return R.candidates[a].duration_s < R.candidates[b].duration_s;
  });
  if (reachable.size() > config_.max_candidates) {
    for (size_t i = config_.max_candidates; i < reachable.size(); ++i) {
      R.candidates[reachable[i]].status = CandidateStatus::kNotRanked;
      R.candidates[reachable[i]].reason = "beyond max_candidates nearest";
    }
    reachable.resize(config_.max_candidates);
  }

  // ---- ranking (eq. 3): information of the action by Alg. 1 over its sensing poses / D ----
  const bool with_info = config_.policy != Policy::kFrontier;
  auto evaluate = [&](Candidate& c) {
    c.sensing =
        sensingPoses(config_.robot, c.path, config_.sensing_spacing_m, config_.sensing_turn_deg);
    const double D = std::max(c.duration_s, config_.min_duration_s);
    if (!with_info) {
      c.score = -D;  // nearest frontier: the smallest D wins
      return;
    }
    std::vector<SensorPose> S;
    S.reserve(c.sensing.size());
    for (const TimedPose& p : c.sensing) S.push_back(config_.robot.sensorPose(p.pose));
    const information::ActionResult a = I.evaluator.evaluate(map, S);
    c.information_nats = a.nats;
    c.beams_used = a.beams_used;
    c.beams_total = a.beams_total;
    c.score = a.nats / D;
  };
  t0 = Clock::now();
  {
    const int n = static_cast<int>(reachable.size());
    const int threads = config_.num_threads == 0 ? 0 : static_cast<int>(config_.num_threads);
    // One OpenMP pool for the process (its threads persist across calls): no threads spawned per
    // step. Each candidate writes only its own slot, so the result does not depend on the order.
    std::exception_ptr error;
#pragma omp parallel for schedule(dynamic, 1) \
    num_threads(threads > 0 ? threads : omp_get_max_threads())
    for (int i = 0; i < n; ++i) {
      try {
        evaluate(R.candidates[reachable[static_cast<size_t>(i)]]);
      } catch (...) {
#pragma omp critical
        error = std::current_exception();
      }
    }
    if (error) std::rethrow_exception(error);
  }
  R.times.ranking_s = since(t0);

  // ---- simplify the best ranked only, then choose ----
  auto order = [&](size_t a, size_t b) {
    const Candidate &x = R.candidates[a], &y = R.candidates[b];
    if (x.score != y.score) return x.score > y.score;
    return x.id < y.id;  // deterministic ties
  };
  std::sort(reachable.begin(), reachable.end(), order);
  t0 = Clock::now();
  for (size_t i = 0; i < std::min(config_.simplify_top, reachable.size()); ++i) {
    Candidate& c = R.candidates[reachable[i]];
    Waypoints s = I.roadmap->simplify(checker, c.path);
    const double d = pathDuration(config_.robot, s);
    if (d < c.duration_s - 1e-9) {
      c.path = std::move(s);
      c.duration_s = d;
      c.length_m = pathLength(c.path);
      c.simplified = true;
      evaluate(c);
    }
  }
  std::sort(reachable.begin(), reachable.end(), order);
  R.times.simplify_s = since(t0);

  // ---- status ----
  if (R.frontier_cells == 0) {
    R.status = PlanStatus::kNoFrontiers;
    R.reason = "no frontier cells left in the exploration box";
  } else if (goals.empty()) {
    R.status = PlanStatus::kNoViewPose;
    R.reason = std::to_string(R.clusters) + " clusters (" + std::to_string(R.small_clusters) +
               " small, " + std::to_string(R.blacklisted) +
               " blacklisted), none with a collision-free view pose";
  } else if (reachable.empty()) {
    R.status = PlanStatus::kNoReachableViewPose;
    R.reason = std::to_string(R.clusters) + " clusters, " + std::to_string(goals.size()) +
               " view poses, none reachable";
  } else {
    const Candidate& best = R.candidates[reachable.front()];
    if (with_info) {
      double best_info = 0.0;
      for (size_t i : reachable) best_info = std::max(best_info, R.candidates[i].information_nats);
      const bool mi = config_.policy == Policy::kMi;
      const double floor_nats = mi ? config_.min_information_mi_nats : config_.min_information_nats;
      if (best_info < floor_nats) {
        R.status = PlanStatus::kBelowThreshold;
        std::ostringstream os;
        os << "best information " << best_info << " nats is below "
           << (mi ? "min_information_mi_nats " : "min_information_nats ") << floor_nats;
        R.reason = os.str();
      }
    }
    if (R.reason.empty()) {
      R.status = PlanStatus::kPlanned;
      R.chosen = static_cast<int>(best.id);
      R.candidates[best.id].chosen = true;
      R.motion = timedPath(config_.robot, best.path);
      std::ostringstream os;
      os << "cluster " << best.cluster_id << ", " << best.duration_s << " s";
      if (with_info) os << ", " << best.information_nats << " nats";
      R.reason = os.str();
    }
  }
  R.times.total_s = since(t_all);
  (void)R.times.snapshot_s;
  return R;
}

}  // namespace csqmi::planning
