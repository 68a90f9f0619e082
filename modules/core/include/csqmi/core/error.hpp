#pragma once
/// @file Error types shared by every csqmi module.
///
/// Every exception thrown at a csqmi API boundary derives from csqmi::Error, and its message says
/// what went wrong and where (file, line or field). Expected outcomes are values, not exceptions.
#include <stdexcept>
#include <string>

namespace csqmi {

/// Base of all csqmi exceptions.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

/// A configuration value or function argument is invalid (names the field).
class InvalidArgument : public Error {
 public:
  explicit InvalidArgument(const std::string& what) : Error(what) {}
};

/// A coordinate or index is outside what the data structure can represent.
class OutOfRange : public Error {
 public:
  explicit OutOfRange(const std::string& what) : Error(what) {}
};

/// A file could not be opened, read or written.
class IoError : public Error {
 public:
  explicit IoError(const std::string& what) : Error(what) {}
};

/// A file's content is malformed. Carries the file and, when known, the 1-based line.
class ParseError : public Error {
 public:
  ParseError(const std::string& file, int line, const std::string& problem);
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] int line() const { return line_; }

 private:
  std::string file_;
  int line_;
};

}  // namespace csqmi
