// Uses geotrace as a library: a mesh from arrays (an octahedron with its exact normals), one
// geodesic from a vertex, a batch of all directions from a face point with a callback per path,
// and the same model traced from two threads at once.
#include <geotrace/geotrace.h>

#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

int main() {
  const std::vector<geotrace::Vec3> positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const std::vector<std::array<std::uint32_t, 3>> triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                                               {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  geotrace::LoadOptions load;
  load.normals = geotrace::NormalSource::file;
  const geotrace::Model model = geotrace::model_from_arrays(positions, triangles, positions, load);
  std::printf("geotrace %s: %zu vertices, %zu faces, h = %.4f\n", GEOTRACE_VERSION_STRING, model.mesh().vertex_count(),
              model.mesh().face_count(), model.mean_edge_length());

  geotrace::TraceOptions options;  // png1 with the default automatic step (tolerance 1e-4 h)
  options.length = 2.0;
  const geotrace::SurfacePoint top = geotrace::vertex_point(model, 4);
  const geotrace::GeodesicPath path =
      geotrace::trace(model, geotrace::Method::png1, top, geotrace::direction_at_angle(model, top, 0.0), options);
  std::printf("one path: %s, %zu points, length on the mesh %.4f\n", geotrace::to_string(path.termination),
              path.points.size(), path.length_mesh);

  // Its end state chains: a path from its end along its end tangent, turned 90 degrees left about
  // the end normal, and the start's tangent carried along both (parallel transport).
  const geotrace::Vec3 turn = geotrace::cross(path.end_normal, path.end_tangent);
  options.length = 1.0;
  const geotrace::GeodesicPath next = geotrace::trace(model, geotrace::Method::png1, path.end_surface_point, turn, options);
  const geotrace::Vec3 carried = geotrace::transport(next, geotrace::transport(path, path.start_tangent));
  std::printf("chained: ends at (%.4f, %.4f, %.4f), the start tangent carried to (%.4f, %.4f, %.4f)\n",
              next.points.back().xyz.x, next.points.back().xyz.y, next.points.back().xyz.z, carried.x, carried.y, carried.z);
  options.length = 2.0;

  const geotrace::SurfacePoint inside = geotrace::face_point(model, 0, {0.2, 0.3, 0.5});
  geotrace::BatchOptions batch;
  batch.trace = options;
  std::size_t finished = 0;
  double total = 0.0;
  geotrace::trace_batch(
      model, 12,
      [&](std::size_t i) {
        return geotrace::BatchJob{inside, geotrace::direction_at_angle(model, inside, 30.0 * double(i)), 0, i};
      },
      batch, [&](std::size_t, const geotrace::BatchJob&, geotrace::GeodesicPath&& p) {
        ++finished;
        total += p.length_surface;
      });
  std::printf("batch: %zu paths, mean length on the surface %.4f\n", finished, total / double(finished));

  // One const Model, two threads tracing at once: no locks needed.
  double lengths[2] = {0.0, 0.0};
  std::vector<std::thread> threads;
  for (int k = 0; k < 2; ++k)
    threads.emplace_back([&, k] {
      const geotrace::SurfacePoint start = geotrace::edge_point(model, 0, 2, 0.5);
      lengths[k] = geotrace::trace(model, geotrace::Method::png1, start,
                                   geotrace::direction_at_angle(model, start, 90.0 * k), options)
                       .length_surface;
    });
  for (std::thread& t : threads) t.join();
  std::printf("two threads: lengths %.4f %.4f\n", lengths[0], lengths[1]);

  const bool ok = finished == 12 && path.termination == geotrace::Termination::length &&
                  next.termination == geotrace::Termination::length && std::abs(geotrace::norm(carried) - 1.0) < 1e-12 &&
                  std::abs(total / 12 - 2.0) < 1e-9 && std::abs(lengths[0] - 2.0) < 1e-9 && std::abs(lengths[1] - 2.0) < 1e-9;
  return ok ? 0 : 1;
}
