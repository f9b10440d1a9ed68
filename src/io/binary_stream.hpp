// Little-endian binary reading with the byte offset kept, so that every error names where in
// the file it happened. Internal to src/io.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>

#include "metricsfm/error.hpp"

namespace metricsfm::io_detail {

static_assert(std::endian::native == std::endian::little, "metricsfm assumes a little-endian host");

class BinaryReader {
 public:
  BinaryReader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {
    // Size of what is left, when the stream can tell; used to reject absurd counts early.
    const auto here = in_.tellg();
    if (here >= 0) {
      in_.seekg(0, std::ios::end);
      const auto end = in_.tellg();
      in_.seekg(here);
      if (end >= here) remaining_ = static_cast<std::uint64_t>(end - here);
    }
    in_.clear();
  }

  template <typename T>
  T Read(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    ReadBytes(&value, sizeof(T), what);
    return value;
  }

  void ReadBytes(void* dst, std::size_t n, const char* what) {
    in_.read(static_cast<char*>(dst), static_cast<std::streamsize>(n));
    if (static_cast<std::size_t>(in_.gcount()) != n)
      Fail(std::string("file ends in the middle of ") + what);
    offset_ += n;
  }

  // A NUL-terminated string of at most max_len bytes.
  std::string ReadCString(const char* what, std::size_t max_len = 65536) {
    std::string s;
    for (;;) {
      char c;
      in_.get(c);
      if (!in_) Fail(std::string("file ends in the middle of ") + what);
      ++offset_;
      if (c == '\0') return s;
      if (s.size() >= max_len) Fail(std::string(what) + " is not terminated");
      s.push_back(c);
    }
  }

  // Checks that `count` records of at least `min_record_bytes` each can still be in the file.
  void CheckCount(std::uint64_t count, std::uint64_t min_record_bytes, const char* what) {
    if (remaining_ == kUnknown) {
      if (count > (1ull << 40)) Fail(std::string("implausible number of ") + what);
      return;
    }
    const std::uint64_t left = remaining_ > offset_ ? remaining_ - offset_ : 0;
    if (min_record_bytes > 0 && count > left / min_record_bytes)
      Fail("header says " + std::to_string(count) + " " + what + " but only " +
           std::to_string(left) + " bytes follow");
  }

  [[noreturn]] void Fail(const std::string& problem) const {
    ThrowBadInput(name_, "byte " + std::to_string(offset_), problem);
  }

  std::uint64_t offset() const { return offset_; }
  bool AtEnd() { return in_.peek() == std::char_traits<char>::eof(); }

 private:
  static constexpr std::uint64_t kUnknown = ~0ull;
  std::istream& in_;
  std::string name_;
  std::uint64_t offset_ = 0;
  std::uint64_t remaining_ = kUnknown;
};

template <typename T>
void WriteBinary(std::ostream& out, const T& value) {
  static_assert(std::is_trivially_copyable_v<T>);
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}

}  // namespace metricsfm::io_detail
