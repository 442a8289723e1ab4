#include "geotrace/mesh/io.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>

#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/generated.h"
#include "huge_pages.h"
#include "io_common.h"

namespace geotrace {

namespace detail {

void check_regular_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec || !fs::exists(status)) throw InputError(path + ": no such file");
  if (fs::is_directory(status)) throw InputError(path + ": is a directory, not a mesh file");
}

std::string read_file_bytes(const std::string& path) {
  check_regular_file(path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open for reading");
  // In blocks, into a string reserved at the file's size: a character at a time
  // (istreambuf_iterator) took 0.65 s for a 41 MB file.
  std::string bytes;
  std::error_code ec;
  if (const auto size = std::filesystem::file_size(path, ec); !ec) {
    bytes.reserve(size);
    if (size >= kMinHugeArrayBytes) advise_huge_pages(bytes.data(), size);
  }
  std::vector<char> block(std::size_t(1) << 20);
  while (in.read(block.data(), std::streamsize(block.size())) || in.gcount() > 0)
    bytes.append(block.data(), std::size_t(in.gcount()));
  if (in.bad()) throw InputError(path + ": read error");
  if (bytes.empty()) throw InputError(path + ": empty file");
  return bytes;
}

bool looks_binary(std::string_view bytes) {
  return std::any_of(bytes.begin(), bytes.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u < 0x20 && c != '\n' && c != '\r' && c != '\t' && c != '\f' && c != '\v';
  });
}

}  // namespace detail

TriangleSoup read_mesh(const std::string& path) {
  // A generated mesh ("torus:48,24,1,0.4"), unless a file of that name exists.
  std::error_code ec;
  if (!std::filesystem::exists(path, ec))
    if (std::optional<TriangleSoup> generated = generate_mesh(path)) {
      validate_soup(*generated);
      return std::move(*generated);
    }
  detail::check_regular_file(path);
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  TriangleSoup soup;
  if (ext == ".obj")
    soup = read_obj(path);
  else if (ext == ".ply")
    soup = read_ply(path);
  else if (ext == ".off")
    soup = read_off(path);
  else
    throw InputError(path + ": unknown mesh format '" + ext + "' (expected .obj, .ply or .off)");
  validate_soup(soup);
  return soup;
}

}  // namespace geotrace
