#include "csqmi/internal/text.hpp"

#include <algorithm>

namespace csqmi::internal {

void splitTokens(std::string_view line, std::vector<std::string_view>* tokens) {
  tokens->clear();
  size_t i = 0;
  const size_t n = line.size();
  while (i < n) {
    while (i < n && isBlank(line[i])) ++i;
    const size_t start = i;
    while (i < n && !isBlank(line[i])) ++i;
    if (i > start) tokens->push_back(line.substr(start, i - start));
  }
}

std::string quoted(std::string_view text) {
  constexpr size_t kMaxShown = 40;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out = "'";
  const size_t n = std::min(text.size(), kMaxShown);
  for (size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  if (text.size() > n) out += "...";
  return out + "'";
}

std::string joinTokens(const std::vector<std::string_view>& tokens, size_t from) {
  std::string s;
  for (size_t i = from; i < tokens.size(); ++i) {
    if (i > from) s += ' ';
    s.append(tokens[i].data(), tokens[i].size());
  }
  return s;
}

std::string toLowerAscii(std::string_view text) {
  std::string s(text);
  for (char& c : s) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return s;
}

}  // namespace csqmi::internal
