#pragma once
/// @file Information of many beams over many poses: Charrow et al. 2015, Sect. IV-C, eq. (13)-(14)
/// and Alg. 1, plus the "assume independent" sum the paper compares against.
///
/// Alg. 1 visits the beams in order (pose by pose, beam by beam). A beam is independent of the
/// accepted set Z when, for every cell i it crosses, min{p(e_i), AnyHit[c_i]} <= gamma (eq. 14,
/// AnyHit[c] = sum over accepted beams of their probability of hitting c); then its information
/// is added and its hit probabilities are added to AnyHit.
///
/// Thread safety: every const member function may be called from many threads at once against
/// the same const map. Scratch (cast cells, the AnyHit table) is thread_local; no shared mutable
/// state; nothing is allocated per cell once a thread's scratch has grown.
#include <cstdint>
#include <vector>

#include "csqmi/core/pose.hpp"
#include "csqmi/core/robot_model.hpp"
#include "csqmi/information/beam_csqmi.hpp"
#include "csqmi/information/beam_mi.hpp"
#include "csqmi/information/sensor_model.hpp"
#include "csqmi/mapping/occupancy_map.hpp"
#include "csqmi/mapping/packed_key_table.hpp"

namespace csqmi::information {

/// Alg. 1's AnyHit map: cell (packed key) -> probability that an accepted beam hits it.
/// The shared open-addressing table (mapping/packed_key_table.hpp); clear() costs O(cells
/// touched), not O(capacity).
class AnyHitMap {
 public:
  AnyHitMap();
  /// AnyHit[key] (0 when absent). Inline: probed for every cell of every accepted beam (was ~11%
  /// of a pose as a library call).
  [[nodiscard]] double get(uint64_t key) const {
    const double* v = table_.find(key);
    return v != nullptr ? *v : 0.0;
  }
  /// AnyHit[key] += p. Throws InvalidArgument for key 2^64 - 1 (the table's empty marker; packed
  /// keys never use it).
  void add(uint64_t key, double p);
  void clear();
  [[nodiscard]] size_t size() const { return used_.size(); }

 private:
  mapping::detail::PackedKeyTable<double> table_;
  std::vector<uint64_t> used_;  // keys in insertion order
};

/// Greedy construction of the nearly independent subset Z (Alg. 1, lines 7-15).
class GreedyBeamSelector {
 public:
  /// gamma: cutoff of eq. (14), in [0, 1]. Throws InvalidArgument otherwise.
  explicit GreedyBeamSelector(double gamma = 0.1);
  /// Independence test of eq. (14) for a beam with cells `keys[i]` and per-cell hit
  /// probabilities `hit_probability[i]` = p(e_{i+1}). Does not modify the selector.
  [[nodiscard]] bool isIndependent(const uint64_t* keys, const double* hit_probability,
                                   size_t count) const;
  /// Adds an accepted beam's hit probabilities to AnyHit (Alg. 1, lines 14-15).
  void accept(const uint64_t* keys, const double* hit_probability, size_t count);
  void clear() { any_hit_.clear(); }
  /// Empties AnyHit and sets a new gamma (throws InvalidArgument outside [0, 1]).
  void reset(double gamma);
  [[nodiscard]] double gamma() const { return gamma_; }
  [[nodiscard]] const AnyHitMap& anyHit() const { return any_hit_; }

 private:
  double gamma_;
  AnyHitMap any_hit_;
};

/// Per-cell first-hit probabilities p(e_{i+1}) = o_i prod_{j<i} (1 - o_j) of a beam
/// (beam_model.hpp indexing), written to `out` (resized).
void cellHitProbabilities(const BeamSample* cells, size_t count, std::vector<double>* out);

/// A beam given explicitly: cell identities (any 64-bit id but 2^64 - 1, the AnyHit table's empty
/// marker; equal ids = the same map cell) and
/// the beam-model cells. For tests and for callers with their own ray casting.
struct KeyedBeam {
  std::vector<uint64_t> keys;
  std::vector<BeamSample> cells;
};

/// The per-beam information measure summed by Alg. 1.
enum class BeamMetric { kCsqmi, kMi, kFsmi };

/// Configuration of multi-beam evaluation.
struct ActionConfig {
  double gamma = 0.1;  ///< Independence cutoff of eq. (14) (Sect. VI-C: 0.1).
  BeamMetric metric = BeamMetric::kCsqmi;
  CsqmiOptions csqmi;  ///< Used when metric is kCsqmi (repeat must be 1).
  MiOptions mi;        ///< Used when metric is kMi.
  FsmiOptions fsmi;    ///< Used when metric is kFsmi.
  /// Also compute the "assume independent" sum over every beam (costs every beam's metric).
  bool compute_independent_sum = false;
  /// Keep the list of accepted beams in the result.
  bool record_used_beams = true;
  /// Leave the sensor's own cell out of every beam: the sensor occupies it, so it cannot be the
  /// first hit, and every beam of a pose would share it. (With OctoMap's clamp_min = 0.1192 the
  /// next free cell still has p(e) = 0.88 * 0.1192 = 0.105 > gamma = 0.1, so eq. (14) keeps few
  /// beams per pose on such maps either way; see docs/information.md.)
  bool skip_sensor_cell = true;
  /// Throws InvalidArgument naming every bad field.
  void validate() const;
};

/// One accepted beam.
struct UsedBeam {
  uint32_t pose = 0;  ///< Index into the action's poses.
  uint32_t beam = 0;  ///< Index into SensorModel::S_directions (or into the given beams).
  double nats = 0.0;  ///< Its information.
};

/// Result of evaluating a pose, an action, or a set of given beams.
struct ActionResult {
  double nats = 0.0;                  ///< Alg. 1: sum over the accepted subset (eq. 13).
  double independent_sum_nats = 0.0;  ///< Sum over all beams (only if requested, else 0).
  size_t beams_total = 0;
  size_t beams_used = 0;
  size_t cells_traversed = 0;
  std::vector<UsedBeam> used;  ///< Accepted beams in visiting order (if recorded).
};

/// Alg. 1 over explicitly given beams, in the given order (all reported as pose 0).
[[nodiscard]] ActionResult greedyBeamInformation(const std::vector<KeyedBeam>& beams,
                                                 const BeamParams& params,
                                                 const ActionConfig& config = {});

/// Evaluates sensor poses against a map: casts every beam, then Alg. 1.
class ActionEvaluator {
 public:
  /// Validates both (throws InvalidArgument).
  ActionEvaluator(SensorModel sensor, ActionConfig config = {});

  /// Information of one sensor pose (x-forward sensor frame, csqmi/core/robot_model.hpp). A PCD
  /// cloud's optical pose must be converted with toSensor() first: the types make the mix-up a
  /// compile error. Throws OutOfRange when the sensor is outside the map's key range.
  [[nodiscard]] ActionResult evaluatePose(const mapping::OccupancyMap& map,
                                          const SensorPose& T_W_S) const;
  /// Information of an action: its poses in order, one AnyHit map across all of them.
  [[nodiscard]] ActionResult evaluate(const mapping::OccupancyMap& map,
                                      const std::vector<SensorPose>& T_W_S) const;

  [[nodiscard]] const SensorModel& sensor() const { return sensor_; }
  [[nodiscard]] const ActionConfig& config() const { return config_; }

 private:
  SensorModel sensor_;
  ActionConfig config_;
};

}  // namespace csqmi::information
