// The jobs of a batch made from seeds and directions: every seed with every direction, each
// direction a unit tangent of M-hat at its seed. And seeds drawn at random among the vertices.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "geotrace/engine/batch.h"
#include "geotrace/engine/model.h"

namespace geotrace {

// `count` distinct vertices that faces use, drawn reproducibly from `rng_seed`: a partial
// Fisher-Yates shuffle of the used vertices in index order, driven by std::mt19937_64 (whose
// output the C++ standard fixes, so every platform draws the same vertices). Throws OptionError
// (option "count") when the mesh has fewer used vertices than `count`.
std::vector<std::uint32_t> random_vertices(const HalfedgeMesh& mesh, std::size_t count, std::uint64_t rng_seed);

// `v` scaled so that its largest component is +-1, so that huge or tiny direction vectors neither
// overflow nor underflow when projected; nullopt for the zero vector (or one that is not finite).
std::optional<Vec3> scaled_direction(const Vec3& v);

// A start direction at `start` as JobGrid makes it of a vector: `v` projected into the tangent
// plane of M-hat there and normalised; nullopt when nothing tangent is left (v zero, not finite,
// or parallel to the normal: its tangent part shorter than 1e-9 of its length, where trace()
// would refuse it). For jobs that pair each start with its own direction (geotrace trace --jobs):
// with BatchJob::length for their own lengths, a vector of BatchJob is such a batch. Pass huge or
// tiny vectors through scaled_direction() first, as JobGrid's callers do.
std::optional<Vec3> tangent_direction(const Model& model, const SurfacePoint& start, const Vec3& v);

// The directions traced from every seed, in this order: the vectors, the angles, then `evenly`
// angles 360 k / evenly degrees (k = 0 .. evenly - 1).
struct DirectionSet {
  std::vector<Vec3> vectors;   // 3D vectors, projected into the tangent plane at each seed
  std::vector<double> angles;  // degrees, as direction_at_angle() measures them
  std::size_t evenly = 0;

  std::size_t size() const noexcept { return vectors.size() + angles.size() + evenly; }
};

// A vector of a DirectionSet that has no tangent part at a seed: parallel to M-hat's normal there.
struct NormalDirection {
  std::size_t seed = 0, vector = 0;  // indices into the starts and DirectionSet::vectors
};

// The jobs of a batch: seed-major, job i the seed i / n with direction i % n of the n in the set.
// A job's direction is its vector (or direction_at_angle() at its angle) projected into the
// tangent plane of M-hat at its seed and normalised. The M-hat normals at the seeds are computed
// once, here.
class JobGrid {
 public:
  JobGrid(const Model& model, std::vector<SurfacePoint> starts, DirectionSet directions);

  std::size_t size() const noexcept { return starts_.size() * directions_.size(); }
  BatchJob operator()(std::size_t i) const;  // job i, as trace_batch() asks for it

  // The first (seed, vector) pair, seed-major, whose vector is parallel to the normal at the seed
  // (its tangent part shorter than 1e-9 of its length, where trace() would refuse it), so that a
  // caller can refuse the batch before anything is traced. Angles are tangent by construction.
  std::optional<NormalDirection> normal_direction() const;

 private:
  const Model& model_;
  std::vector<SurfacePoint> starts_;
  std::vector<Vec3> normals_;  // M-hat's unit normal at each start
  DirectionSet directions_;
};

}  // namespace geotrace
