#pragma once
// Strict command-line option parsing for the csqmi subcommands: every flag must be declared,
// values are type-checked, and errors name the flag and the bad value. Tokenising, flag lookup,
// --flag=value and switch/value syntax are Boost.Program_options' (options.cpp); this class keeps
// the csqmi rules on top (fixed arities, negative numbers as values, the messages, the help text).
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace csqmi::app {

/// A usage error: printed with the subcommand's help, exit code 2.
class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& what) : std::runtime_error(what) {}
};

/// The flags of one subcommand: declare them, parse argv once, then read typed values.
class Options {
 public:
  /// `command` is e.g. "csqmi map"; `summary` one line of help.
  Options(std::string command, std::string summary);

  /// Declares a boolean switch (--name).
  void addSwitch(const std::string& name, const std::string& help);
  /// Declares a flag taking exactly `arity` values (arity -1: one or more, up to the next flag).
  void addFlag(const std::string& name, const std::string& metavar, const std::string& help,
               int arity = 1, bool required = false, const std::string& default_text = "");

  /// Parses argv[first..argc). Throws UsageError for unknown flags, missing values, repeated
  /// flags and missing required flags. Returns false when --help was given (help printed).
  bool parse(int argc, char** argv, int first);

  [[nodiscard]] bool has(const std::string& name) const;
  [[nodiscard]] std::vector<std::string> values(const std::string& name) const;
  [[nodiscard]] std::string str(const std::string& name, const std::string& fallback = "") const;
  /// A finite number; throws UsageError naming the flag if the value is not one.
  [[nodiscard]] double num(const std::string& name, double fallback) const;
  [[nodiscard]] std::vector<double> nums(const std::string& name) const;
  [[nodiscard]] long integer(const std::string& name, long fallback) const;
  [[nodiscard]] std::string help() const;

 private:
  struct Spec {
    std::string metavar, help, default_text;
    int arity;  // 0 = switch, -1 = one or more
    bool required;
  };
  /// Checks one flag's words against its arity and stores them (throws UsageError).
  void accept(const std::string& name, const std::vector<std::string>& words, bool inline_value);
  std::string command_, summary_;
  std::vector<std::string> order_;
  std::map<std::string, Spec> specs_;
  std::map<std::string, std::vector<std::string>> given_;
};

/// Parses a finite double; throws UsageError("--flag: 'text' is not a number").
double parseNumber(const std::string& flag, const std::string& text);

}  // namespace csqmi::app
