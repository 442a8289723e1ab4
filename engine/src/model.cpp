#include "geotrace/engine/model.h"

#include <tbb/task_group.h>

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
  built.mesh.validate();
  model.mesh_ = std::move(built.mesh);
  model.mean_edge_length_ = compute_stats(model.mesh_).mean_edge_length;
  model.report_ = std::move(built.report);
  model.file_has_normals_ = !soup.corner_normals.empty() &&
                            std::all_of(soup.corner_normals.begin(), soup.corner_normals.end(),
                                        [](const Vec3& n) { return n != Vec3{}; });
  // The mesh holds the soup's geometry now: free it before the surface's 520 bytes per face
  // (36 bytes per face; on a million faces peak memory falls by as much).
  release(soup.positions);
  release(soup.triangles);
  release(soup.triangle_polygon);
  release(soup.polygon_line);
  // The BVH needs only the mesh: build it while the normals are computed, and finish it before
  // the surface's 520 bytes per face are allocated, so that Embree's build buffers never add to
  // that peak (overlapping the surface, they made the peak of `geotrace info` on a million faces
  // vary from 756 to 912 MB with the threads' timing).
  const HalfedgeMesh& mesh = model.mesh_;
  tbb::task_group group;
  // The scene views the mesh's own positions and corners (the model keeps both alive together).
  group.run([&] {
    model.scene_ = std::make_unique<TriangleScene>(TriangleScene::viewing(mesh.positions(), mesh.face_corners()));
  });
  try {
    model.normals_ = compute_corner_normals(mesh, soup.corner_normals, options.normals, soup.source);
    release(soup.corner_normals);  // 72 bytes per face, where the file has normals
  } catch (...) {
    group.wait();
    throw;
  }
  group.wait();
  model.surface_ = Png1Surface(mesh, model.normals_, options.surface);
  return model;
}

Model load_model(const std::string& path, const LoadOptions& options) { return make_model(read_mesh(path), options); }

}  // namespace geotrace
