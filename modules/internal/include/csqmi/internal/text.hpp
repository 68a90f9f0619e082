#pragma once
/// @file Text parsing shared by every csqmi reader of a text format (internal: not installed):
/// PCD headers and ASCII data, TUM trajectories, OctoMap headers, PLY / OBJ / ASCII STL meshes.
/// One set of rules, so every format splits lines and tokens, reads numbers and quotes bad input
/// in its error messages the same way:
///  - a line ends at '\n'; one '\r' before it (or at the very end of the text) is not part of
///    the line ("\r\n" files read as "\n" files); a last line without '\n' counts;
///  - tokens are separated by runs of C-locale white space other than '\n': ' ', '\t', '\r',
///    '\v', '\f';
///  - a number is the whole token in the C locale (std::from_chars: no locale, no partial match,
///    "nan" / "inf" accepted for floating-point types), with one optional leading '+' (which
///    from_chars does not take and many writers emit); "+-1" and "++1" are not numbers;
///  - text from the input appears in messages as quoted(): in single quotes, at most 40
///    characters, bytes outside printable ASCII as \xNN, "..." when cut.
#include <charconv>
#include <cstddef>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <vector>

// Hidden: linked into several shared modules, these symbols must not be exported by any of them.
#pragma GCC visibility push(hidden)

namespace csqmi::internal {

/// True for the token separators (see the file comment).
[[nodiscard]] constexpr bool isBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/// Walks the lines of a text (see the file comment for what a line is), keeping the 1-based
/// number of the last line returned and the offset just past it.
class LineCursor {
 public:
  /// Starts at byte `start`, which is the beginning of line `lines_before + 1`.
  explicit LineCursor(std::string_view text, size_t start = 0, int lines_before = 0)
      : text_(text), pos_(start), line_no_(lines_before) {}
  /// The next line without its line end; false at the end of the text.
  bool next(std::string_view* line) {
    if (pos_ >= text_.size()) return false;
    size_t eol = text_.find('\n', pos_);
    ended_ = eol != std::string_view::npos;
    if (!ended_) eol = text_.size();
    *line = text_.substr(pos_, eol - pos_);
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    pos_ = ended_ ? eol + 1 : text_.size();
    ++line_no_;
    return true;
  }
  /// 1-based number of the last line returned (lines_before before the first).
  [[nodiscard]] int lineNumber() const { return line_no_; }
  /// Byte offset just past the last line returned and its '\n'.
  [[nodiscard]] size_t position() const { return pos_; }
  /// Whether the last line returned ended with '\n' (false: it ran to the end of the text, which
  /// for a reader holding only a prefix of a file means the line may be incomplete).
  [[nodiscard]] bool lineEnded() const { return ended_; }

 private:
  std::string_view text_;
  size_t pos_;
  int line_no_;
  bool ended_ = false;
};

/// Splits `line` into its tokens (see the file comment); `tokens` is cleared first.
void splitTokens(std::string_view line, std::vector<std::string_view>* tokens);

/// Parses the whole token as a number of type T (see the file comment). On failure returns false
/// and, when `out_of_range` is given, sets it to whether the token was a number too large (or,
/// for floating point, too small) for T.
template <class T>
[[nodiscard]] bool parseNumber(std::string_view token, T* value, bool* out_of_range = nullptr) {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  if (out_of_range != nullptr) *out_of_range = false;
  if (!token.empty() && token.front() == '+') {
    token.remove_prefix(1);
    if (!token.empty() && (token.front() == '+' || token.front() == '-')) return false;
  }
  if (token.empty()) return false;
  const char* end = token.data() + token.size();
  std::from_chars_result r;
  if constexpr (std::is_floating_point_v<T>) {
    r = std::from_chars(token.data(), end, *value, std::chars_format::general);
  } else {
    r = std::from_chars(token.data(), end, *value);
  }
  if (out_of_range != nullptr)
    *out_of_range = r.ec == std::errc::result_out_of_range && r.ptr == end;
  return r.ec == std::errc() && r.ptr == end;
}

/// `text` as it appears in an error message (see the file comment), quotes included.
[[nodiscard]] std::string quoted(std::string_view text);

/// The tokens t[from ..] joined by single spaces (a line's values as one string for a message).
[[nodiscard]] std::string joinTokens(const std::vector<std::string_view>& tokens, size_t from);

/// Lower-case copy (ASCII letters only; the C locale).
[[nodiscard]] std::string toLowerAscii(std::string_view text);

}  // namespace csqmi::internal

#pragma GCC visibility pop
