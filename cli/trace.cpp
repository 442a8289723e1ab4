// `geotrace trace`: geodesics from seeds in given directions, written as they are traced.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <span>
#include <sstream>
#include <string_view>
#include <utility>

#include "command.h"
#include "geotrace/engine/batch.h"
#include "geotrace/engine/directions.h"
#include "geotrace/engine/names.h"
#include "geotrace/engine/seed.h"
#include "geotrace/formats/atomic_file.h"
#include "geotrace/formats/npy_writer.h"
#include "geotrace/formats/path_writer.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/render/render.h"
#include "mpi_job.h"
#include "mpi_trace.h"
#include "options.h"
#include "progress.h"
#include "seeds.h"

namespace geotrace::cli {

namespace {

// --adaptive's step when --step is not given: the fixed default of the library (TraceOptions).
constexpr const char* kAdaptiveDefaultStep = "0.0625h";
// A --jobs direction written as an angle: "angle:DEG".
constexpr std::string_view kAnglePrefix = "angle:";

// One line of a --jobs file as written: its seed, its direction (a vector or an angle) and its
// length if it gives one.
struct JobLine {
  Seed seed;
  std::optional<Vec3> vector;  // X,Y,Z, scaled as --dir's (scaled_direction); else
  double angle = 0.0;          // angle:DEG, degrees as direction_at_angle() measures them
  std::optional<double> length;
};

// The fields of a jobs line, SEED DIRECTION [LENGTH]; throws InputError naming the field at fault.
// `default_length`: --length was given, so LENGTH may be left out.
JobLine parse_job_line(const std::vector<std::string>& fields, bool default_length) {
  if (fields.size() < 2) throw InputError("no DIRECTION after the seed (expected SEED DIRECTION [LENGTH])");
  if (fields.size() > 3)
    throw InputError(std::to_string(fields.size()) + " fields, expected SEED DIRECTION [LENGTH]");
  JobLine job;
  job.seed = parse_seed(fields[0]);
  const std::string& direction = fields[1];
  if (direction.starts_with(kAnglePrefix)) {
    const std::optional<Quantity> degrees = parse_quantity(direction.substr(kAnglePrefix.size()), {});
    if (!degrees) throw InputError("direction '" + direction + "': expected angle:DEG, DEG a finite number of degrees");
    job.angle = degrees->value;
  } else {
    try {
      job.vector = scaled_direction(parse_vector(direction, "direction"));
    } catch (const InputError&) {
      throw InputError("direction '" + direction + "': expected X,Y,Z (three finite numbers) or angle:DEG");
    }
    if (!job.vector) throw InputError("direction '" + direction + "': the direction is zero");
  }
  if (fields.size() == 3) {
    const std::optional<Quantity> length = parse_quantity(fields[2], {});
    if (!length || !(length->value > 0.0))
      throw InputError("length '" + fields[2] + "': expected a positive finite number");
    job.length = length->value;
  } else if (!default_length) {
    throw InputError("no LENGTH, and no --length to default to");
  }
  return job;
}

// The job of a line on the mesh: the seed resolved, the direction made as JobGrid makes it
// (tangent_direction), the length (the line's, else `length`, --length's) checked as --length's.
BatchJob resolve_job(const Model& model, const BatchOptions& options, const JobLine& line, double length,
                     std::size_t index) {
  const SurfacePoint start = resolve_seed(model, line.seed);
  const Vec3 v = line.vector ? *line.vector : direction_at_angle(model, start, line.angle);
  const std::optional<Vec3> direction = tangent_direction(model, start, v);
  if (!direction)
    throw InputError("seed '" + line.seed.text + "': the direction is parallel to the surface normal there");
  const double own = line.length.value_or(length);
  check_trace_length(model, options.method, options.trace, own);
  return BatchJob{start, *direction, index, index, own};
}

// Paired jobs (--jobs), one path per line: SEED DIRECTION [LENGTH], whitespace-separated, '#'
// starting a comment; job i, of the i-th line that is not blank or a comment, is labelled seed i
// and direction i. Every line is checked, its errors naming the file and line, before anything
// is traced. `length`: --length, when given, for the lines without a LENGTH. The jobs are held
// (80 bytes each): every line must be read before the first path is written.
std::vector<BatchJob> read_jobs_file(const std::string& path, const Model& model, const BatchOptions& options,
                                     std::optional<double> length) {
  std::vector<BatchJob> jobs;
  for_each_line(path, "jobs", [&](const std::string& text, std::size_t index) {
    std::istringstream words(text);
    std::vector<std::string> fields;
    for (std::string word; words >> word;) fields.push_back(std::move(word));
    const JobLine line = parse_job_line(fields, length.has_value());
    jobs.push_back(resolve_job(model, options, line, length.value_or(0.0), index));
  });
  return jobs;
}

// Where each traced path goes: the points (a text file or an npy folder), the summary, the
// picture's polylines (thinned at once, so a picture of many paths never holds their full
// polylines), the progress bar. Paths are formatted to bytes on every thread (format); the
// serial, in-order half only writes the bytes, thins the polylines and moves the bar (write), so
// the CLI scales like the library. Thinning stays serial: with --render it took 2% of the CPU
// samples of a 2-thread run of the sphere workload (perf), far from making the serial stage the
// bottleneck.
class PathSinks {
 public:
  struct Targets {
    std::ostream* points = nullptr;  // json, csv or obj text
    NpyWriter* arrays = nullptr;     // or npy
    std::ostream* summary = nullptr;
  };

  // drawn: with --render, the polylines of the paths of seeds below drawn_seeds (0: all).
  PathSinks(Targets to, OutputFormat format, const OutputInfo& info, std::vector<RenderPath>* drawn,
            std::size_t drawn_seeds, double draw_tolerance, Progress& progress)
      : to_(to), formatter_(format == OutputFormat::npy ? OutputFormat::json : format, info),
        summary_slot_(to.arrays ? to.arrays->buffers() : 1), drawn_(drawn), drawn_seeds_(drawn_seeds),
        draw_tolerance_(draw_tolerance), progress_(progress) {
    if (to_.points) *to_.points << formatter_.head();
    if (to_.summary) *to_.summary << SummaryFormatter::head();
  }

  BatchOutput output() {
    BatchOutput output;
    output.buffers = summary_slot_ + 1;
    output.format = [this](const BatchPosition& at, const BatchJob& j, const GeodesicPath& path,
                           std::span<std::string> bytes) { format(at, j, path, bytes); };
    output.write = [this](BatchChunk& chunk) { write(chunk); };
    return output;
  }

  void finish() {
    if (to_.points) *to_.points << formatter_.tail();
    if (to_.arrays) to_.arrays->finish();
  }

 private:
  void format(const BatchPosition& at, const BatchJob& j, const GeodesicPath& path, std::span<std::string> bytes) const {
    if (to_.points) formatter_.append(bytes[0], at, j, path);
    if (to_.arrays) to_.arrays->format(bytes.first(summary_slot_), at, j, path);
    if (to_.summary) SummaryFormatter::append(bytes[summary_slot_], j, path);
  }

  void write(BatchChunk& chunk) {
    const auto put = [](std::ostream& out, const std::string& bytes) {
      out.write(bytes.data(), std::streamsize(bytes.size()));
    };
    if (to_.points) put(*to_.points, chunk.bytes[0]);
    if (to_.arrays) to_.arrays->write(chunk.bytes.first(summary_slot_));
    if (to_.summary) put(*to_.summary, chunk.bytes[summary_slot_]);
    if (drawn_)
      for (std::size_t i = 0; i < chunk.paths.size(); ++i) {
        if (drawn_seeds_ > 0 && chunk.jobs[i].seed >= drawn_seeds_) continue;
        RenderPath& p = drawn_->emplace_back(RenderPath{{}, chunk.jobs[i].seed, chunk.jobs[i].direction_index, 0});
        p.points.reserve(chunk.paths[i].points.size());
        for (const PathPoint& q : chunk.paths[i].points) p.points.push_back(q.xyz);
        simplify_polyline(p.points, draw_tolerance_);
      }
    if ((to_.points && !*to_.points) || (to_.summary && !*to_.summary)) throw InputError("write failed");
    progress_.update(chunk.first + chunk.paths.size());
  }

  Targets to_;
  PathFormatter formatter_;   // the text formats' (unused for npy)
  std::size_t summary_slot_;  // the summary's buffer, after the points'
  std::vector<RenderPath>* drawn_;
  std::size_t drawn_seeds_;
  double draw_tolerance_;
  Progress& progress_;
};

class TraceCommand : public Command {
 public:
  CLI::App& add_to(CLI::App& app) override {
    CLI::App* trace = app.add_subcommand("trace", "Trace geodesics from seeds in given directions");
    mesh_.add_to(*trace);
    add_seed_options(*trace);
    trace->add_option("--threads", threads_, "Threads (default: all cores)")->check(CLI::Range(1, 65536));
    trace->add_option("--summary", summary_,
                      "CSV file with one row per path (seed, direction, termination, lengths, end point, end tangent "
                      "and normal, the end as a start point)");
    trace->add_flag("--tangents", tangents_,
                    "Also write the unit tangent at every point (JSON \"tangent\", CSV tx,ty,tz, npy tangents.npy)");
    trace->add_flag("--no-progress", no_progress_, "No progress bar on stderr");
    trace->add_flag("--quiet", quiet_, "Nothing on stderr but errors");
    add_direction_options(*trace);
    add_output_options(*trace);
    jobs_option_->excludes("--seed", "--seeds", "--random-seeds", "--dir", "--angle", "--directions");
    return *trace;
  }

  void run() const override;
  std::string usage_problem() const override;

  std::string flag(const std::string& option) const override {
    return option == "count" ? "--random-seeds" : render_flag(option, "--render-");
  }

 private:
  void add_seed_options(CLI::App& trace);
  void add_direction_options(CLI::App& trace);
  void add_output_options(CLI::App& trace);
  DirectionSet given_directions() const;
  OutputFormat output_format() const;
  std::optional<RenderOptions> picture() const;
  BatchOptions batch_options(Method method) const;
  bool length_given() const { return length_option_->count() > 0; }
  void write(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
             const BatchOptions& options, OutputFormat format, const std::optional<RenderOptions>& drawing) const;

  MeshArguments mesh_;
  SeedArguments seeds_;
  std::string jobs_file_;
  CLI::Option* jobs_option_ = nullptr;
  std::vector<std::string> dirs_;
  std::vector<double> angles_;
  int directions_ = 0;
  double length_ = 0.0;
  CLI::Option* length_option_ = nullptr;
  // The default: automatic steps, or h/16 with --adaptive (which sets its own steps' lengths).
  std::string step_ = "auto";
  bool step_given() const { return step_option_ && step_option_->count() > 0; }
  CLI::Option* step_option_ = nullptr;
  std::string tolerance_ = default_tolerance_text();
  bool adaptive_ = false;
  std::string method_ = "png1";
  std::string projection_ = "normal";
  std::string out_, format_, summary_;
  int threads_ = 0;
  bool no_progress_ = false, quiet_ = false, tangents_ = false;
  std::string render_, render_color_by_ = "direction", render_tube_radius_ = "1.5px", render_view_;
  int render_width_ = 1200, render_height_ = 800, render_samples_ = 4, render_seeds_ = 0;
};

void TraceCommand::add_seed_options(CLI::App& trace) {
  seeds_.add_to(trace);
  jobs_option_ = trace.add_option("--jobs", jobs_file_,
                                  "File of paired jobs instead of seeds and directions, one path per line: SEED "
                                  "DIRECTION [LENGTH], DIRECTION X,Y,Z or angle:DEG, LENGTH by default --length ('#' "
                                  "comments)");
}

void TraceCommand::add_direction_options(CLI::App& trace) {
  trace.add_option("--dir", dirs_, "Direction X,Y,Z, projected into the tangent plane (repeatable)");
  trace.add_option("--angle", angles_, "Direction as an angle in degrees from the reference direction (repeatable)");
  trace.add_option("--directions", directions_, "N evenly spaced directions per seed")->check(CLI::Range(1, 1000000000));
  // Required, but with --jobs only when a line gives no LENGTH: usage_problem() and read_jobs_file() say so.
  length_option_ =
      trace.add_option("--length", length_, "Arc length L of every path (required; with --jobs, of the lines without LENGTH)");
  step_option_ = trace.add_option("--step", step_,
                   "Step: auto (error-controlled; 0.0625h with --adaptive), a multiple of the mean edge length h "
                   "(0.0625h) or absolute")
      ->capture_default_str();
  trace.add_option("--tolerance", tolerance_, "--step auto: local error bound of a step, a multiple of h or absolute")
      ->capture_default_str();
  trace.add_flag("--adaptive", adaptive_, "Adapt the step to the change of the normal (seed paper 6.3)");
  trace.add_option("--method", method_, "png1 (smooth surface, RK4) or straightest (flat mesh baseline)")
      ->capture_default_str()
      ->check(is_name_of<Method>());
  trace.add_option("--projection", projection_,
                   "png1: map surface points onto the mesh along the normal, or parametric (same face coordinates)")
      ->capture_default_str()
      ->check(is_name_of<Projection>());
}

void TraceCommand::add_output_options(CLI::App& trace) {
  trace.add_option("--out", out_, "Output file, or folder for --format npy (default: standard output)");
  trace.add_option("--format", format_,
                   "json, csv, obj, or npy: a folder of NumPy arrays named by --out (default: from --out's extension, "
                   "else json)")
      ->check(is_name_of<OutputFormat>());
  trace.add_option("--render", render_, "Also draw the paths on the mesh into this PNG (automatic camera)");
  trace.add_option("--render-width", render_width_, "--render: image width in pixels")->capture_default_str();
  trace.add_option("--render-height", render_height_, "--render: image height in pixels")->capture_default_str();
  trace.add_option("--render-samples", render_samples_, "--render: samples per pixel, a square number")
      ->capture_default_str();
  trace.add_option("--render-color-by", render_color_by_, "--render: a hue per direction or per seed")
      ->capture_default_str()
      ->check(CLI::IsMember(names_of({ColorBy::direction, ColorBy::seed})));
  trace.add_option("--render-view", render_view_, "--render: automatic camera looking from direction X,Y,Z");
  trace.add_option("--render-seeds", render_seeds_,
                   "--render: draw only the paths of the first K seeds (every path is still written; 0: draw all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  trace.add_option("--render-tube-radius", render_tube_radius_,
                   "--render: path radius, absolute, a multiple of h (0.2h) or pixels (1.5px)")
      ->capture_default_str();
}


DirectionSet TraceCommand::given_directions() const {
  const int kinds = (dirs_.empty() ? 0 : 1) + (angles_.empty() ? 0 : 1) + (directions_ > 0 ? 1 : 0);
  if (kinds != 1) throw InputError("give exactly one of --dir, --angle or --directions");
  DirectionSet set;
  for (const std::string& d : dirs_) {
    const std::optional<Vec3> v = scaled_direction(parse_vector(d, "--dir"));
    if (!v) throw InputError("--dir '" + d + "': the direction is zero");
    set.vectors.push_back(*v);
  }
  for (double angle : angles_)
    if (!std::isfinite(angle)) throw InputError("--angle must be finite");
  set.angles = angles_;
  set.evenly = std::size_t(std::max(directions_, 0));
  return set;
}

OutputFormat TraceCommand::output_format() const {
  const OutputFormat format =
      !format_.empty() ? parse_output_format(format_) : out_.empty() ? OutputFormat::json : format_from_path(out_);
  if (format != OutputFormat::npy) return format;
  // npy is a folder: --out names it, and a name with a text format's extension is a slip.
  if (out_.empty()) throw InputError("--format npy writes a folder of arrays: name it with --out");
  const std::string ext = std::filesystem::path(out_).extension().string();
  if (!ext.empty() && parse_enum<OutputFormat>(ext.substr(1)) && ext != ".npy")
    throw InputError("--format npy writes a folder, but --out '" + out_ + "' names a " + ext + " file");
  return format;
}

// --render's picture, checked before anything is traced.
std::optional<RenderOptions> TraceCommand::picture() const {
  if (render_.empty()) return std::nullopt;
  RenderOptions picture;
  picture.width = render_width_;
  picture.height = render_height_;
  picture.samples = render_samples_;
  picture.threads = threads_;
  picture.color_by = parse_enum<ColorBy>(render_color_by_).value();
  picture.groups = {PathStyle{.radius = parse_tube_radius(render_tube_radius_)}};
  if (!render_view_.empty()) picture.view = parse_vector(render_view_, "--render-view");
  validate_render_options(picture);
  check_image_path(render_);
  return picture;
}

std::string TraceCommand::usage_problem() const {
  if (jobs_file_.empty() && !length_given()) return "--length is required";
  // Under MPI every rank traces paths that rank 0 would have to gather again to draw them.
  if (mpi::active() && !render_.empty()) return "--render is not available under mpirun: trace, then geotrace render --paths";
  return {};
}

BatchOptions TraceCommand::batch_options(Method method) const {
  BatchOptions options;
  options.method = method;
  options.threads = threads_;
  options.trace.length = length_;
  set_step(options.trace, adaptive_ && !step_given() ? kAdaptiveDefaultStep : step_, tolerance_);
  options.trace.adaptive = adaptive_;
  options.trace.projection = parse_enum<Projection>(projection_).value();
  options.trace.tangents = tangents_;
  return options;
}

void TraceCommand::run() const {
  const bool paired = !jobs_file_.empty();  // --jobs, which excludes the seed and direction options
  std::vector<Seed> seeds = paired ? std::vector<Seed>{} : seeds_.given(false);
  const DirectionSet directions = paired ? DirectionSet{} : given_directions();
  if (length_given() && (!(length_ > 0.0) || !std::isfinite(length_)))
    throw InputError("--length must be a positive finite number");
  const OutputFormat format = output_format();
  const Method method = parse_enum<Method>(method_).value();
  const std::optional<RenderOptions> drawing = picture();

  const Model model = mesh_.load();
  BatchOptions options = batch_options(method);
  if (paired) {
    const std::vector<BatchJob> jobs =
        read_jobs_file(jobs_file_, model, options, length_given() ? std::optional(length_) : std::nullopt);
    // Without --length every job has a length of its own (BatchJob::length); the options' length
    // is then only what check_trace_options needs to check the rest.
    if (!length_given()) options.trace.length = jobs.front().length;
    check_trace_options(model, method, options.trace);  // before anything is written
    return write(model, jobs.size(), [&](std::size_t i) { return jobs[i]; }, options, format, drawing);
  }
  check_trace_options(model, method, options.trace);  // before anything is written
  const JobGrid jobs(model, seeds_.resolve(model, seeds), directions);
  if (const std::optional<NormalDirection> parallel = jobs.normal_direction())
    throw InputError("seed '" + seeds[parallel->seed].text + "': the direction is parallel to the surface normal there");
  write(model, jobs.size(), [&](std::size_t i) { return jobs(i); }, options, format, drawing);
}

void TraceCommand::write(const Model& model, std::size_t count, const std::function<BatchJob(std::size_t)>& job,
                         const BatchOptions& options, OutputFormat format,
                         const std::optional<RenderOptions>& drawing) const {
  OutputInfo info{model.path(), to_string(options.method), std::nullopt,
                  options.trace.step.length(model.mean_edge_length()), options.method == Method::png1};
  if (length_given()) info.length = options.trace.length;  // else --jobs lines with lengths of their own
  if (options.method == Method::png1 && options.trace.control == StepControl::automatic)
    info.tolerance = options.trace.tolerance.length(model.mean_edge_length());
  info.with_tangents = options.trace.tangents;
  Progress progress(count, mpi::is_root() && !quiet_ && !no_progress_ && ::isatty(STDERR_FILENO));
  const bool points_out = !out_.empty() || summary_.empty();
  if (mpi::active()) {  // every rank writes its own paths (mpi_trace.h)
    mpi::remove_temporaries_on_failure({out_, summary_});
    return trace_sharded(model, count, job, options,
                         {format, points_out, !summary_.empty(), info, out_, summary_, &progress});
  }
  std::vector<RenderPath> drawn;  // with --render: each path's polyline, thinned as it comes
  const double tolerance = drawing ? polyline_tolerance(model, *drawing) : 0.0;
  std::optional<NpyWriter> arrays;  // made before tracing: a bad --out fails at once
  if (format == OutputFormat::npy) arrays.emplace(out_, info);
  const auto trace_into = [&](std::ostream* points, std::ostream* summary) {
    PathSinks sinks({points, arrays ? &*arrays : nullptr, summary}, format, info, drawing ? &drawn : nullptr,
                    std::size_t(render_seeds_), tolerance,
                    progress);
    trace_batch(model, count, job, options, sinks.output());
    sinks.finish();
  };
  const bool text_out = !out_.empty() && !arrays;
  std::ostream* console = out_.empty() && summary_.empty() && render_.empty() ? &std::cout : nullptr;
  if (!text_out && summary_.empty())
    trace_into(console, nullptr);
  else if (summary_.empty())
    write_file_atomically(out_, [&](std::ostream& o) { trace_into(&o, nullptr); });
  else if (!text_out)
    write_file_atomically(summary_, [&](std::ostream& s) { trace_into(nullptr, &s); });
  else
    write_file_atomically(out_, [&](std::ostream& o) {
      write_file_atomically(summary_, [&](std::ostream& s) { trace_into(&o, &s); });
    });
  if (drawing) write_png(render_, render(model, drawn, *drawing));
}

}  // namespace

std::unique_ptr<Command> make_trace_command() { return std::make_unique<TraceCommand>(); }

}  // namespace geotrace::cli
