#include "csqmi/core/validate.hpp"

#include <cmath>
#include <sstream>

#include "csqmi/core/error.hpp"

namespace csqmi {

namespace {
std::string num(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}
}  // namespace

void Validator::check(bool ok, const std::string& field, const std::string& problem) {
  if (!ok) problems_.push_back(field + " " + problem);
}

void Validator::requireFinite(double v, const std::string& field) {
  check(std::isfinite(v), field, "must be finite (got " + num(v) + ")");
}

void Validator::requirePositive(double v, const std::string& field) {
  check(std::isfinite(v) && v > 0.0, field,
        "must be a positive finite number (got " + num(v) + ")");
}

void Validator::requireNonNegative(double v, const std::string& field) {
  check(std::isfinite(v) && v >= 0.0, field, "must be finite and >= 0 (got " + num(v) + ")");
}

void Validator::requireOpenInterval(double v, double lo, double hi, const std::string& field) {
  check(std::isfinite(v) && v > lo && v < hi, field,
        "must lie in (" + num(lo) + ", " + num(hi) + ") (got " + num(v) + ")");
}

void Validator::throwIfInvalid() const {
  if (problems_.empty()) return;
  std::string msg = context_ + ": ";
  for (size_t i = 0; i < problems_.size(); ++i) {
    if (i) msg += "; ";
    msg += problems_[i];
  }
  throw InvalidArgument(msg);
}

}  // namespace csqmi
