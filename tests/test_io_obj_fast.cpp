// The OBJ fast path (parse_obj_fast) against the reference reader (tinyobjloader,
// parse_obj_reference): on every OBJ file we have, on each OBJ feature, and on thousands of
// corrupted files, parse_obj gives the reference's soup bit for bit or the reference's message.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <random>
#include <vector>

#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/io.h"
#include "support.h"

using namespace geotrace;

namespace {

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool same_soup(const TriangleSoup& a, const TriangleSoup& b) {
  return a.source == b.source && same_bits(a.positions, b.positions) && same_bits(a.triangles, b.triangles) &&
         same_bits(a.corner_normals, b.corner_normals) && same_bits(a.triangle_polygon, b.triangle_polygon) &&
         same_bits(a.polygon_line, b.polygon_line);
}

// What a reader made of the text: its soup, or its message.
struct Outcome {
  std::optional<TriangleSoup> soup;
  std::string error;
};

template <class Read>
Outcome outcome(Read read) {
  try {
    return {read(), ""};
  } catch (const InputError& e) {
    return {std::nullopt, e.what()};
  }
}

// parse_obj (fast path first) and the reference reader agree: the same soup or the same
// message. Returns whether the fast path took the text.
bool readers_agree(const std::string& text) {
  const Outcome reference = outcome([&] { return parse_obj_reference(text, "t.obj"); });
  const Outcome parsed = outcome([&] { return parse_obj(text, "t.obj"); });
  const std::optional<TriangleSoup> fast = parse_obj_fast(text, "t.obj");
  INFO("text: ", text.substr(0, 400));
  CHECK(parsed.error == reference.error);
  CHECK(parsed.soup.has_value() == reference.soup.has_value());
  if (parsed.soup && reference.soup) CHECK(same_soup(*parsed.soup, *reference.soup));
  if (fast) {
    REQUIRE(reference.soup.has_value());
    CHECK(same_soup(*fast, *reference.soup));
  }
  return fast.has_value();
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::string> obj_files(const std::string& folder) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder))
    if (entry.path().extension() == ".obj") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  return files;
}

const char* tetra = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";

}  // namespace

TEST_CASE("OBJ fast path: every shared mesh file takes it and gives the reference soup bit for bit") {
  if (test::skip_without_shared_meshes()) return;
  const std::vector<std::string> files = obj_files(test::shared_mesh_folder());
  CHECK(files.size() >= 17);
  for (const std::string& path : files) {
    INFO(path);
    const std::string text = file_text(path);
    const std::optional<TriangleSoup> fast = parse_obj_fast(text, path);
    REQUIRE(fast.has_value());
    CHECK(same_soup(*fast, parse_obj_reference(text, path)));
  }
}

TEST_CASE("OBJ fast path: the fuzz corpus and regressions read as the reference reads them") {
  for (const char* folder : {"/corpus/obj", "/regressions/obj"})
    for (const std::string& path : obj_files(std::string(GEOTRACE_FUZZ_DIR) + folder)) {
      INFO(path);
      CHECK(readers_agree(file_text(path)));
    }
}

TEST_CASE("OBJ fast path: each OBJ feature it takes gives the reference soup") {
  const std::string t = tetra;
  for (const std::string& text : std::vector<std::string>{
           t + "f 1 2 3\nf 1 2 4\n",
           t + "vn 0 0 -1\nvn 0 0 1\nf 1//1 3//1 2//1\nf 1 2 4\ng side\nf 2/5/2 3 4\nf -4 -1 -2\n",  // mixed normals
           t + "vt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\nf 1/-1 2/-2 4/-3\n",                   // v/t, negative t
           t + "vn 1 0 0\nf 1/1/1 2/2/1 3/3/1\nf -4//-1 -3//-1 -1//-1\n",                    // v/t/n, negative n
           "# quad and pentagon\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv -1 0.5 0\nf 1 2 3 4\nf 1 4 5\n",
           "v 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 3\r\n",                                  // CRLF
           "v\t0\t0 0  \nv 1 0 0\t\n  v 0 1 0\n\n   \n\tf 1   2\t3",                          // blanks, tabs, no final newline
           "v 0.12345678901234567 -1.5e-3 +2.5E+2\nv 1. .5 -.25\nv 0 1e-400 123456789012345678901\nf 1 2 3\n",
           "v 3.14159265358979323846 2.718281828459045 1.4142135623730951\nv 0 0 0\nv 1e10 1e-10 7\nf 1 2 3\n",
           "mtllib x.mtl\no thing\ng a b\nusemtl stone\ns 1\n" + t + "s off\nf 1 2 3\nusemtl other\nf 1 2 4\n",
           t + "vn 0 0 1\nvn 0 0 1\nf 1//2 2//1 3//2\n"}) {
    CHECK(readers_agree(text));
  }
}

TEST_CASE("OBJ fast path: lines it does not take go to the reference reader, with the same result") {
  const std::string t = tetra;
  for (const std::string& text : std::vector<std::string>{
           t + "l 1 2\nf 1 2 3\n",              // a polyline
           t + "p 1\nf 1 2 3\n",                // a point
           t + "vp 0.5\nf 1 2 3\n",             // a parameter-space vertex
           t + "v 0 0 1 0.5\nf 1 2 3\n",        // w
           t + "v 0 0 1 1 0 0\nf 5 2 3\n",      // vertex colours
           t + "vn 0 0 1 junk\nf 1//1 2//1 3//1\n",
           t + "f 1 2 \\\n 3\n",                // a continued line
           "v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r",  // lone CR: tinyobjloader ends lines there
           t + "f +1 2 3\n",                    // a signed index
           t + "f 1/ 2/ 3/\n",
           t + "f 1/0 2/1 3/1\n",               // texture index 0
           t + "vn 0 0 1\nf 1/1/ 2/2/ 3/3/\n",  // an empty normal index
           "\xEF\xBB\xBFv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 2 3 4\n"}) {  // a byte-order mark
    CHECK_FALSE(readers_agree(text));
  }
}

TEST_CASE("OBJ fast path: bad files keep the reference's one-line messages") {
  const std::string t = tetra;
  for (const std::string& text : std::vector<std::string>{
           std::string("v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), std::string("v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n"),
           std::string("v 0 0 0\nv 1 0 x\nv 0 1 0\nf 1 2 3\n"), std::string("v 0 0 0\nv 1 0 0\nv 0 1"),
           t + "f 1 2\n", t + "f 1 2 3\nf 0 1 2\n", t + "f 1 2 9\n", t + "f -1 -2 -7\n", t + "f 1 2 x\n",
           t + "vn 0 0 1\nf 1//1 2//3 3//1\n", t + "f 1//1 2//1 3//1\nvn 0 0 1\n",
           t + "f 1 2 3 # a comment after the face\n", std::string("v 0 0 0") + '\0' + "\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"}) {
    CHECK_FALSE(readers_agree(text));
  }
  std::string big = "v 0 0 0\n";
  for (int i = 0; i < 300; ++i) big += "v " + std::to_string(std::cos(i)) + " " + std::to_string(std::sin(i)) + " 1\n";
  big += "f";
  for (int i = 1; i <= 300; ++i) big += ' ' + std::to_string(i);
  CHECK_FALSE(readers_agree(big + "\n"));  // 300 corners: more than 255
}

TEST_CASE("OBJ fast path: 3000 randomly corrupted files read as the reference reads them") {
  // Single-byte edits of a file with every form of face corner, from an alphabet of the bytes
  // that matter to either reader; many edits keep the file valid, many break it.
  const std::string base = "# corrupt me\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0.5\nvt 0 0\nvt 1 1\n"
                           "vn 0 0 1\nvn 0 0.6 0.8\ng g1\nf 1//1 2//1 3//2\nf 1/1 3/2 4/1\nf 1/1/1 -1/-1/-1 -2/2/2\n"
                           "f 1 2 3 4\nf -4 -3 -1\n";
  const std::string alphabet = "0123456789 \t\n\r/-+.eE#vnftgl\\x";
  std::mt19937_64 rng(13);
  int taken = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = base;
    for (int edits = 1 + int(rng() % 3); edits > 0; --edits) {
      const std::size_t at = rng() % text.size();
      const char c = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0: text[at] = c; break;
        case 1: text.insert(text.begin() + std::ptrdiff_t(at), c); break;
        default: text.erase(at, 1); break;
      }
    }
    taken += readers_agree(text);
  }
  MESSAGE("fast path took ", taken, " of 3000");
  CHECK(taken > 300);  // the comparison means something only where the fast path runs
  CHECK(taken < 2700);
}

TEST_CASE("OBJ fast path: a file of many chunks parses in parallel to the reference soup") {
  // About 1 MB: several of the fast path's 256 kB chunks, faces naming vertices and normals
  // in earlier chunks (negative indices too).
  std::string text;
  const int n = 60;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      text += "v " + std::to_string(i * 0.0173) + " " + std::to_string(j * 0.0191) + " " + std::to_string(std::sin(i * j * 1e-3)) +
              "\nvn 0 0 1\n";
  for (int rep = 0; rep < 20; ++rep)
    for (int i = 0; i + 1 < n; ++i)
      for (int j = 0; j + 1 < n; ++j) {
        const int a = i * n + j + 1, b = a + n;
        text += "f " + std::to_string(a) + "//" + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(b + 1) +
                "//" + std::to_string(a) + "\nf " + std::to_string(a - n * n - 1) + " " + std::to_string(a + 1) + "/1/" +
                std::to_string(a + 1) + " " + std::to_string(b + 1) + "\n";
      }
  CHECK(text.size() > 1000000);
  CHECK(readers_agree(text));
}
