// Mesh file readers. Each returns a TriangleSoup or throws InputError with a one-line message
// naming the file and, where known, the line.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "geotrace/mesh/soup.h"

namespace geotrace {

// Wavefront OBJ: positions, optional per-corner `vn`, polygons. Plain files (only `v`, `vn`,
// `vt`, `f`, comments and `g`, `o`, `s`, `usemtl`, `mtllib` lines) are parsed in parallel by
// parse_obj_fast; any other file, and every file with an error, by tinyobjloader
// (parse_obj_reference). Both give the same soup and the same messages.
TriangleSoup read_obj(const std::string& path);
// Stanford PLY: ascii, binary_little_endian and binary_big_endian; vertex x,y,z (+ nx,ny,nz),
// face vertex_indices (or vertex_index); every other element and property is skipped.
TriangleSoup read_ply(const std::string& path);
// Object File Format: OFF / NOFF / COFF / CNOFF headers, '#' comments, polygons.
TriangleSoup read_off(const std::string& path);

// The same readers over a file's contents already in memory (`bytes`); `source` stands for the
// path in messages.
TriangleSoup parse_obj(std::string_view bytes, const std::string& source);
TriangleSoup parse_ply(std::string_view bytes, const std::string& source);
TriangleSoup parse_off(std::string_view bytes, const std::string& source);

// parse_obj's two readers, for tests and benchmarks. The fast path returns nothing where the
// file holds a line it does not take or an error (the reference reader then reports it); where
// it returns a soup, that soup equals the reference reader's, bit for bit.
std::optional<TriangleSoup> parse_obj_fast(std::string_view bytes, const std::string& source);
TriangleSoup parse_obj_reference(std::string_view bytes, const std::string& source);

// Picks the reader by file extension (.obj, .ply, .off; case-insensitive), validates the soup.
// Where no file `path` exists and `path` describes a generated mesh (generated.h: "icosphere:3",
// "torus:48,24,1,0.4", ...), that mesh instead.
TriangleSoup read_mesh(const std::string& path);

}  // namespace geotrace
