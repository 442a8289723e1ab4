#include "geotrace/engine/directions.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>

#include "geotrace/engine/option_error.h"
#include "geotrace/engine/trace.h"

namespace geotrace {

namespace {

// A vector whose part in the tangent plane is shorter than this fraction of its length gives no
// direction; trace() refuses such a start direction with the same threshold.
constexpr double kParallelTolerance = 1e-9;

}  // namespace

std::vector<std::uint32_t> random_vertices(const HalfedgeMesh& mesh, std::size_t count, std::uint64_t rng_seed) {
  std::vector<std::uint32_t> used;
  for (std::uint32_t v = 0; v < mesh.vertex_count(); ++v)
    if (mesh.is_referenced(Vertex{v})) used.push_back(v);
  if (count > used.size())
    throw OptionError({"count"}, " " + std::to_string(count) + ": the mesh has only " + std::to_string(used.size()) +
                                     " vertices in faces");
  std::mt19937_64 rng(rng_seed);
  for (std::size_t i = 0; i < count; ++i) std::swap(used[i], used[i + rng() % (used.size() - i)]);
  used.resize(count);
  return used;
}

std::optional<Vec3> scaled_direction(const Vec3& v) {
  const double largest = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (!(largest > 0.0) || !std::isfinite(largest)) return std::nullopt;
  return v / largest;
}

std::optional<Vec3> tangent_direction(const Model& model, const SurfacePoint& start, const Vec3& v) {
  const Vec3 n = model.surface().eval(start).normal;
  const Vec3 tangent = v - dot(v, n) * n;
  if (!(norm(tangent) > kParallelTolerance * norm(v))) return std::nullopt;
  return normalize(tangent);
}

JobGrid::JobGrid(const Model& model, std::vector<SurfacePoint> starts, DirectionSet directions)
    : model_(model), starts_(std::move(starts)), directions_(std::move(directions)) {
  normals_.reserve(starts_.size());
  for (const SurfacePoint& s : starts_) normals_.push_back(model_.surface().eval(s).normal);
}

BatchJob JobGrid::operator()(std::size_t i) const {
  const std::size_t per_seed = directions_.size();
  BatchJob j;
  j.seed = i / per_seed;
  j.direction_index = i % per_seed;
  j.start = starts_[j.seed];
  const std::size_t k = j.direction_index, vectors = directions_.vectors.size(), angles = directions_.angles.size();
  if (k < vectors)
    j.direction = directions_.vectors[k];
  else if (k < vectors + angles)
    j.direction = direction_at_angle(model_, j.start, directions_.angles[k - vectors]);
  else
    j.direction = direction_at_angle(model_, j.start, 360.0 * double(k - vectors - angles) / double(directions_.evenly));
  const Vec3& n = normals_[j.seed];
  j.direction = normalize(j.direction - dot(j.direction, n) * n);
  return j;
}

std::optional<NormalDirection> JobGrid::normal_direction() const {
  for (std::size_t i = 0; i < starts_.size(); ++i) {
    const Vec3& n = normals_[i];
    for (std::size_t k = 0; k < directions_.vectors.size(); ++k) {
      const Vec3& d = directions_.vectors[k];
      if (!(norm(d - dot(d, n) * n) > kParallelTolerance * norm(d))) return NormalDirection{i, k};
    }
  }
  return std::nullopt;
}

}  // namespace geotrace
