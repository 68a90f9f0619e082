#include "csqmi/information/beam_model.hpp"

#include <cmath>
#include <string>

#include "csqmi/core/error.hpp"

namespace csqmi::information {

void validateBeam(const BeamSample* cells, size_t count) {
  for (size_t i = 0; i < count; ++i) {
    const BeamSample& c = cells[i];
    if (!std::isfinite(c.range_m)) {
      throw InvalidArgument("beam cell " + std::to_string(i) + ": range_m is not finite");
    }
    if (!(c.occupancy >= 0.0 && c.occupancy <= 1.0)) {
      throw InvalidArgument("beam cell " + std::to_string(i) +
                            ": occupancy must lie in [0, 1] (got " + std::to_string(c.occupancy) +
                            ")");
    }
    if (i > 0 && c.range_m < cells[i - 1].range_m) {
      throw InvalidArgument("beam cell " + std::to_string(i) +
                            ": range_m decreases along the beam (" + std::to_string(c.range_m) +
                            " after " + std::to_string(cells[i - 1].range_m) + ")");
    }
  }
}

BeamEvents beamEvents(const std::vector<BeamSample>& cells, const BeamParams& params) {
  params.validate();
  validateBeam(cells.data(), cells.size());
  BeamEvents ev;
  ev.probability.assign(cells.size() + 1, 0.0);
  ev.mean_m.assign(cells.size() + 1, params.z_max_m);
  double pass = 1.0;  // probability that cells 0..i-1 are all free
  for (size_t i = 0; i < cells.size(); ++i) {
    const size_t k = eventOfCell(i);
    ev.probability[k] = pass * cells[i].occupancy;         // eq. (7): first hit at cell i
    ev.mean_m[k] = clampedMean(cells[i].range_m, params);  // eq. (6)
    pass *= 1.0 - cells[i].occupancy;
  }
  ev.probability[kNoHitEvent] = pass;
  ev.mean_m[kNoHitEvent] = params.z_max_m;
  return ev;
}

}  // namespace csqmi::information
