// Large scratch and mesh arrays backed by transparent huge pages where the kernel offers them.
//
// Building the half-edge mesh of a million faces writes about 270 MB of fresh memory; with 4 KB
// pages that is some 66,000 page faults, each a trap on a virtual machine: 34% of the build's
// time here (perf: exc_page_fault under memset and the fill loops). Asking for huge pages on an
// array before its first write (madvise MADV_HUGEPAGE, honoured when
// /sys/kernel/mm/transparent_hugepage/enabled is "madvise" or "always") makes those faults 512
// times fewer. Arrays below kMinHugeArrayBytes are left alone: they would not fill one huge page.
#pragma once

#include <cstddef>
#include <vector>

namespace geotrace::detail {

// Two huge pages (2 MB each on x86-64): smaller arrays rarely contain an aligned one.
inline constexpr std::size_t kMinHugeArrayBytes = std::size_t(4) << 20;

// Advises huge pages for the whole pages inside [p, p + bytes); a hint, failure is harmless.
void advise_huge_pages(const void* p, std::size_t bytes) noexcept;

// A vector of n copies of value, its storage advised before it is written.
template <class T>
std::vector<T> huge_vector(std::size_t n, const T& value = T{}) {
  std::vector<T> v;
  v.reserve(n);
  if (n * sizeof(T) >= kMinHugeArrayBytes) advise_huge_pages(v.data(), n * sizeof(T));
  v.assign(n, value);
  return v;
}

// A copy of `source`, its storage advised before it is written.
template <class T>
std::vector<T> huge_copy(const std::vector<T>& source) {
  std::vector<T> v;
  v.reserve(source.size());
  if (source.size() * sizeof(T) >= kMinHugeArrayBytes) advise_huge_pages(v.data(), source.size() * sizeof(T));
  v.assign(source.begin(), source.end());
  return v;
}

}  // namespace geotrace::detail
