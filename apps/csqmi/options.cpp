#include "options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace csqmi::app {

Options::Options(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

void Options::addSwitch(const std::string& name, const std::string& help) {
  order_.push_back(name);
  specs_[name] = Spec{"", help, "", 0, false};
}

void Options::addFlag(const std::string& name, const std::string& metavar, const std::string& help,
                      int arity, bool required, const std::string& default_text) {
  order_.push_back(name);
  specs_[name] = Spec{metavar, help, default_text, arity, required};
}

static bool looksLikeFlag(const std::string& s) {
  if (s.size() < 2 || s[0] != '-') return false;
  // A negative number is a value, not a flag.
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !(end && *end == '\0');
}

bool Options::parse(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(help().c_str(), stdout);
      return false;
    }
    if (a.rfind("--", 0) != 0) {
      throw UsageError("unexpected argument '" + a + "' (flags start with --)");
    }
    std::string name = a.substr(2);
    std::optional<std::string> inline_value;
    if (auto eq = name.find('='); eq != std::string::npos) {
      inline_value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    auto it = specs_.find(name);
    if (it == specs_.end()) throw UsageError("unknown flag --" + name + " for '" + command_ + "'");
    if (given_.count(name)) throw UsageError("flag --" + name + " given twice");
    const Spec& spec = it->second;
    std::vector<std::string> vals;
    if (spec.arity == 0) {
      if (inline_value) throw UsageError("flag --" + name + " takes no value");
    } else if (inline_value) {
      vals.push_back(*inline_value);
    } else if (spec.arity < 0) {
      while (i + 1 < argc && !looksLikeFlag(argv[i + 1])) vals.push_back(argv[++i]);
    } else {
      // Fixed arity: the next words are values unless they start with "--" (so "-y" and "-1"
      // are values).
      for (int k = 0; k < spec.arity; ++k) {
        if (i + 1 >= argc || std::string(argv[i + 1]).rfind("--", 0) == 0) {
          throw UsageError("flag --" + name + " needs " + std::to_string(spec.arity) +
                           " value(s): " + spec.metavar);
        }
        vals.push_back(argv[++i]);
      }
    }
    if (spec.arity < 0 && vals.empty()) {
      throw UsageError("flag --" + name + " needs at least one value: " + spec.metavar);
    }
    if (spec.arity > 0 && static_cast<int>(vals.size()) != spec.arity) {
      throw UsageError("flag --" + name + " needs " + std::to_string(spec.arity) + " value(s)");
    }
    given_[name] = std::move(vals);
  }
  for (const auto& name : order_) {
    if (specs_[name].required && !given_.count(name)) {
      throw UsageError("missing required flag --" + name);
    }
  }
  return true;
}

bool Options::has(const std::string& name) const { return given_.count(name) > 0; }

std::vector<std::string> Options::values(const std::string& name) const {
  auto it = given_.find(name);
  return it == given_.end() ? std::vector<std::string>{} : it->second;
}

std::string Options::str(const std::string& name, const std::string& fallback) const {
  auto it = given_.find(name);
  return (it == given_.end() || it->second.empty()) ? fallback : it->second.front();
}

double parseNumber(const std::string& flag, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end == nullptr || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
    throw UsageError(flag + ": '" + text + "' is not a finite number");
  }
  return v;
}

double Options::num(const std::string& name, double fallback) const {
  if (!has(name)) return fallback;
  return parseNumber("--" + name, str(name));
}

std::vector<double> Options::nums(const std::string& name) const {
  std::vector<double> out;
  for (const auto& v : values(name)) out.push_back(parseNumber("--" + name, v));
  return out;
}

long Options::integer(const std::string& name, long fallback) const {
  if (!has(name)) return fallback;
  const std::string t = str(name);
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(t.c_str(), &end, 10);
  if (t.empty() || *end != '\0' || errno == ERANGE) {
    throw UsageError("--" + name + ": '" + t + "' is not an integer");
  }
  return v;
}

std::string Options::help() const {
  std::ostringstream os;
  os << "usage: " << command_ << " [flags]\n" << summary_ << "\n\nflags:\n";
  for (const auto& name : order_) {
    const Spec& s = specs_.at(name);
    std::string lhs = "  --" + name + (s.metavar.empty() ? "" : " " + s.metavar);
    os << lhs;
    if (lhs.size() < 34)
      os << std::string(34 - lhs.size(), ' ');
    else
      os << "\n" << std::string(34, ' ');
    os << s.help;
    if (s.required) os << " (required)";
    if (!s.default_text.empty()) os << " [default " << s.default_text << "]";
    os << "\n";
  }
  os << "  --help                          show this help\n";
  return os.str();
}

}  // namespace csqmi::app
