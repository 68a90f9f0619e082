#include "plan_config.hpp"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "csqmi/core/error.hpp"

namespace csqmi::app {

namespace {
constexpr double kPi = 3.14159265358979323846;
using nlohmann::json;

// Reads the members of one JSON object, remembering which keys were used so that unknown ones
// (typos) are reported rather than ignored.
class Obj {
 public:
  Obj(const json& j, std::string path, const std::string& source)
      : j_(j), path_(std::move(path)), source_(source) {
    if (!j_.is_object()) fail(path_.empty() ? "(top level)" : path_, "expected an object");
  }
  ~Obj() noexcept(false) {
    if (std::uncaught_exceptions() > 0) return;
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (!used_.count(it.key())) fail(key(it.key()), "unknown key");
    }
  }
  void num(const char* k, double* v) {
    if (const json* x = get(k)) {
      if (!x->is_number()) fail(key(k), "expected a number");
      *v = x->get<double>();
      if (!std::isfinite(*v)) fail(key(k), "must be finite");
    }
  }
  void deg(const char* k, double* rad) {
    double d = *rad * 180.0 / kPi;
    num(k, &d);
    *rad = d * kPi / 180.0;
  }
  template <class T>
  void count(const char* k, T* v) {
    if (const json* x = get(k)) {
      if (!x->is_number_integer() || (!x->is_number_unsigned() && x->get<long long>() < 0)) {
        fail(key(k), "expected a non-negative integer");
      }
      // Range-checked before narrowing: 4294967299 must not become 3 in an int field, nor
      // 4294967296 threads 0 (= all cores). Regression: tests/fuzz/corpus/plan_config/regressions.
      const uint64_t u = x->get<uint64_t>();
      const auto most = static_cast<uint64_t>(std::numeric_limits<T>::max());
      if (u > most) fail(key(k), "must be at most " + std::to_string(most));
      *v = static_cast<T>(u);
    }
  }
  void boolean(const char* k, bool* v) {
    if (const json* x = get(k)) {
      if (!x->is_boolean()) fail(key(k), "expected true or false");
      *v = x->get<bool>();
    }
  }
  void str(const char* k, std::string* v) {
    if (const json* x = get(k)) {
      if (!x->is_string()) fail(key(k), "expected a string");
      *v = x->get<std::string>();
    }
  }
  void vec3(const char* k, Eigen::Vector3d* v) {
    if (const json* x = get(k)) {
      if (!x->is_array() || x->size() != 3) fail(key(k), "expected [x, y, z]");
      for (int i = 0; i < 3; ++i) {
        if (!(*x)[i].is_number()) fail(key(k), "expected [x, y, z] numbers");
        (*v)[i] = (*x)[i].get<double>();
      }
    }
  }
  const json* get(const char* k) {
    used_.insert(k);
    auto it = j_.find(k);
    return it == j_.end() ? nullptr : &*it;
  }
  [[nodiscard]] std::string key(const std::string& k) const {
    return path_.empty() ? k : path_ + "." + k;
  }
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InvalidArgument(source_ + ": " + where + ": " + what);
  }
  [[nodiscard]] const std::string& source() const { return source_; }

 private:
  const json& j_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> used_;
};

template <class F>
void sub(Obj& o, const char* k, F&& f) {
  if (const json* x = o.get(k)) {
    Obj s(*x, o.key(k), o.source());
    f(s);
  }
}
}  // namespace

void applyPlannerJson(const json& j, const std::string& source, planning::PlannerConfig* c) {
  Obj top(j, "", source);
  sub(top, "robot", [&](Obj& r) {
    std::string kind = planning::toString(c->robot.kind);
    r.str("kind", &kind);
    if (kind != planning::toString(c->robot.kind)) {
      // A new kind starts from that kind's defaults; the other fields then refine them.
      try {
        c->robot = planning::robotKindFromString(kind) == planning::RobotKind::kGround
                       ? planning::RobotModel::ground()
                       : planning::RobotModel::aerial();
      } catch (const InvalidArgument& e) {
        r.fail(r.key("kind"), e.what());
      }
    }
    sub(r, "body", [&](Obj& b) {
      std::string shape = planning::toString(c->robot.body.shape);
      b.str("shape", &shape);
      try {
        c->robot.body.shape = planning::bodyShapeFromString(shape);
      } catch (const InvalidArgument& e) {
        b.fail(b.key("shape"), e.what());
      }
      b.num("length_m", &c->robot.body.length_m);
      b.num("width_m", &c->robot.body.width_m);
      b.num("radius_m", &c->robot.body.radius_m);
      b.num("height_m", &c->robot.body.height_m);
      b.num("clearance_m", &c->robot.body.clearance_m);
      b.num("margin_m", &c->robot.body.margin_m);
    });
    sub(r, "mount", [&](Obj& m) {
      m.vec3("position_m", &c->robot.mount.R_t_S);
      m.deg("pitch_deg", &c->robot.mount.pitch_rad);
      m.deg("yaw_deg", &c->robot.mount.yaw_offset_rad);
    });
    sub(r, "limits", [&](Obj& l) {
      l.num("speed_mps", &c->robot.limits.speed_mps);
      l.deg("yaw_rate_degps", &c->robot.limits.yaw_rate_radps);
      l.num("climb_rate_mps", &c->robot.limits.climb_rate_mps);
    });
    r.num("min_altitude_m", &c->robot.min_altitude_m);
    r.num("max_altitude_m", &c->robot.max_altitude_m);
  });
  sub(top, "sensor", [&](Obj& s) {
    std::string preset;
    s.str("preset", &preset);
    if (!preset.empty()) {
      try {
        c->sensor = information::SensorModel::preset(preset);
      } catch (const InvalidArgument& e) {
        s.fail(s.key("preset"), e.what());
      }
    }
    s.num("sigma_m", &c->sensor.beam.sigma_m);
    s.num("z_min_m", &c->sensor.beam.z_min_m);
    s.num("z_max_m", &c->sensor.beam.z_max_m);
  });
  std::string policy = planning::toString(c->policy);
  top.str("policy", &policy);
  try {
    c->policy = planning::policyFromString(policy);
  } catch (const InvalidArgument& e) {
    top.fail("policy", e.what());
  }
  top.num("gamma", &c->gamma);
  sub(top, "box", [&](Obj& b) {
    Eigen::Vector3d lo = c->box.isEmpty() ? Eigen::Vector3d::Zero() : c->box.min();
    Eigen::Vector3d hi = c->box.isEmpty() ? Eigen::Vector3d::Zero() : c->box.max();
    b.vec3("min", &lo);
    b.vec3("max", &hi);
    if (!(lo.array() <= hi.array()).all()) b.fail(b.key("max"), "must not be below min");
    c->box = Eigen::AlignedBox3d(lo, hi);
  });
  sub(top, "actions", [&](Obj& a) {
    a.num("sensing_spacing_m", &c->sensing_spacing_m);
    a.num("sensing_turn_deg", &c->sensing_turn_deg);
    a.num("min_information_nats", &c->min_information_nats);
    a.num("min_information_mi_nats", &c->min_information_mi_nats);
    a.num("min_duration_s", &c->min_duration_s);
    a.count("max_candidates", &c->max_candidates);
    a.count("simplify_top", &c->simplify_top);
    a.count("blacklist_after_failures", &c->blacklist_after_failures);
    a.num("blacklist_radius_m", &c->blacklist_radius_m);
  });
  sub(top, "collision",
      [&](Obj& o) { o.boolean("unknown_is_obstacle", &c->collision.unknown_is_obstacle); });
  sub(top, "frontiers", [&](Obj& f) {
    f.num("cluster_radius_m", &c->frontiers.cluster_radius_m);
    f.count("min_cluster_cells", &c->frontiers.min_cluster_cells);
    f.boolean("limit_to_sensing", &c->limit_frontiers_to_sensing);
    f.num("floor_margin_m", &c->frontier_floor_margin_m);
  });
  sub(top, "view_poses", [&](Obj& v) {
    v.num("min_distance_m", &c->view_poses.min_distance_m);
    v.num("max_distance_m", &c->view_poses.max_distance_m);
    v.count("samples_per_cluster", &c->view_poses.samples_per_cluster);
    v.count("poses_per_cluster", &c->view_poses.poses_per_cluster);
    v.num("min_visible_cells", &c->view_poses.min_visible_cells);
  });
  sub(top, "roadmap", [&](Obj& r) {
    r.count("initial_samples", &c->roadmap.initial_samples);
    r.count("samples_per_step", &c->roadmap.samples_per_step);
    r.count("k_neighbors", &c->roadmap.k_neighbors);
    r.num("max_edge_length_m", &c->roadmap.max_edge_length_m);
  });
  top.count("seed", &c->seed);
  top.count("threads", &c->num_threads);
  try {
    c->validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(source + ": " + e.what());
  }
}

void applyPlannerConfigFile(const std::string& path, planning::PlannerConfig* config) {
  std::ifstream in(path);
  if (!in) throw IoError(path + ": cannot open the configuration file");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::exception& e) {
    // Not only parse_error: a number beyond double's range ("2e308") is json::out_of_range,
    // thrown while parsing (found by tests/fuzz/fuzz_plan_config; it escaped as an internal error).
    throw ParseError(path, 0, std::string("not valid JSON: ") + e.what());
  }
  applyPlannerJson(j, path, config);
}

json plannerConfigJson(const planning::PlannerConfig& c) {
  const auto& r = c.robot;
  json j;
  j["robot"] = {{"kind", planning::toString(r.kind)},
                {"body",
                 {{"shape", planning::toString(r.body.shape)},
                  {"length_m", r.body.length_m},
                  {"width_m", r.body.width_m},
                  {"radius_m", r.body.radius_m},
                  {"height_m", r.body.height_m},
                  {"clearance_m", r.body.clearance_m},
                  {"margin_m", r.body.margin_m}}},
                {"mount",
                 {{"position_m", {r.mount.R_t_S.x(), r.mount.R_t_S.y(), r.mount.R_t_S.z()}},
                  {"pitch_deg", r.mount.pitch_rad * 180.0 / kPi},
                  {"yaw_deg", r.mount.yaw_offset_rad * 180.0 / kPi}}},
                {"limits",
                 {{"speed_mps", r.limits.speed_mps},
                  {"yaw_rate_degps", r.limits.yaw_rate_radps * 180.0 / kPi},
                  {"climb_rate_mps", r.limits.climb_rate_mps}}},
                {"min_altitude_m", r.min_altitude_m},
                {"max_altitude_m", r.max_altitude_m}};
  j["sensor"] = {{"name", c.sensor.name},
                 {"beams", c.sensor.numBeams()},
                 {"sigma_m", c.sensor.beam.sigma_m},
                 {"z_min_m", c.sensor.beam.z_min_m},
                 {"z_max_m", c.sensor.beam.z_max_m}};
  j["policy"] = planning::toString(c.policy);
  j["gamma"] = c.gamma;
  if (!c.box.isEmpty()) {
    j["box"] = {{"min", {c.box.min().x(), c.box.min().y(), c.box.min().z()}},
                {"max", {c.box.max().x(), c.box.max().y(), c.box.max().z()}}};
  }
  j["actions"] = {{"sensing_spacing_m", c.sensing_spacing_m},
                  {"sensing_turn_deg", c.sensing_turn_deg},
                  {"min_information_nats", c.min_information_nats},
                  {"min_information_mi_nats", c.min_information_mi_nats},
                  {"min_duration_s", c.min_duration_s},
                  {"max_candidates", c.max_candidates},
                  {"simplify_top", c.simplify_top},
                  {"blacklist_after_failures", c.blacklist_after_failures},
                  {"blacklist_radius_m", c.blacklist_radius_m}};
  j["collision"] = {{"unknown_is_obstacle", c.collision.unknown_is_obstacle}};
  j["frontiers"] = {{"cluster_radius_m", c.frontiers.cluster_radius_m},
                    {"min_cluster_cells", c.frontiers.min_cluster_cells},
                    {"limit_to_sensing", c.limit_frontiers_to_sensing},
                    {"floor_margin_m", c.frontier_floor_margin_m}};
  j["view_poses"] = {{"min_distance_m", c.view_poses.min_distance_m},
                     {"max_distance_m", c.view_poses.max_distance_m},
                     {"samples_per_cluster", c.view_poses.samples_per_cluster},
                     {"poses_per_cluster", c.view_poses.poses_per_cluster},
                     {"min_visible_cells", c.view_poses.min_visible_cells}};
  j["roadmap"] = {{"initial_samples", c.roadmap.initial_samples},
                  {"samples_per_step", c.roadmap.samples_per_step},
                  {"k_neighbors", c.roadmap.k_neighbors},
                  {"max_edge_length_m", c.roadmap.max_edge_length_m}};
  j["seed"] = c.seed;
  j["threads"] = c.num_threads;
  return j;
}

}  // namespace csqmi::app
