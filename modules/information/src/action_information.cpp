#include "csqmi/information/action_information.hpp"

#include <sstream>

#include <algorithm>
#include <cmath>
#include <string>

#include "beam_walk.hpp"
#include "block_cache.hpp"
#include "csqmi/core/error.hpp"
#include "csqmi/core/validate.hpp"
#include "csqmi/information/beam_caster.hpp"
#include "csqmi/mapping/occupancy.hpp"
#include "csqmi/mapping/ray_traversal.hpp"

namespace csqmi::information {

// ---- AnyHitMap ----

AnyHitMap::AnyHitMap() { table_.reset(512); }

void AnyHitMap::add(uint64_t key, double p) {
  // ~0 marks the table's empty slots: stored, it wrote into an empty slot (lost at the next
  // insertion there, or read back by a later action after clear()).
  if (key == mapping::detail::PackedKeyTable<double>::kEmptyKey) {
    throw InvalidArgument("AnyHitMap::add: key 2^64 - 1 is reserved (any other id works)");
  }
  const auto [value, inserted] = table_.insert(key, 0.0);
  if (inserted) used_.push_back(key);
  *value += p;
}

void AnyHitMap::clear() {
  if (4 * used_.size() >= table_.capacity()) {
    table_.reset(table_.capacity() / 2);  // same capacity: refilled without reallocating
  } else {
    for (uint64_t k : used_) table_.erase(k);
  }
  used_.clear();
}

// ---- GreedyBeamSelector ----

GreedyBeamSelector::GreedyBeamSelector(double gamma) { reset(gamma); }

void GreedyBeamSelector::reset(double gamma) {
  Validator v("GreedyBeamSelector");
  v.check(gamma >= 0.0 && gamma <= 1.0, "gamma", "must lie in [0, 1]");
  v.throwIfInvalid();
  gamma_ = gamma;
  any_hit_.clear();
}

bool GreedyBeamSelector::isIndependent(const uint64_t* keys, const double* p, size_t count) const {
  // Charrow et al. 2015, eq. (14) / Alg. 1 lines 8-11: dependent when min{p(e_i), AnyHit} > gamma.
  for (size_t i = 0; i < count; ++i) {
    if (p[i] > gamma_ && any_hit_.get(keys[i]) > gamma_) return false;
  }
  return true;
}

void GreedyBeamSelector::accept(const uint64_t* keys, const double* p, size_t count) {
  for (size_t i = 0; i < count; ++i) {  // Alg. 1, lines 14-15
    if (p[i] > 0.0) any_hit_.add(keys[i], p[i]);
  }
}

void cellHitProbabilities(const BeamSample* cells, size_t count, std::vector<double>* out) {
  out->resize(count);
  double pass = 1.0;
  for (size_t i = 0; i < count; ++i) {
    (*out)[i] = pass * cells[i].occupancy;  // p(e_{i+1}), eq. (7)
    pass *= 1.0 - cells[i].occupancy;
  }
}

// ---- configuration ----

void ActionConfig::validate() const {
  Validator v("ActionConfig");
  v.check(gamma >= 0.0 && gamma <= 1.0, "gamma", "must lie in [0, 1]");
  v.check(metric == BeamMetric::kCsqmi || metric == BeamMetric::kMi || metric == BeamMetric::kFsmi,
          "metric", "must be kCsqmi, kMi or kFsmi");
  v.check(csqmi.repeat == 1, "csqmi.repeat", "must be 1 (repetition is modelled by Alg. 1)");
  auto sub = [&](const char* field, auto&& f) {
    try {
      f();
    } catch (const InvalidArgument& e) {
      v.check(false, field, std::string("is invalid: ") + e.what());
    }
  };
  sub("csqmi", [&] { csqmi.validate(); });
  sub("mi", [&] { mi.validate(); });
  sub("fsmi", [&] { fsmi.validate(); });
  v.throwIfInvalid();
}

namespace {

double beamMetric(const ActionConfig& c, const BeamParams& params, const BeamSample* cells,
                  size_t n) {
  switch (c.metric) {
    case BeamMetric::kMi:
      return beamMi(cells, n, params, c.mi);
    case BeamMetric::kFsmi:
      return beamFsmi(cells, n, params, c.fsmi);
    case BeamMetric::kCsqmi:
    default:
      return beamCsqmi<double>(cells, n, params, c.csqmi).nats;
  }
}

/// Alg. 1 for one beam against the running selector; updates `result`.
void visitBeam(const ActionConfig& config, const BeamParams& params, GreedyBeamSelector& selector,
               const uint64_t* keys, const BeamSample* cells, size_t n, std::vector<double>& hitp,
               uint32_t pose, uint32_t beam, ActionResult* result) {
  ++result->beams_total;
  result->cells_traversed += n;
  cellHitProbabilities(cells, n, &hitp);  // Alg. 1, line 6
  const bool independent = selector.isIndependent(keys, hitp.data(), n);
  double info = 0.0;
  if (independent || config.compute_independent_sum) {
    info = beamMetric(config, params, cells, n);
    result->independent_sum_nats += info;
  }
  if (independent) {
    result->nats += info;  // Alg. 1, line 13
    ++result->beams_used;
    selector.accept(keys, hitp.data(), n);
    if (config.record_used_beams) result->used.push_back(UsedBeam{pose, beam, info});
  }
}

struct Scratch {
  CastBeam beam;
  std::vector<double> hitp;
};

}  // namespace

ActionResult greedyBeamInformation(const std::vector<KeyedBeam>& beams, const BeamParams& params,
                                   const ActionConfig& config) {
  params.validate();
  config.validate();
  GreedyBeamSelector selector(config.gamma);
  std::vector<double> hitp;
  ActionResult result;
  for (size_t b = 0; b < beams.size(); ++b) {
    const KeyedBeam& kb = beams[b];
    if (kb.keys.size() != kb.cells.size()) {
      throw InvalidArgument("greedyBeamInformation: beam " + std::to_string(b) + " has " +
                            std::to_string(kb.keys.size()) + " keys but " +
                            std::to_string(kb.cells.size()) + " cells");
    }
    validateBeam(kb.cells.data(), kb.cells.size());
    for (size_t i = 0; i < kb.keys.size(); ++i) {
      if (kb.keys[i] == mapping::detail::PackedKeyTable<double>::kEmptyKey) {
        throw InvalidArgument("greedyBeamInformation: beam " + std::to_string(b) + " key " +
                              std::to_string(i) + " is 2^64 - 1, which is reserved");
      }
    }
    visitBeam(config, params, selector, kb.keys.data(), kb.cells.data(), kb.cells.size(), hitp, 0,
              static_cast<uint32_t>(b), &result);
  }
  if (!config.compute_independent_sum) result.independent_sum_nats = 0.0;
  return result;
}

ActionEvaluator::ActionEvaluator(SensorModel sensor, ActionConfig config)
    : sensor_(std::move(sensor)), config_(std::move(config)) {
  sensor_.validate();
  config_.validate();
}

ActionResult ActionEvaluator::evaluatePose(const mapping::OccupancyMap& map,
                                           const SensorPose& T_W_S) const {
  return evaluate(map, std::vector<SensorPose>{T_W_S});
}

namespace {
/// Everything one thread needs to evaluate poses; reached through one TLS lookup per call
/// (threadScratch() is not inlined, so the hot loop never touches thread_local storage).
struct EvalScratch {
  Scratch beams;
  GreedyBeamSelector selector;
  detail::BlockCache blocks;
};
[[gnu::noinline]] EvalScratch& threadScratch() {
  thread_local EvalScratch scratch;
  return scratch;
}
}  // namespace

ActionResult ActionEvaluator::evaluate(const mapping::OccupancyMap& map,
                                       const std::vector<SensorPose>& T_W_S) const {
  EvalScratch& tls = threadScratch();
  Scratch& scratch = tls.beams;
  GreedyBeamSelector& selector = tls.selector;
  detail::BlockCache& acc = tls.blocks;
  acc.reset(map);
  selector.reset(config_.gamma);  // keeps the table's capacity
  ActionResult result;
  if (config_.record_used_beams) result.used.reserve(sensor_.numBeams());
  const BeamParams& params = sensor_.beam;
  // Cells after which the ray is (numerically) certain to have stopped are not cast: with the
  // early stop the beam model treats them as known free anyway.
  const double stop_pass =
      config_.metric == BeamMetric::kCsqmi ? config_.csqmi.early_stop_epsilon : 0.0;
  const double gamma = config_.gamma;
  const bool full = config_.compute_independent_sum;
  const double res = map.resolution();
  // Scratch for a whole beam, sized once (a ray of length L crosses at most 3 L / res + 3 cells);
  // the loop writes by index (no push_back capacity checks), with a grow check kept for safety.
  {
    // A beam never leaves the key range (2^21 cells per axis), so a huge z_max (1e300: the cast
    // to size_t was undefined behaviour) needs no more than that.
    constexpr double kMaxCells = 3.0 * 2.0 * mapping::kKeyLimit;
    const size_t cap = static_cast<size_t>(std::min(3.0 * params.z_max_m / res, kMaxCells)) + 16;
    if (scratch.beam.cells.size() < cap) {
      scratch.beam.cells.resize(cap);
      scratch.beam.keys.resize(cap);
      scratch.hitp.resize(cap);
    }
  }
  for (size_t t = 0; t < T_W_S.size(); ++t) {
    const Pose& pose = T_W_S[t].T_W_S();  // finite and a proper rotation (SensorPose checks)
    const Eigen::Vector3d origin = pose.translation();
    mapping::VoxelKey origin_key;
    if (!map.coordToKeyChecked(origin, &origin_key)) {
      std::ostringstream os;
      os << "ActionEvaluator: sensor pose " << t << " at (" << origin.transpose()
         << ") is outside the map's key range";
      throw OutOfRange(os.str());
    }
    const Eigen::Matrix3d R = pose.linear();
    for (size_t b = 0; b < sensor_.S_directions.size(); ++b) {
      const Eigen::Vector3d dir = R * sensor_.S_directions[b];
      // Alg. 1, lines 5-11 fused: raycast, first-hit probabilities and the independence test of
      // eq. (14) cell by cell. A beam found dependent is not cast further (its information is
      // not needed) unless the independence sum is requested: same result, less traversal.
      CastBeam& cb = scratch.beam;
      std::vector<double>& hitp = scratch.hitp;
      const AnyHitMap& any_hit = selector.anyHit();
      bool independent = true;
      double pass = 1.0;
      size_t n = 0;  // cells taken into cb / hitp
      BeamSample* cells = cb.cells.data();
      uint64_t* keys = cb.keys.data();
      double* hp = hitp.data();
      size_t cap = cb.cells.size();
      detail::walkBeamCells(acc, res, origin, dir, params.z_max_m, config_.skip_sensor_cell,
                            [&](const mapping::VoxelKey& k, double range_m, double o) {
                              if (n == cap) {  // rare: the scratch is sized for a whole beam
                                cap *= 2;
                                cb.cells.resize(cap);
                                cb.keys.resize(cap);
                                hitp.resize(cap);
                                cells = cb.cells.data();
                                keys = cb.keys.data();
                                hp = hitp.data();
                              }
                              const uint64_t key = mapping::packKey(k);
                              const double p_hit = pass * o;  // p(e_i), eq. (7)
                              cells[n] = BeamSample{range_m, o};
                              keys[n] = key;
                              hp[n] = p_hit;
                              ++n;
                              if (independent && p_hit > gamma && any_hit.get(key) > gamma) {
                                independent = false;
                                if (!full) return false;
                              }
                              pass *= 1.0 - o;
                              return !(pass < stop_pass || !(pass > 0.0));
                            });
      ++result.beams_total;
      result.cells_traversed += n;
      double info = 0.0;
      if (independent || full) {
        info = beamMetric(config_, params, cb.cells.data(), n);
        result.independent_sum_nats += info;
      }
      if (independent) {
        result.nats += info;  // Alg. 1, line 13
        ++result.beams_used;
        selector.accept(cb.keys.data(), hitp.data(), n);  // lines 14-15
        if (config_.record_used_beams) {
          result.used.push_back(UsedBeam{static_cast<uint32_t>(t), static_cast<uint32_t>(b), info});
        }
      }
    }
  }
  if (!config_.compute_independent_sum) result.independent_sum_nats = 0.0;
  return result;
}

}  // namespace csqmi::information
