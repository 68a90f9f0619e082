#pragma once
/// @file Helpers for the validate() methods of configuration structs: collect every bad field,
/// then throw one InvalidArgument that names them all.
#include <string>
#include <vector>

namespace csqmi {

/// Collects problems with named fields of a configuration.
class Validator {
 public:
  explicit Validator(std::string context) : context_(std::move(context)) {}
  /// Records `field` as bad with `problem` when `ok` is false.
  void check(bool ok, const std::string& field, const std::string& problem);
  void requireFinite(double v, const std::string& field);
  void requirePositive(double v, const std::string& field);
  void requireNonNegative(double v, const std::string& field);
  /// Requires lo < v < hi (open interval).
  void requireOpenInterval(double v, double lo, double hi, const std::string& field);
  /// Throws InvalidArgument listing every recorded problem, if any.
  void throwIfInvalid() const;
  [[nodiscard]] bool ok() const { return problems_.empty(); }

 private:
  std::string context_;
  std::vector<std::string> problems_;
};

}  // namespace csqmi
