// Line-oriented parsing of whitespace-separated text with the line number kept for errors.
// Internal to src/io.
#pragma once

#include <charconv>
#include <cmath>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

#include "metricsfm/error.hpp"

namespace metricsfm::io_detail {

class TextLines {
 public:
  TextLines(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}

  // Next line, raw (with '\r' stripped). False at end of file.
  bool NextRaw(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++line_no_;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    return true;
  }
  // Next line that is neither empty nor a '#' comment.
  bool NextData(std::string& line) {
    while (NextRaw(line)) {
      const auto first = line.find_first_not_of(" \t");
      if (first == std::string::npos || line[first] == '#') continue;
      return true;
    }
    return false;
  }

  [[noreturn]] void Fail(const std::string& problem) const {
    ThrowBadInput(name_, "line " + std::to_string(line_no_), problem);
  }
  std::size_t line_no() const { return line_no_; }

 private:
  std::istream& in_;
  std::string name_;
  std::size_t line_no_ = 0;
};

inline std::vector<std::string_view> SplitWhitespace(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

// Parses one number of type T; false when the token is not entirely a number.
template <typename T>
bool ParseNumber(std::string_view token, T& value) {
  const char* first = token.data();
  const char* last = first + token.size();
  if (first != last && *first == '+') ++first;  // from_chars rejects a leading '+'
  const auto [ptr, ec] = std::from_chars(first, last, value);
  return ec == std::errc() && ptr == last;
}

template <typename T>
T ParseOrFail(const TextLines& lines, std::string_view token, const char* what) {
  T value{};
  if (!ParseNumber(token, value))
    lines.Fail(std::string("'") + std::string(token) + "' is not a valid " + what);
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) lines.Fail(std::string(what) + " is NaN or infinite");
  }
  return value;
}

}  // namespace metricsfm::io_detail
