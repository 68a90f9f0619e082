#pragma once
/// @file The beam measurement model of Charrow et al. 2015, eq. (6)-(7).
///
/// A beam is the ordered list of the C cells it crosses up to z_max. Cell i (0-based, nearest
/// first) has occupancy o_i (0.5 when unknown) and a range r_i: the range the sensor would
/// return if cell i were the first occupied cell, before the clamping of eq. (6). When a beam is
/// cast through an OccupancyMap, r_i is the midpoint of the beam's chord through the cell,
/// (t_enter + t_exit) / 2, with t_exit capped at z_max (see BeamCaster).
///
/// Event indexing (kept explicit everywhere, see eventOfCell / cellOfEvent):
///   e_0      no cell is occupied: the sensor returns z_max;
///   e_k      (k = 1..C) cell k-1 is the first occupied cell: the sensor returns mu_k =
///            clamp(r_{k-1}) with clamp(d) = 0 for d <= z_min, z_max for d >= z_max, d otherwise.
///   p(e_k) = o_{k-1} prod_{i<k-1} (1 - o_i),  p(e_0) = prod_i (1 - o_i).
#include <cstddef>
#include <vector>

#include "csqmi/information/sensor_model.hpp"

namespace csqmi::information {

/// One cell on a beam: the range returned if it is the first hit, and its occupancy.
template <class Real>
struct BasicBeamSample {
  Real range_m;    ///< r_i, metres along the beam (non-decreasing along the beam).
  Real occupancy;  ///< o_i in [0, 1].
};
using BeamSample = BasicBeamSample<double>;
using BeamSampleF = BasicBeamSample<float>;

/// Index of the event "cell i is the first occupied cell" (0-based cell i): i + 1.
[[nodiscard]] constexpr size_t eventOfCell(size_t cell) { return cell + 1; }
/// Cell of event k >= 1: k - 1. Event 0 (no hit) has no cell.
[[nodiscard]] constexpr size_t cellOfEvent(size_t event) { return event - 1; }
/// Index of the "no hit" event.
inline constexpr size_t kNoHitEvent = 0;

/// Eq. (6): the mean of the returned range when the first hit is at distance d.
[[nodiscard]] inline double clampedMean(double d, const BeamParams& p) {
  return d <= p.z_min_m ? 0.0 : (d >= p.z_max_m ? p.z_max_m : d);
}

/// The explicit event table of one beam (eq. 7): probability[k] = p(e_k) and mean_m[k] = mu_k,
/// k = 0..C, with the indexing above. Sum of probability is 1.
struct BeamEvents {
  std::vector<double> probability;
  std::vector<double> mean_m;
};

/// Builds the event table of a beam. Throws InvalidArgument when an occupancy is outside [0, 1]
/// or not finite, a range is not finite, or the ranges decrease along the beam (naming the cell).
[[nodiscard]] BeamEvents beamEvents(const std::vector<BeamSample>& cells, const BeamParams& params);

/// Checks a beam as beamEvents() does, without building anything. Throws InvalidArgument.
void validateBeam(const BeamSample* cells, size_t count);

}  // namespace csqmi::information
