#include "geotrace/engine/model.h"

#include <tbb/task_group.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <utility>

#include "geotrace/mesh/io.h"
#include "geotrace/mesh/stats.h"

namespace geotrace {

namespace {

// Frees a vector's storage (clear() keeps it).
template <class T>
void release(std::vector<T>& v) {
  std::vector<T>().swap(v);
}

// Hands the heap's free pages back to the system before the surface's patches are allocated.
// glibc keeps what the build and normals freed below its (self-raising) mmap threshold: on the
// 1M-face torus 12 MB of `geotrace info`'s peak resident memory (674,236-674,296 -> 658,948-660,932 kB).
void return_free_heap() noexcept {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace

Model::Model() = default;
Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;
Model::~Model() = default;

Model make_model(TriangleSoup soup, const LoadOptions& options) {
  validate_soup(soup);
  Model model;
  model.path_ = soup.source;
  if (options.normalize) model.scale_ = normalize_to_cube(soup);
  BuiltMesh built = build_halfedge_mesh(soup, BuildOptions{.split_nonmanifold_vertices = options.split_nonmanifold});
  model.mesh_ = std::move(built.mesh);
  model.report_ = std::move(built.report);
  // The BVH needs only the mesh's positions and corners (the scene views them; the model keeps
  // both alive together): build it while the mesh is checked and the normals are computed, and
  // finish it before the surface's 433 bytes per face are allocated, so that Embree's build
  // buffers never add to that peak (overlapping the surface, they made the peak of `geotrace
  // info` on a million faces vary from 756 to 912 MB with the threads' timing).
  const HalfedgeMesh& mesh = model.mesh_;
  tbb::task_group group;
  group.run([&] {
    model.scene_ = std::make_unique<TriangleScene>(TriangleScene::viewing(mesh.positions(), mesh.face_corners()));
  });
  try {
    mesh.validate();
    model.mean_edge_length_ = compute_stats(mesh).mean_edge_length;
    model.file_has_normals_ = !soup.corner_normals.empty() &&
                              std::all_of(soup.corner_normals.begin(), soup.corner_normals.end(),
                                          [](const Vec3& n) { return n != Vec3{}; });
    // The mesh holds the soup's geometry now: free it before the surface's 433 bytes per face
    // (36 bytes per face; on a million faces peak memory falls by as much).
    release(soup.positions);
    release(soup.triangles);
    release(soup.triangle_polygon);
    release(soup.polygon_line);
    model.normals_ = compute_corner_normals(mesh, soup.corner_normals, options.normals, soup.source);
    release(soup.corner_normals);  // 72 bytes per face, where the file has normals
  } catch (...) {
    group.wait();
    throw;
  }
  group.wait();
  return_free_heap();
  if (options.repairs_normals())
    model.surface_ = repair_normals(mesh, model.normals_, options.surface, model.repair_);
  else
    model.surface_ = Png1Surface(mesh, model.normals_, options.surface);
  return model;
}

Model load_model(const std::string& path, const LoadOptions& options) { return make_model(read_mesh(path), options); }

}  // namespace geotrace
