#pragma once
// A cursor over the bytes of a text file for the mesh readers: whitespace and line
// tracking, tokens, and locale-independent numbers (std::from_chars). Errors name the
// file and line.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>

#include "core/common/error.hpp"

namespace coverit::detail {

class TextCursor {
public:
  TextCursor(std::string_view text, const std::string& name) : s_(text), name_(name) {}

  bool at_end() const { return pos_ >= s_.size(); }
  std::size_t line() const { return line_; }
  std::size_t pos() const { return pos_; }
  const std::string& name() const { return name_; }

  [[noreturn]] void fail(const std::string& what) const { throw UserError(name_, line_, what); }

  /// Skips spaces and tabs (and \r) but not newlines.
  void skip_blanks() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\r' ||
                                s_[pos_] == '\f' || s_[pos_] == '\v'))
      ++pos_;
  }
  /// Skips all whitespace including newlines.
  void skip_space() {
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c == '\n') {
        ++line_;
      } else if (!(c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v')) {
        break;
      }
      ++pos_;
    }
  }
  /// Skips whitespace and comments that start with `comment` and run to the line end.
  void skip_space_and_comments(char comment) {
    for (;;) {
      skip_space();
      if (pos_ < s_.size() && s_[pos_] == comment) {
        skip_line();
      } else {
        return;
      }
    }
  }
  /// True at a newline or the end (after skipping blanks).
  bool at_line_end() {
    skip_blanks();
    return pos_ >= s_.size() || s_[pos_] == '\n';
  }
  /// Moves past the next newline.
  void skip_line() {
    while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
    if (pos_ < s_.size()) {
      ++pos_;
      ++line_;
    }
  }
  /// The rest of the current line (without the newline), and moves past it.
  std::string_view rest_of_line() {
    const std::size_t b = pos_;
    while (pos_ < s_.size() && s_[pos_] != '\n') ++pos_;
    std::string_view r = s_.substr(b, pos_ - b);
    while (!r.empty() && (r.back() == '\r' || r.back() == ' ' || r.back() == '\t')) r.remove_suffix(1);
    if (pos_ < s_.size()) {
      ++pos_;
      ++line_;
    }
    return r;
  }
  /// Next token on the current line (empty at the line end).
  std::string_view token() {
    skip_blanks();
    const std::size_t b = pos_;
    while (pos_ < s_.size()) {
      const char c = s_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v') break;
      ++pos_;
    }
    return s_.substr(b, pos_ - b);
  }
  /// The next token on the current line, without moving past it.
  std::string_view peek_token() {
    const std::size_t p = pos_;
    const std::string_view t = token();
    pos_ = p;
    return t;
  }
  /// Next token, crossing newlines.
  std::string_view token_any_line() {
    skip_space();
    return token();
  }

  /// A finite double on the current line; `what` names the field in errors.
  double number(const char* what) {
    const std::string_view t = token();
    if (t.empty()) fail(std::string("expected ") + what + ", found end of line");
    return parse_finite(t, what);
  }
  /// A finite double, crossing newlines.
  double number_any_line(const char* what) {
    skip_space();
    if (at_end()) fail(std::string("unexpected end of file, expected ") + what);
    return number(what);
  }
  /// A non-negative integer, crossing newlines.
  std::uint64_t count_any_line(const char* what) {
    skip_space();
    if (at_end()) fail(std::string("unexpected end of file, expected ") + what);
    return count(what);
  }
  std::uint64_t count(const char* what) {
    const std::string_view t = token();
    if (t.empty()) fail(std::string("expected ") + what + ", found end of line");
    std::uint64_t v = 0;
    const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
    if (r.ec != std::errc() || r.ptr != t.data() + t.size())
      fail(std::string("bad ") + what + " '" + std::string(clip(t)) + "'");
    return v;
  }

  double parse_finite(std::string_view t, const char* what) const {
    double v = 0;
    const char* b = t.data();
    const char* e = t.data() + t.size();
    if (b != e && *b == '+') ++b;  // from_chars does not take a leading '+'
    const auto r = std::from_chars(b, e, v);
    if (r.ec == std::errc::result_out_of_range) fail(std::string(what) + " out of range '" + std::string(clip(t)) + "'");
    if (r.ec != std::errc() || r.ptr != e) fail(std::string("bad ") + what + " '" + std::string(clip(t)) + "'");
    if (!std::isfinite(v)) fail(std::string(what) + " is not a finite number ('" + std::string(clip(t)) + "')");
    return v;
  }

  static std::string_view clip(std::string_view t) { return t.substr(0, 40); }

private:
  std::string_view s_;
  std::string name_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
};

}  // namespace coverit::detail
