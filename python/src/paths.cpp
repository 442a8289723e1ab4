#include "paths.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <sys/mman.h>

#include <algorithm>
#include <cstring>
#include <cstdlib>
#include <new>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "geotrace/engine/names.h"

namespace geotrace::python {

namespace {

// A slab of jobs is sized to take about this long, so that Ctrl-C is answered within a fraction
// of a second and the pipeline's start and drain (a few chunks) stay a small share of a slab.
constexpr double kSlabSeconds = 0.2;
constexpr std::size_t kFirstSlab = 64, kMaxSlab = std::size_t(1) << 20;

// Memory for a column: malloc'd while small, then an anonymous mapping that grows by mremap
// (pages move, nothing is copied) and asks for transparent huge pages, so that the batch's points
// are faulted in 2 MB at a time instead of 4 KB. On the sphere workload (170 MB of point columns)
// a std::vector's copy-on-growth and 4 KB page faults took a fifth of the batch's CPU time (perf:
// memmove 10%, page faults 11%, the faults costly under this VM's paravirtualised MMU).
class Block {
 public:
  static constexpr std::size_t mapped_from = std::size_t(4) << 20;  // below: malloc, cheap for small batches

  Block() = default;
  Block(const Block&) = delete;
  Block& operator=(const Block&) = delete;
  ~Block() { release(data_, bytes_); }

  void* data() const noexcept { return data_; }
  // At least `bytes` of room, the contents kept.
  void reserve(std::size_t bytes) {
    if (bytes <= bytes_) return;
    const std::size_t want = std::max({bytes, 2 * bytes_, std::size_t(4096)});
    if (want < mapped_from) {
      void* p = std::realloc(data_, want);
      if (!p) throw std::bad_alloc();
      data_ = p;
    } else {
      const std::size_t size = (want + huge - 1) / huge * huge;
      void* p = bytes_ >= mapped_from ? ::mremap(data_, bytes_, size, MREMAP_MAYMOVE)
                                      : ::mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
      if (p == MAP_FAILED) throw std::bad_alloc();
      ::madvise(p, size, MADV_HUGEPAGE);  // a hint: without THP the pages are simply 4 KB
      if (bytes_ < mapped_from && data_) {
        std::memcpy(p, data_, bytes_);
        std::free(data_);
      }
      data_ = p;
      return void(bytes_ = size);
    }
    bytes_ = want;
  }
  // Gives the memory to a numpy array of `shape`, which frees it; the block is left empty.
  py::array hand_over(const py::dtype& dtype, std::vector<py::ssize_t> shape) {
    struct Owned {
      void* data;
      std::size_t bytes;
    };
    if (!data_) reserve(1);
    auto* owned = new Owned{data_, bytes_};
    data_ = nullptr;
    bytes_ = 0;
    py::capsule owner(owned, [](void* p) {
      const auto* o = static_cast<Owned*>(p);
      release(o->data, o->bytes);
      delete o;
    });
    return py::array(dtype, std::move(shape), owned->data, owner);
  }

 private:
  static constexpr std::size_t huge = std::size_t(2) << 20;
  static void release(void* data, std::size_t bytes) noexcept {
    if (bytes >= mapped_from) ::munmap(data, bytes);
    else std::free(data);
  }
  void* data_ = nullptr;
  std::size_t bytes_ = 0;
};

// A column of values of type T in a Block.
template <class T>
class Column {
 public:
  T* extend(std::size_t n) {  // room for n more values, returned for writing
    block_.reserve((size_ + n) * sizeof(T));
    T* at = static_cast<T*>(block_.data()) + size_;
    size_ += n;
    return at;
  }
  void push_back(const T& v) { *extend(1) = v; }
  std::size_t size() const noexcept { return size_; }
  // The values as a numpy array of `shape` that owns them; the column is left empty.
  py::array release(std::vector<py::ssize_t> shape, const py::dtype& dtype = py::dtype::of<T>()) {
    size_ = 0;
    return block_.hand_over(dtype, std::move(shape));
  }

 private:
  Block block_;
  std::size_t size_ = 0;
};

// The columns, filled in job order by the batch's serial stage.
struct Columns {
  Column<double> points, surface_points, bary, tangents, direction_xyz, length, start_tangent, start_normal,
      end_tangent, end_normal, end_surface_bary, length_mesh, length_surface;
  Column<std::int64_t> faces, offsets, seed, direction, end_surface_face, steps, fallback_steps;
  Column<bool> crossing;
  Column<std::uint8_t> termination;
  std::vector<std::string> message;
  double default_length;  // a job's length when its own is 0 (BatchJob::length)
  bool with_tangents;

  explicit Columns(const TraceOptions& options) : default_length(options.length), with_tangents(options.tangents) {
    offsets.push_back(0);
  }

  static void put(double* to, const Vec3& v) { to[0] = v.x, to[1] = v.y, to[2] = v.z; }

  void add(const BatchJob& job, const GeodesicPath& path) {
    const std::size_t n = path.points.size();
    double *xyz = points.extend(3 * n), *surface = surface_points.extend(3 * n), *b = bary.extend(3 * n);
    std::int64_t* face = faces.extend(n);
    bool* cross = crossing.extend(n);
    for (std::size_t i = 0; i < n; ++i) {
      const PathPoint& q = path.points[i];
      for (std::size_t k = 0; k < 3; ++k) {
        xyz[3 * i + k] = q.xyz[int(k)];
        surface[3 * i + k] = q.surface_xyz[int(k)];
        b[3 * i + k] = q.point.bary[k];
      }
      face[i] = std::int64_t(q.point.face.idx());
      cross[i] = q.crossing;
    }
    if (with_tangents) {
      if (path.tangents.size() != n) throw std::logic_error("a path without one tangent per point");
      double* t = tangents.extend(3 * n);
      for (std::size_t i = 0; i < n; ++i) put(t + 3 * i, path.tangents[i]);
    }
    offsets.push_back(std::int64_t(faces.size()));
    seed.push_back(std::int64_t(job.seed));
    direction.push_back(std::int64_t(job.direction_index));
    put(direction_xyz.extend(3), job.direction);
    length.push_back(job.length != 0.0 ? job.length : default_length);
    put(start_tangent.extend(3), path.start_tangent);
    put(start_normal.extend(3), path.start_normal);
    put(end_tangent.extend(3), path.end_tangent);
    put(end_normal.extend(3), path.end_normal);
    end_surface_face.push_back(std::int64_t(path.end_surface_point.face.idx()));
    double* e = end_surface_bary.extend(3);
    for (std::size_t k = 0; k < 3; ++k) e[k] = path.end_surface_point.bary[k];
    termination.push_back(std::uint8_t(path.termination));
    length_mesh.push_back(path.length_mesh);
    length_surface.push_back(path.length_surface);
    steps.push_back(std::int64_t(path.steps));
    fallback_steps.push_back(std::int64_t(path.fallback_steps));
    message.push_back(path.message);
  }
};

py::dict arrays_of(Columns& c) {
  const auto points = py::ssize_t(c.faces.size()), paths = py::ssize_t(c.seed.size());
  py::dict d;
  d["points"] = c.points.release({points, 3});
  d["surface_points"] = c.surface_points.release({points, 3});
  d["faces"] = c.faces.release({points});
  d["bary"] = c.bary.release({points, 3});
  d["crossing"] = c.crossing.release({points}, py::dtype("bool"));
  if (c.with_tangents) d["tangents"] = c.tangents.release({points, 3});
  d["offsets"] = c.offsets.release({paths + 1});
  d["seed"] = c.seed.release({paths});
  d["direction"] = c.direction.release({paths});
  d["direction_xyz"] = c.direction_xyz.release({paths, 3});
  d["path_length"] = c.length.release({paths});
  d["start_tangent"] = c.start_tangent.release({paths, 3});
  d["start_normal"] = c.start_normal.release({paths, 3});
  d["end_tangent"] = c.end_tangent.release({paths, 3});
  d["end_normal"] = c.end_normal.release({paths, 3});
  d["end_surface_face"] = c.end_surface_face.release({paths});
  d["end_surface_bary"] = c.end_surface_bary.release({paths, 3});
  d["termination_code"] = c.termination.release({paths});
  d["length_mesh"] = c.length_mesh.release({paths});
  d["length_surface"] = c.length_surface.release({paths});
  d["steps"] = c.steps.release({paths});
  d["fallback_steps"] = c.fallback_steps.release({paths});
  d["message"] = py::cast(c.message);
  std::vector<std::string> names;
  for (const auto& e : EnumTable<Termination>::entries) {
    if (std::size_t(e.value) != names.size()) throw std::logic_error("Termination codes are not 0, 1, 2, ...");
    names.emplace_back(e.name);
  }
  d["termination_names"] = py::cast(names);
  return d;
}

// The next slab's size from how long the last one took.
std::size_t next_slab(std::size_t slab, double seconds) {
  const double wanted = seconds > 0.0 ? double(slab) * kSlabSeconds / seconds : double(kMaxSlab);
  return std::clamp(std::size_t(std::min(wanted, double(2 * slab))), kFirstSlab, kMaxSlab);
}

}  // namespace

py::dict trace_to_arrays(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                         const BatchOptions& options) {
  Columns columns(options.trace);
  std::size_t slab = kFirstSlab;
  for (std::size_t first = 0; first < count;) {
    const std::size_t n = std::min(slab, count - first);
    const auto start = std::chrono::steady_clock::now();
    {
      py::gil_scoped_release free;
      trace_batch(
          model, n, [&](std::size_t i) { return job(first + i); }, options,
          [&](std::size_t, const BatchJob& j, GeodesicPath&& path) { columns.add(j, path); });
    }
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    first += n;
    slab = next_slab(slab, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return arrays_of(columns);
}

}  // namespace geotrace::python
