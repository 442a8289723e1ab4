// geotrace's library API in one header: load a mesh (or pass arrays), build the smooth surface,
// trace one geodesic, trace a batch with a callback per finished path.
//
//   #include <geotrace/geotrace.h>
//   geotrace::Model model = geotrace::load_model("mesh.obj");             // mesh, normals, surface, BVH
//   geotrace::SurfacePoint seed{geotrace::Face{0}, {1.0 / 3, 1.0 / 3, 1.0 / 3}};
//   geotrace::TraceOptions options;
//   options.length = 1.0;
//   options.step = model.mean_edge_length / 16;
//   geotrace::GeodesicPath path = geotrace::trace(model, geotrace::Method::png1, seed,
//                                                 geotrace::direction_at_angle(model, seed, 0.0), options);
//
// Errors at the boundary (files, meshes, options) are exceptions derived from geotrace::Error;
// how each path ended is its Termination, never an exception.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "geotrace/engine/batch.h"
#include "geotrace/engine/model.h"
#include "geotrace/engine/output.h"
#include "geotrace/engine/seed.h"
#include "geotrace/engine/trace.h"
#include "geotrace/mesh/errors.h"

namespace geotrace {

// A model from arrays: vertex positions, triangles (corner order kept; face ids are indices into
// `triangles`) and optionally one normal per vertex (empty: Voronoi normals, unless
// options.normals says otherwise). Validated like a file.
Model model_from_arrays(std::span<const Vec3> positions, std::span<const std::array<std::uint32_t, 3>> triangles,
                        std::span<const Vec3> vertex_normals = {}, const LoadOptions& options = {});

}  // namespace geotrace
