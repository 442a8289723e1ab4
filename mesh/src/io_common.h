// Shared helpers of the mesh readers (not installed).
#pragma once

#include <charconv>
#include <cstdlib>
#include <cstdint>
#include <string>
#include <string_view>

namespace geotrace::detail {

// Throws InputError if `path` does not exist or is a directory.
void check_regular_file(const std::string& path);

// The whole file. Throws InputError for a missing file, a directory, an unreadable or empty file.
std::string read_file_bytes(const std::string& path);

// True if the bytes hold a NUL or other control characters a text mesh format never has.
bool looks_binary(std::string_view bytes);

// Parses the whole token as a number; false if any character is left over or none parsed.
// Numbers beyond double's range parse as +-inf (overflow) or 0 (underflow), like strtod.
inline bool parse_number(std::string_view token, double& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  if (token.empty() || end != token.data() + token.size()) return false;
  if (ec == std::errc::result_out_of_range) out = std::strtod(std::string(token).c_str(), nullptr);
  return ec == std::errc() || ec == std::errc::result_out_of_range;
}
inline bool parse_number(std::string_view token, std::int64_t& out) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), out);
  return ec == std::errc() && end == token.data() + token.size() && !token.empty();
}

// Splits off the next whitespace-separated token of `rest` (empty when none is left).
inline std::string_view next_token(std::string_view& rest) {
  std::size_t b = 0;
  while (b < rest.size() && (rest[b] == ' ' || rest[b] == '\t' || rest[b] == '\r')) ++b;
  std::size_t e = b;
  while (e < rest.size() && rest[e] != ' ' && rest[e] != '\t' && rest[e] != '\r') ++e;
  const std::string_view token = rest.substr(b, e - b);
  rest.remove_prefix(e);
  return token;
}

}  // namespace geotrace::detail
