#include "csqmi/core/error.hpp"

namespace csqmi {

namespace {
std::string formatParseError(const std::string& file, int line, const std::string& problem) {
  std::string msg = file;
  if (line > 0) msg += ":" + std::to_string(line);
  msg += ": " + problem;
  return msg;
}
}  // namespace

ParseError::ParseError(const std::string& file, int line, const std::string& problem)
    : Error(formatParseError(file, line, problem)), file_(file), line_(line) {}

}  // namespace csqmi
