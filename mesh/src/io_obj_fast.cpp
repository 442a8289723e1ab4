// The OBJ fast path: plain files (`v`, `vn`, `vt`, `f`, comments, blank lines, and `g`, `o`, `s`,
// `usemtl`, `mtllib` lines, which name things but change no face) parsed straight into the soup,
// in parallel over chunks of lines. It never reports an error: at the first line it does not
// handle, or that scan_obj or tinyobjloader would reject, it gives up and parse_obj runs the
// reference reader on the whole file, whose messages then stand. So it is exactly as strict,
// and where it succeeds the soup is the one the reference gives, bit for bit
// (tests/test_io_obj_fast.cpp compares them on every OBJ file we have):
//   - coordinates get tinyobjloader's own value (its decimal parser is not correctly rounded:
//     it sums digit * 10^-k), after scan_obj's check of the token (from_chars, finite);
//   - indices resolve as tinyobjloader's fixIndex does, after scan_obj's range checks;
//   - polygons are fan-triangulated as TriangleSoup::add_polygon does.
// On the 1M-face torus OBJ of bench_preprocess (41 MB) it takes about a tenth of the reference
// reader's time and memory (bench/README.md, "Preprocessing").
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <optional>
#include <string_view>
#include <vector>

#include "geotrace/mesh/io.h"
#include "huge_pages.h"
#include "io_common.h"

namespace geotrace {

namespace {

// tinyobjloader 2.0.0rc10's tryParseDouble, operation for operation (io_obj_fast.cpp is
// compiled with -ffp-contract=off, so no multiply-add is fused where its library did not fuse
// one). Returns false where it fails; its callers then use 0.
bool tinyobj_double(const char* s, const char* s_end, double& result) {
  if (s >= s_end) return false;
  double mantissa = 0.0;
  int exponent = 0;
  char sign = '+', exp_sign = '+';
  const char* curr = s;
  int read = 0;
  bool leading_dot = false;
  auto digit = [](char c) { return static_cast<unsigned>(c - '0') < 10u; };
  if (*curr == '+' || *curr == '-') {
    sign = *curr++;
    if (curr != s_end && *curr == '.') leading_dot = true;
  } else if (*curr == '.') {
    leading_dot = true;
  } else if (!digit(*curr)) {
    return false;
  }
  if (!leading_dot) {
    while (curr != s_end && digit(*curr)) mantissa = mantissa * 10 + static_cast<int>(*curr++ - '0'), ++read;
    if (read == 0) return false;
  }
  if (curr != s_end && *curr == '.') {
    static const double pow_lut[] = {1.0, 0.1, 0.01, 0.001, 0.0001, 0.00001, 0.000001, 0.0000001};
    constexpr int lut_entries = sizeof pow_lut / sizeof pow_lut[0];
    ++curr;
    for (read = 1; curr != s_end && digit(*curr); ++read, ++curr)
      mantissa += static_cast<int>(*curr - '0') * (read < lut_entries ? pow_lut[read] : std::pow(10.0, -read));
  }
  if (curr != s_end && (*curr == 'e' || *curr == 'E')) {
    ++curr;
    if (curr != s_end && (*curr == '+' || *curr == '-'))
      exp_sign = *curr++;
    else if (curr == s_end || !digit(*curr))
      return false;
    for (read = 0; curr != s_end && digit(*curr); ++read, ++curr) {
      if (exponent > 2147483647 / 10) return false;  // int overflow
      exponent = exponent * 10 + static_cast<int>(*curr - '0');
    }
    exponent *= exp_sign == '+' ? 1 : -1;
    if (read == 0) return false;
  }
  result = (sign == '+' ? 1 : -1) * (exponent ? std::ldexp(mantissa * std::pow(5.0, exponent), exponent) : mantissa);
  return true;
}

// A coordinate token: scan_obj's check (a whole number, finite), then tinyobjloader's value.
bool coordinate(std::string_view token, double& out) {
  double checked = 0.0;
  if (!detail::parse_number(token, checked) || !std::isfinite(checked)) return false;
  out = 0.0;
  tinyobj_double(token.data(), token.data() + token.size(), out);
  return true;
}

// A face index: an optional '-' and digits, nonzero; the only form both readers read alike.
bool plain_index(std::string_view token, std::int64_t& out) {
  if (token.empty() || token.front() == '+' || token.size() > 10) return false;
  return detail::parse_number(token, out) && out != 0;
}

// An index resolved against the `count` elements defined so far, as fixIndex does after
// scan_obj's range check; false where that check fails.
bool resolve(std::int64_t i, std::int64_t count, std::uint32_t& out) {
  if (i < 0 ? count + i < 0 : i > count) return false;
  out = std::uint32_t(i < 0 ? count + i : i - 1);
  return true;
}

enum class LineKind { skip, vertex, normal, face, unsupported };

// The kind of one line (its end-of-line characters removed) and the rest after its keyword.
LineKind classify(std::string_view line, std::string_view& rest) {
  rest = line;
  const std::string_view key = detail::next_token(rest);
  if (key.empty() || key.front() == '#') return LineKind::skip;
  if (key == "v") return LineKind::vertex;
  if (key == "vn") return LineKind::normal;
  if (key == "f") return LineKind::face;
  if (key == "vt" || key == "g" || key == "o" || key == "s" || key == "usemtl" || key == "mtllib") return LineKind::skip;
  return LineKind::unsupported;
}

// Splits off the next line of `text` at `pos`; false at a lone '\r' (tinyobjloader ends a line
// there, scan_obj does not).
bool next_line(std::string_view text, std::size_t& pos, std::string_view& line) {
  std::size_t end = text.find('\n', pos);
  if (end == std::string_view::npos) end = text.size();
  line = text.substr(pos, end - pos);
  pos = end + 1;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return line.find('\r') == std::string_view::npos;
}

// Chunks of whole lines, about kChunkBytes each: enough work per task, and enough tasks.
constexpr std::size_t kChunkBytes = std::size_t(1) << 18;

struct Chunk {
  std::size_t begin = 0, end = 0;
  // Counts within the chunk (pass 1), then the counts before it (prefix sums).
  std::uint64_t lines = 0, vertices = 0, normals = 0, polygons = 0, triangles = 0;
};

std::vector<Chunk> split_chunks(std::string_view text) {
  std::vector<Chunk> chunks;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t end = std::min(text.size(), pos + kChunkBytes);
    end = end == text.size() ? end : text.find('\n', end);
    end = end == std::string_view::npos ? text.size() : end + 1;
    chunks.push_back({pos, end});
    pos = end;
  }
  return chunks;
}

// Pass 1: what each chunk defines. False where a line is one the fast path does not take.
bool count_chunk(std::string_view text, Chunk& c) {
  if (detail::looks_binary(text.substr(c.begin, c.end - c.begin))) return false;
  for (std::size_t pos = c.begin; pos < c.end;) {
    std::string_view line, rest;
    if (!next_line(text.substr(0, c.end), pos, line)) return false;
    ++c.lines;
    switch (classify(line, rest)) {
      case LineKind::skip: break;
      case LineKind::vertex: ++c.vertices; break;
      case LineKind::normal: ++c.normals; break;
      case LineKind::face: {
        std::uint64_t corners = 0;
        while (!detail::next_token(rest).empty()) ++corners;
        if (corners < 3 || corners > 255) return false;
        ++c.polygons;
        c.triangles += corners - 2;
        break;
      }
      case LineKind::unsupported: return false;
    }
  }
  return true;
}

// The soup's arrays, sized after pass 1, and the file's normals. Faces name normals by index
// (pass 3 copies them in): a face's normal may be defined in a chunk another thread parses.
constexpr std::uint32_t kNoNormal = UINT32_MAX;
struct Output {
  TriangleSoup& soup;
  std::vector<Vec3>& normals;
  std::vector<std::uint32_t>& corner_normal;  // per triangle corner, when the file has normals
  std::atomic<bool>& any_corner_normal;
};

bool parse_vector(std::string_view rest, Vec3& out) {
  double x[3];
  for (double& xi : x)
    if (!coordinate(detail::next_token(rest), xi)) return false;
  out = {x[0], x[1], x[2]};
  return detail::next_token(rest).empty();
}

// One face corner `v`, `v/t`, `v//n` or `v/t/n` against the elements defined so far; `normal`
// stays kNoNormal where it names none.
bool parse_corner(std::string_view token, std::int64_t vertices, std::int64_t normals, std::uint32_t& vertex,
                  std::uint32_t& normal) {
  const std::size_t slash = token.find('/');
  std::int64_t i = 0;
  normal = kNoNormal;
  if (!plain_index(token.substr(0, slash), i) || !resolve(i, vertices, vertex)) return false;
  if (slash == std::string_view::npos) return true;
  const std::size_t slash2 = token.find('/', slash + 1);
  const std::string_view texture = token.substr(slash + 1, slash2 == std::string_view::npos ? slash2 : slash2 - slash - 1);
  if (!texture.empty() && !plain_index(texture, i)) return false;  // its value is not used
  if (slash2 == std::string_view::npos) return !texture.empty();
  return plain_index(token.substr(slash2 + 1), i) && resolve(i, normals, normal);
}

// One `f` line as polygon `at.polygons`, its triangles from `at.triangles` on (add_polygon's
// fan); advances both.
bool parse_face(std::string_view rest, Chunk& at, const Output& out) {
  std::uint32_t corners[255], normals[255];
  std::size_t n = 0;
  for (std::string_view token = detail::next_token(rest); !token.empty(); token = detail::next_token(rest), ++n)
    if (!parse_corner(token, std::int64_t(at.vertices), std::int64_t(at.normals), corners[n], normals[n])) return false;
  const bool any_normal = std::any_of(normals, normals + n, [](std::uint32_t i) { return i != kNoNormal; });
  TriangleSoup& soup = out.soup;
  soup.polygon_line[at.polygons] = at.lines;
  for (std::size_t k = 1; k + 1 < n; ++k, ++at.triangles) {
    soup.triangles[at.triangles] = {corners[0], corners[k], corners[k + 1]};
    soup.triangle_polygon[at.triangles] = std::uint32_t(at.polygons);
    if (!out.corner_normal.empty()) {
      std::uint32_t* named = &out.corner_normal[3 * at.triangles];
      named[0] = normals[0], named[1] = normals[k], named[2] = normals[k + 1];
    }
  }
  ++at.polygons;
  if (any_normal) out.any_corner_normal.store(true, std::memory_order_relaxed);
  return true;
}

// Pass 2: one chunk into the arrays, `c` holding the counts before it.
bool parse_chunk(std::string_view text, Chunk c, const Output& out) {
  for (std::size_t pos = c.begin; pos < c.end;) {
    std::string_view line, rest;
    next_line(text.substr(0, c.end), pos, line);
    ++c.lines;
    switch (classify(line, rest)) {
      case LineKind::vertex:
        if (!parse_vector(rest, out.soup.positions[c.vertices++])) return false;
        break;
      case LineKind::normal:
        if (!parse_vector(rest, out.normals[c.normals++])) return false;
        break;
      case LineKind::face:
        if (!parse_face(rest, c, out)) return false;
        break;
      default: break;
    }
  }
  return true;
}

// Turns per-chunk counts into the counts before each chunk; returns the totals.
Chunk prefix_counts(std::vector<Chunk>& chunks) {
  Chunk total;
  for (Chunk& c : chunks) {
    const Chunk own = c;
    c.lines = total.lines, c.vertices = total.vertices, c.normals = total.normals;
    c.polygons = total.polygons, c.triangles = total.triangles;
    total.lines += own.lines, total.vertices += own.vertices, total.normals += own.normals;
    total.polygons += own.polygons, total.triangles += own.triangles;
  }
  return total;
}

}  // namespace

std::optional<TriangleSoup> parse_obj_fast(std::string_view text, const std::string& path) {
  std::vector<Chunk> chunks = split_chunks(text);
  std::atomic<bool> ok{true};
  tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t i) {
    if (ok.load(std::memory_order_relaxed) && !count_chunk(text, chunks[i])) ok = false;
  });
  if (!ok) return std::nullopt;
  const Chunk total = prefix_counts(chunks);
  if (total.triangles >= std::uint64_t(UINT32_MAX) || total.vertices >= std::uint64_t(UINT32_MAX)) return std::nullopt;

  TriangleSoup soup;
  soup.source = path;
  soup.positions = detail::huge_vector<Vec3>(total.vertices);
  soup.triangles = detail::huge_vector<std::array<std::uint32_t, 3>>(total.triangles);
  soup.triangle_polygon = detail::huge_vector<std::uint32_t>(total.triangles);
  soup.polygon_line = detail::huge_vector<std::uint64_t>(total.polygons);
  std::vector<Vec3> normals = detail::huge_vector<Vec3>(total.normals);
  std::vector<std::uint32_t> corner_normal = detail::huge_vector<std::uint32_t>(total.normals > 0 ? 3 * total.triangles : 0);
  std::atomic<bool> any_corner_normal{false};
  const Output out{soup, normals, corner_normal, any_corner_normal};
  tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t i) {
    if (ok.load(std::memory_order_relaxed) && !parse_chunk(text, chunks[i], out)) ok = false;
  });
  if (!ok) return std::nullopt;
  // Pass 3: the normals the faces named (add_polygon: all corners get one, the zero vector
  // where the file gave none, once any face has one).
  if (any_corner_normal) {
    soup.corner_normals = detail::huge_vector<Vec3>(corner_normal.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, corner_normal.size()), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t c = r.begin(); c != r.end(); ++c)
        soup.corner_normals[c] = corner_normal[c] == kNoNormal ? Vec3{} : normals[corner_normal[c]];
    });
  }
  return soup;
}

}  // namespace geotrace
