// One line of text built on the stack with std::to_chars, then appended to a byte buffer in one
// go: the writers' number formatting, without streams, locales or allocation (private to formats/).
#pragma once

#include <algorithm>
#include <array>
#include <charconv>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace geotrace {

// Significant digits of every double written as text: 17 round-trips any double. to_chars with
// chars_format::general and this precision is printf's "%.17g", which is what the writers'
// streams wrote with precision(17) before they became lines, so the bytes are unchanged.
inline constexpr int kDoubleDigits = 17;

class TextLine {
 public:
  // Longest row of the writers: a CSV row (5 integers of up to 20 digits, 12 doubles of up to 24
  // characters as "-2.2250738585072014e-308", a termination name, separators) is under 420
  // characters, a JSON point (12 doubles of up to 25, 1 integer, the keys) under 420.
  static constexpr std::size_t kCapacity = 512;

  TextLine& operator<<(double v) { return put(std::to_chars(end_, limit(), v, std::chars_format::general, kDoubleDigits)); }
  TextLine& operator<<(std::size_t v) { return put(std::to_chars(end_, limit(), v)); }
  TextLine& operator<<(std::uint32_t v) { return put(std::to_chars(end_, limit(), v)); }
  TextLine& operator<<(char c) {
    if (end_ == limit()) overflow();
    *end_++ = c;
    return *this;
  }
  TextLine& operator<<(std::string_view s) {
    if (s.size() > std::size_t(limit() - end_)) overflow();
    end_ = std::copy(s.begin(), s.end(), end_);
    return *this;
  }

  // Up to `most` characters written by `put(first, last)`, which returns the end of what it wrote.
  template <class Put>
  TextLine& write(std::size_t most, Put put) {
    if (most > std::size_t(limit() - end_)) overflow();
    end_ = put(end_, limit());
    return *this;
  }

  // Appends the line to `out` and starts a new one.
  void append_to(std::string& out) {
    out.append(chars_.data(), end_);
    end_ = chars_.data();
  }

 private:
  char* limit() { return chars_.data() + kCapacity; }
  TextLine& put(std::to_chars_result r) {
    if (r.ec != std::errc()) overflow();
    end_ = r.ptr;
    return *this;
  }
  [[noreturn]] static void overflow() { throw std::length_error("TextLine: a line is longer than its capacity"); }

  std::array<char, kCapacity> chars_;
  char* end_ = chars_.data();
};

}  // namespace geotrace
