// The trace outputs at scale: byte-identical files for any thread count in every format, the npy
// folder read back (a small NPY 1.0 reader, no numpy) against the CSV and JSON, the batch
// engine's output seam, the writers' number formatting, and the npy folder's error paths.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <numeric>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "geotrace/engine/batch.h"
#include "geotrace/engine/seed.h"
#include "geotrace/formats/npy_writer.h"
#include "geotrace/formats/path_writer.h"
#include "geotrace/mesh/generators.h"
#include "support.h"

using namespace geotrace;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A small workload with chunks of several paths on every thread count (240 paths: chunk size
// clamp(240 / (threads x 64), 1, 16) is 3, 1 and 1 on 1, 2 and 3 threads).
const std::string kTrace =
    "trace icosphere:2 --random-seeds 20 --rng-seed 3 --directions 12 --length 0.8 --step 0.25h --quiet";

// One .npy file (format 1.0, little-endian, C order), parsed by the book: magic, version, header
// length, the header dict, the data.
struct NpyArray {
  std::string descr;
  std::vector<std::size_t> shape;
  std::string data;

  std::size_t rows() const { return shape.at(0); }
  template <class T>
  T at(std::size_t i) const {
    REQUIRE((i + 1) * sizeof(T) <= data.size());
    T v;
    std::memcpy(&v, data.data() + i * sizeof(T), sizeof(T));
    return v;
  }
};

NpyArray read_npy(const fs::path& path) {
  CAPTURE(path.string());
  const std::string bytes = slurp(path);
  REQUIRE(bytes.size() >= 10);
  REQUIRE(bytes.substr(0, 8) == std::string("\x93NUMPY\x01\x00", 8));
  const std::size_t header_len = std::size_t(std::uint8_t(bytes[8])) | std::size_t(std::uint8_t(bytes[9])) << 8;
  CHECK((10 + header_len) % 64 == 0);  // NPY 1.0 pads the header so the data are aligned
  const std::string header = bytes.substr(10, header_len);
  REQUIRE(header.back() == '\n');
  NpyArray a;
  const auto value = [&](const std::string& key) {
    const std::size_t k = header.find("'" + key + "': ");
    REQUIRE(k != std::string::npos);
    return k + key.size() + 4;
  };
  const std::size_t d = value("descr") + 1;
  a.descr = header.substr(d, header.find('\'', d) - d);
  CHECK(header.substr(value("fortran_order"), 5) == "False");
  std::istringstream dims(header.substr(value("shape") + 1, header.find(')') - value("shape") - 1));
  for (std::string dim; std::getline(dims, dim, ',');)
    if (dim.find_first_not_of(' ') != std::string::npos) a.shape.push_back(std::stoull(dim));
  a.data = bytes.substr(10 + header_len);
  std::size_t items = 1;
  for (std::size_t s : a.shape) items *= s;
  const std::map<std::string, std::size_t> item_bytes{{"<f8", 8}, {"<i8", 8}, {"<u4", 4}, {"|u1", 1}, {"|b1", 1}};
  REQUIRE(item_bytes.count(a.descr) == 1);
  CHECK(a.data.size() == items * item_bytes.at(a.descr));
  return a;
}

std::map<std::string, NpyArray> read_npy_folder(const fs::path& dir) {
  std::map<std::string, NpyArray> arrays;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".npy") arrays[e.path().stem().string()] = read_npy(e.path());
  return arrays;
}

// Every file of a folder, by name.
std::map<std::string, std::string> folder_files(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files[e.path().filename().string()] = slurp(e.path());
  return files;
}

std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string>& row = rows.emplace_back();
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) row.push_back(cell);
  }
  return rows;
}

}  // namespace

TEST_CASE("geotrace trace writes byte-identical json, csv, obj, summaries and npy folders on 1, 2 and 3 threads") {
  const std::string dir = test::temp_dir();
  for (const char* format : {"json", "csv", "obj"}) {
    const std::string name = format;
    CAPTURE(name);
    std::string first, first_summary;
    for (int threads : {1, 2, 3}) {
      const std::string out = dir + "/paths." + format, summary = dir + "/summary.csv";
      const test::CommandResult r = test::run_geotrace(kTrace + " --threads " + std::to_string(threads) + " --out " + out +
                                                       " --summary " + summary);
      REQUIRE(r.exit_code == 0);  // (more threads than cores: oneTBB may warn on stderr)
      if (threads == 1) {
        first = slurp(out);
        first_summary = slurp(summary);
        CHECK(first.size() > 100000);  // enough chunks to interleave
      } else {
        CHECK(slurp(out) == first);
        CHECK(slurp(summary) == first_summary);
      }
    }
  }
  std::map<std::string, std::string> first;
  for (int threads : {1, 2, 3}) {
    const test::CommandResult r =
        test::run_geotrace(kTrace + " --threads " + std::to_string(threads) + " --format npy --out " + dir + "/arrays");
    REQUIRE(r.exit_code == 0);
    const std::map<std::string, std::string> files = folder_files(dir + "/arrays");
    CHECK(files.size() == 20);  // 18 arrays (no tangents.npy without --tangents), messages.jsonl, meta.json
    if (threads == 1) first = files;
    else
      CHECK(files == first);
  }
}

TEST_CASE("the npy arrays hold exactly the values of the CSV points and the JSON paths, tangents and end frames too") {
  const std::string dir = test::temp_dir(), traced = kTrace + " --tangents --threads 2";
  REQUIRE(test::run_geotrace(traced + " --format npy --out " + dir + "/arrays").exit_code == 0);
  REQUIRE(test::run_geotrace(traced + " --out " + dir + "/paths.csv").exit_code == 0);
  REQUIRE(test::run_geotrace(traced + " --out " + dir + "/paths.json").exit_code == 0);
  const std::map<std::string, NpyArray> a = read_npy_folder(dir + "/arrays");
  const nlohmann::json meta = nlohmann::json::parse(slurp(dir + "/arrays/meta.json"));
  const nlohmann::json paths = nlohmann::json::parse(slurp(dir + "/paths.json"))["paths"];
  const std::vector<std::vector<std::string>> rows = csv_rows(slurp(dir + "/paths.csv"));
  REQUIRE(rows.size() > 1);
  const std::size_t n = rows.size() - 1, p = paths.size();
  CHECK(meta["format"] == "geotrace npy");
  CHECK(meta["paths"] == p);
  CHECK(meta["points"] == n);
  for (const auto& [name, array] : a) {
    CAPTURE(name);
    CHECK(meta["arrays"][name]["dtype"] == array.descr);
    CHECK(meta["arrays"][name]["shape"] == nlohmann::json(array.shape));
  }
  REQUIRE(a.at("points").shape == std::vector<std::size_t>{n, 3});
  REQUIRE(a.at("offsets").rows() == p + 1);
  CHECK(a.at("offsets").at<std::int64_t>(p) == std::int64_t(n));
  std::size_t mismatches = 0;
  REQUIRE(a.at("tangents").shape == std::vector<std::size_t>{n, 3});
  REQUIRE(a.at("end_tangent").shape == std::vector<std::size_t>{p, 3});
  REQUIRE(a.at("end_normal").shape == std::vector<std::size_t>{p, 3});
  for (std::size_t r = 0; r < n; ++r) {  // path,seed,direction,point,face,b0,b1,b2,x,y,z,sx,sy,sz,termination,tx,ty,tz
    const std::vector<std::string>& row = rows[r + 1];
    REQUIRE(row.size() == 18);
    const std::size_t path = std::stoull(row[0]), k = std::stoull(row[3]);
    mismatches += std::size_t(a.at("offsets").at<std::int64_t>(path) + std::int64_t(k)) != r;
    mismatches += a.at("faces").at<std::uint32_t>(r) != std::stoul(row[4]);
    for (std::size_t c = 0; c < 3; ++c) {
      mismatches += a.at("bary").at<double>(3 * r + c) != std::stod(row[5 + c]);
      mismatches += a.at("points").at<double>(3 * r + c) != std::stod(row[8 + c]);
      mismatches += a.at("surface_points").at<double>(3 * r + c) != std::stod(row[11 + c]);
      mismatches += a.at("tangents").at<double>(3 * r + c) != std::stod(row[15 + c]);
    }
  }
  CHECK(mismatches == 0);
  std::size_t crossings = 0;
  for (std::size_t i = 0; i < p; ++i) {
    const nlohmann::json& j = paths[i];
    mismatches += a.at("seed").at<std::int64_t>(i) != j["seed"].get<std::int64_t>();
    mismatches += a.at("direction").at<std::int64_t>(i) != j["direction"].get<std::int64_t>();
    for (std::size_t c = 0; c < 3; ++c) {
      mismatches += a.at("direction_xyz").at<double>(3 * i + c) != j["direction_xyz"][c];
      mismatches += a.at("end_tangent").at<double>(3 * i + c) != j["end_tangent"][c];
      mismatches += a.at("end_normal").at<double>(3 * i + c) != j["end_normal"][c];
    }
    mismatches += meta["termination_codes"][j["termination"].get<std::string>()] != a.at("termination").at<std::uint8_t>(i);
    mismatches += a.at("length_mesh").at<double>(i) != j["length_mesh"].get<double>();
    mismatches += a.at("length_surface").at<double>(i) != j["length_surface"].get<double>();
    mismatches += a.at("steps").at<std::int64_t>(i) != j["steps"].get<std::int64_t>();
    mismatches += a.at("fallback_steps").at<std::int64_t>(i) != j["fallback_steps"].get<std::int64_t>();
    const std::size_t first = std::size_t(a.at("offsets").at<std::int64_t>(i));
    mismatches += a.at("offsets").at<std::int64_t>(i + 1) - std::int64_t(first) != std::int64_t(j["points"].size());
    for (std::size_t k = 0; k < j["points"].size(); ++k) {
      const bool crossing = j["points"][k].value("crossing", false);
      mismatches += (a.at("crossing").at<std::uint8_t>(first + k) != 0) != crossing;
      for (std::size_t c = 0; c < 3; ++c)
        mismatches += a.at("tangents").at<double>(3 * (first + k) + c) != j["points"][k]["tangent"][c];
      crossings += crossing;
    }
  }
  CHECK(mismatches == 0);
  CHECK(crossings > 0);  // the crossing flags were compared, not only zeros
}

TEST_CASE("straightest paths leave surface_points.npy out, and meta.json lists what is there") {
  const std::string dir = test::temp_dir();
  REQUIRE(test::run_geotrace(kTrace + " --method straightest --format npy --out " + dir + "/arrays").exit_code == 0);
  CHECK_FALSE(fs::exists(dir + "/arrays/surface_points.npy"));
  CHECK_FALSE(fs::exists(dir + "/arrays/tangents.npy"));  // without --tangents
  CHECK(fs::exists(dir + "/arrays/end_tangent.npy"));
  const nlohmann::json meta = nlohmann::json::parse(slurp(dir + "/arrays/meta.json"));
  CHECK(meta["arrays"].size() == 17);
  CHECK_FALSE(meta["arrays"].contains("surface_points"));
  CHECK(meta["method"] == "straightest");
}

TEST_CASE("npy folders: bad --out gets one line and leaves nothing behind, a previous output is replaced") {
  const std::string dir = test::temp_dir();
  const std::string npy = kTrace + " --format npy";
  std::ofstream(dir + "/file") << "x";
  test::check_error_run(npy + " --out " + dir + "/file", 1, "exists and is not a folder");
  test::check_error_run(npy + " --out " + dir + "/missing/arrays", 1, "cannot create the folder");
  fs::create_directory(dir + "/mine");
  std::ofstream(dir + "/mine/notes.txt") << "keep me";
  test::check_error_run(npy + " --out " + dir + "/mine", 1, "is a folder of other files");
  CHECK(slurp(dir + "/mine/notes.txt") == "keep me");
  test::check_error_run(npy, 1, "name it with --out");
  test::check_error_run(npy + " --out " + dir + "/arrays.csv", 1, "names a .csv file");

  REQUIRE(test::run_geotrace(npy + " --out " + dir + "/arrays").exit_code == 0);
  const std::string fewer = "trace icosphere:2 --random-seeds 2 --directions 12 --length 0.8 --quiet --format npy";
  REQUIRE(test::run_geotrace(fewer + " --out " + dir + "/arrays/").exit_code == 0);  // "DIR/" names DIR
  CHECK(nlohmann::json::parse(slurp(dir + "/arrays/meta.json"))["paths"] == 24);
  fs::create_directory(dir + "/empty");
  CHECK(test::run_geotrace(npy + " --out " + dir + "/empty").exit_code == 0);
  std::vector<std::string> names;  // file, mine, arrays, empty: no temporary folder left over
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  CHECK(names == std::vector<std::string>{"arrays", "empty", "file", "mine"});
}

TEST_CASE("npy_header pads the NPY 1.0 dict to the reserved size, with numpy's tuple syntax") {
  const std::string h = npy_header("<f8", {1234, 3}, 128);
  CHECK(h.size() == 128);
  CHECK(h.substr(10, 59) == "{'descr': '<f8', 'fortran_order': False, 'shape': (1234, 3)");
  CHECK(npy_header("|u1", {7}, 128).find("'shape': (7,), }") != std::string::npos);
  CHECK(npy_header("<i8", {std::numeric_limits<std::size_t>::max(), 3}, 128).size() == 128);  // the largest fits
  CHECK_THROWS(npy_header("<i8", {1, 3}, 48));
}

TEST_CASE("the writers' to_chars numbers are the bytes printf's %.17g (their former ostream) gives") {
  // Random bit patterns cover every exponent, subnormals and NaNs; the listed values the edges.
  std::mt19937_64 rng(5);
  std::vector<double> values{0.0, -0.0, 1.0, -1.0, 0.1, 1e-300, 5e-324, 1e300, 1e16, 123456789012345678.0,
                             std::numeric_limits<double>::infinity(), std::numeric_limits<double>::max()};
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    values.push_back(std::isnan(v) ? 0.5 : v);  // NaN's sign and payload print differently by library
  }
  GeodesicPath path;
  for (std::size_t i = 0; i + 3 <= values.size(); i += 3)
    path.points.push_back({SurfacePoint{Face{7}, {values[i], values[i + 1], values[i + 2]}},
                           {values[i + 2], values[i], values[i + 1]}, {values[i + 1], values[i + 2], values[i]}, false});
  std::ostringstream got;
  write_paths(got, OutputFormat::csv, {"m", "png1", 1.0, 0.1, true}, {TracedPath{0, 0, Vec3{1, 0, 0}, path}});
  std::string expected = "path,seed,direction,point,face,b0,b1,b2,x,y,z,sx,sy,sz,termination\n";
  char cell[64];
  for (std::size_t k = 0; k < path.points.size(); ++k) {
    const PathPoint& p = path.points[k];
    expected += "0,0,0," + std::to_string(k) + ",7";
    for (double v : {p.point.bary[0], p.point.bary[1], p.point.bary[2], p.xyz.x, p.xyz.y, p.xyz.z, p.surface_xyz.x,
                     p.surface_xyz.y, p.surface_xyz.z}) {
      std::snprintf(cell, sizeof cell, ",%.17g", v);
      expected += cell;
    }
    expected += ",length\n";
  }
  CHECK(got.str() == expected);
}

TEST_CASE("trace_batch's output seam: every path formatted once with its place, chunks written in order") {
  const Model m = make_model(make_icosphere(2));
  BatchOptions options;
  options.threads = 2;
  options.trace.length = 0.4;
  options.trace.step = Step::absolute(m.mean_edge_length() / 2);
  options.trace.control = StepControl::fixed;
  const std::size_t count = 700;
  const auto job = [&](std::size_t i) {
    const SurfacePoint p = vertex_point(m, std::uint32_t(i % m.mesh().vertex_count()));
    return BatchJob{p, direction_at_angle(m, p, double(i % 360)), i, 0};
  };
  std::vector<std::size_t> points;  // of each path, as written
  std::size_t written = 0, misplaced = 0;
  BatchOutput output;
  output.buffers = 2;
  output.format = [](const BatchPosition& at, const BatchJob& j, const GeodesicPath& p, std::span<std::string> bytes) {
    bytes[0] += std::to_string(at.index) + " " + std::to_string(at.first_point) + " " + std::to_string(j.seed) + "\n";
    bytes[1].append(p.points.size(), 'x');
  };
  output.write = [&](BatchChunk& c) {
    std::istringstream lines(c.bytes[0]);
    std::size_t index = 0, first_point = 0, seed = 0, chunk_points = 0;
    for (std::size_t i = 0; i < c.paths.size(); ++i) {
      lines >> index >> first_point >> seed;
      const std::size_t before = std::accumulate(points.begin(), points.end(), std::size_t(0));
      misplaced += index != written || seed != written || first_point != before;
      points.push_back(c.paths[i].points.size());
      chunk_points += c.paths[i].points.size();
      ++written;
    }
    misplaced += c.bytes[1].size() != chunk_points;
  };
  trace_batch(m, count, job, options, output);
  CHECK(written == count);
  CHECK(misplaced == 0);

  output.format = [](const BatchPosition& at, const BatchJob&, const GeodesicPath&, std::span<std::string>) {
    if (at.index == 300) throw std::runtime_error("cannot format");
  };
  output.write = [](BatchChunk&) {};
  CHECK_THROWS_WITH(trace_batch(m, count, job, options, output), "cannot format");
}

TEST_CASE("trace_batch_chunks traces the chunks it is handed, in any order, numbering points within each chunk") {
  // What geotrace trace under MPI gives each rank: ranges out of order and with gaps (the other
  // ranks' chunks). Every path must be the one trace_batch gives for the same job.
  const Model m = make_model(make_icosphere(2));
  BatchOptions options;
  options.threads = 2;
  options.trace.length = 0.4;
  options.trace.step = Step::absolute(m.mean_edge_length() / 2);
  options.trace.control = StepControl::fixed;
  const std::size_t count = 90;
  const auto job = [&](std::size_t i) {
    const SurfacePoint p = vertex_point(m, std::uint32_t(i % m.mesh().vertex_count()));
    return BatchJob{p, direction_at_angle(m, p, double(7 * i % 360)), i, 0};
  };
  std::vector<GeodesicPath> whole(count);
  trace_batch(m, count, job, options, [&](std::size_t i, const BatchJob&, GeodesicPath&& p) { whole[i] = std::move(p); });
  const std::vector<JobRange> ranges{{40, 47}, {0, 5}, {80, 90}, {5, 6}, {60, 75}};  // jobs 6..39 etc. elsewhere
  std::size_t handed = 0, written = 0, wrong = 0;
  BatchOutput output;
  output.buffers = 1;
  output.format = [](const BatchPosition& at, const BatchJob&, const GeodesicPath&, std::span<std::string> bytes) {
    bytes[0] += std::to_string(at.index) + " " + std::to_string(at.first_point) + "\n";
  };
  output.write = [&](BatchChunk& c) {
    const JobRange expected = ranges[written++];
    wrong += c.first != expected.first || c.paths.size() != expected.end - expected.first;
    std::istringstream lines(c.bytes[0]);
    std::size_t index = 0, first_point = 0, chunk_points = 0;
    for (std::size_t i = 0; i < c.paths.size(); ++i) {
      lines >> index >> first_point;
      wrong += index != c.first + i || first_point != chunk_points;
      wrong += c.paths[i].points.size() != whole[index].points.size() ||
               c.paths[i].points.back().xyz != whole[index].points.back().xyz;
      chunk_points += c.paths[i].points.size();
    }
  };
  trace_batch_chunks(m, [&] { return handed < ranges.size() ? ranges[handed++] : JobRange{}; }, job, options, output);
  CHECK(written == ranges.size());
  CHECK(wrong == 0);
}

TEST_CASE("the OBJ text in two halves and npy offsets shifted afterwards are the bytes of the whole writers") {
  // geotrace trace under MPI formats a path's vertices and offsets on the rank that traced it
  // and completes them on rank 0, which alone knows how many points came before.
  const Model m = make_model(make_icosphere(2));
  TraceOptions options;
  options.length = 0.5;
  const std::vector<BatchJob> jobs{{vertex_point(m, 3), Vec3{1, 0, 0}, 0, 0}, {vertex_point(m, 9), Vec3{0, 1, 0}, 1, 0}};
  const OutputInfo info{"m", "png1", 0.5, 0.1, true};
  std::vector<GeodesicPath> paths;
  for (const BatchJob& j : jobs) paths.push_back(geotrace::trace(m, Method::png1, j.start, j.direction, options));
  const std::size_t before = 123456;  // points of the chunks written before
  std::string whole, halves;
  const PathFormatter obj(OutputFormat::obj, info);
  const NpyFormatter npy(true);
  std::vector<std::string> shifted(NpyFormatter::buffers()), direct(NpyFormatter::buffers());
  for (std::size_t i = 0, local = 0; i < jobs.size(); local += paths[i].points.size(), ++i) {
    obj.append(whole, {i, before + local}, jobs[i], paths[i]);
    append_obj_vertices(halves, paths[i]);
    append_obj_polyline(halves, before + local, paths[i].points.size());
    npy.format(direct, {i, before + local}, jobs[i], paths[i]);
    npy.format(shifted, {i, local}, jobs[i], paths[i]);
  }
  CHECK(paths[0].points.size() > 2);
  CHECK(halves == whole);
  NpyFormatter::shift_offsets(shifted, before);
  CHECK(shifted == direct);
}

TEST_CASE("the JSON writer writes the bytes nlohmann::json's dump() gives for the same path, end frame and tangents") {
  // The reference is the json tree the writer once built per path; the values include what JSON
  // cannot hold (written null), signed zeros, subnormals, a message to escape, crossings.
  std::mt19937_64 rng(9);
  const auto any_double = [&] {
    const std::uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  };
  GeodesicPath path;
  const double specials[] = {0.0, -0.0, 1.0, 0.1, 5e-324, 1e300, std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN()};
  for (std::size_t i = 0; i < 500; ++i) {
    const double s = specials[i % std::size(specials)];
    path.points.push_back({SurfacePoint{Face{std::uint32_t(i * 7919)}, {s, any_double(), any_double()}},
                           {any_double(), s, any_double()}, {any_double(), any_double(), s}, i % 3 == 0});
  }
  path.termination = Termination::degenerate;
  path.message = "a \"quoted\", tabbed\tline\nand \xc3\xa9";
  path.length_mesh = any_double();
  path.length_surface = -0.0;
  path.steps = 123456789;
  path.fallback_steps = 2;
  path.end_tangent = {any_double(), -0.0, 1e-300};
  path.end_normal = {std::numeric_limits<double>::quiet_NaN(), any_double(), 0.1};
  path.end_surface_point = {Face{77}, {any_double(), -0.0, 5e-324}};
  for (std::size_t i = 0; i < path.points.size(); ++i) path.tangents.push_back({any_double(), specials[i % 8], any_double()});
  const Vec3 direction{0.6, -0.8, 0.0};
  const auto array = [](const Vec3& v) { return nlohmann::json{v.x, v.y, v.z}; };
  for (const bool surface : {true, false})
    for (const bool tangents : {false, true}) {
      CAPTURE(surface);
      CAPTURE(tangents);
      nlohmann::json points = nlohmann::json::array();
      for (std::size_t k = 0; k < path.points.size(); ++k) {
        const PathPoint& p = path.points[k];
        nlohmann::json q = {{"face", p.point.face.idx()}, {"bary", p.point.bary}, {"xyz", array(p.xyz)}};
        if (surface) q["surface_xyz"] = array(p.surface_xyz);
        if (tangents) q["tangent"] = array(path.tangents[k]);
        if (p.crossing) q["crossing"] = true;
        points.push_back(std::move(q));
      }
      const nlohmann::json j = {{"seed", 4},          {"direction", 11},           {"direction_xyz", {0.6, -0.8, 0.0}},
                                {"termination", "degenerate"}, {"length_mesh", path.length_mesh},
                                {"length_surface", -0.0}, {"steps", path.steps}, {"fallback_steps", 2},
                                {"end_tangent", array(path.end_tangent)}, {"end_normal", array(path.end_normal)},
                                {"end_surface_face", 77}, {"end_surface_bary", path.end_surface_point.bary},
                                {"message", path.message},    {"points", points}};
      OutputInfo info{"m", "png1", 1.0, 0.1, surface};
      info.with_tangents = tangents;
      std::string got;
      PathFormatter(OutputFormat::json, info).append(got, {3, 0}, BatchJob{{}, direction, 4, 11}, path);
      CHECK(got == ",\n" + j.dump());
    }
}

TEST_CASE("the CSV writers append the tangent after termination and the end state after the message, as %.17g") {
  GeodesicPath path;
  path.points.push_back({SurfacePoint{Face{2}, {0.25, 0.25, 0.5}}, {1, 2, 3}, {4, 5, 6}, false});
  path.points.push_back({SurfacePoint{Face{3}, {0.0, 0.5, 0.5}}, {7, 8, 9}, {10, 11, 12}, true});
  path.tangents = {{0.6, 0.8, 0.0}, {-1.0 / 3, 2.0 / 3, 2.0 / 3}};
  path.termination = Termination::degenerate;
  path.message = "stuck, at\nthe fold";
  path.end_tangent = {-1.0 / 3, 2.0 / 3, 2.0 / 3};
  path.end_normal = {0.1, -0.0, 1e-300};
  path.end_surface_point = {Face{9}, {0.125, 1.0 / 3, 1.0 - 0.125 - 1.0 / 3}};
  const auto g17 = [](const Vec3& v) {
    char cell[96];
    std::snprintf(cell, sizeof cell, "%.17g,%.17g,%.17g", v.x, v.y, v.z);
    return std::string(cell);
  };
  OutputInfo info{"m", "straightest", 1.0, 0.1, false};
  info.with_tangents = true;
  std::string points;
  PathFormatter csv(OutputFormat::csv, info);
  csv.append(points, {5, 0}, BatchJob{{}, {1, 0, 0}, 7, 8}, path);
  CHECK(csv.head() == "path,seed,direction,point,face,b0,b1,b2,x,y,z,termination,tx,ty,tz\n");
  CHECK(points == "5,7,8,0,2,0.25,0.25,0.5,1,2,3,degenerate," + g17(path.tangents[0]) + "\n" +
                      "5,7,8,1,3,0,0.5,0.5,7,8,9,degenerate," + g17(path.tangents[1]) + "\n");
  info.with_tangents = false;
  points.clear();
  PathFormatter(OutputFormat::csv, info).append(points, {5, 0}, BatchJob{{}, {1, 0, 0}, 7, 8}, path);
  CHECK(points.rfind("5,7,8,0,2,0.25,0.25,0.5,1,2,3,degenerate\n", 0) == 0);

  std::string summary;
  SummaryFormatter::append(summary, BatchJob{{}, {1, 0, 0}, 7, 8}, path);
  CHECK(SummaryFormatter::head() ==
        "seed,direction,termination,length_mesh,length_surface,steps,end_face,end_b0,end_b1,end_b2,end_x,end_y,end_z,"
        "message,end_tx,end_ty,end_tz,end_nx,end_ny,end_nz,end_surface_face,end_surface_b0,end_surface_b1,"
        "end_surface_b2\n");
  const auto& b = path.end_surface_point.bary;
  CHECK(summary == "7,8,degenerate,0,0,0,3,0,0.5,0.5,7,8,9,stuck; at;the fold," + g17(path.end_tangent) + "," +
                       g17(path.end_normal) + ",9," + g17({b[0], b[1], b[2]}) + "\n");
}

TEST_CASE("the writers refuse tangents asked for of a path traced without them") {
  GeodesicPath path;
  path.points.push_back({SurfacePoint{Face{2}, {1, 0, 0}}, {1, 2, 3}, {1, 2, 3}, false});
  OutputInfo info{"m", "png1", 1.0, 0.1, true};
  info.with_tangents = true;
  std::string out;
  for (const OutputFormat format : {OutputFormat::json, OutputFormat::csv})
    CHECK_THROWS_AS(PathFormatter(format, info).append(out, {}, BatchJob{}, path), std::invalid_argument);
  std::vector<std::string> bytes(NpyFormatter::buffers());
  CHECK_THROWS_AS(NpyFormatter(true, true).format(bytes, {}, BatchJob{}, path), std::invalid_argument);
  path.tangents.push_back({1, 0, 0});
  CHECK_NOTHROW(NpyFormatter(true, true).format(bytes, {}, BatchJob{}, path));
}

TEST_CASE("a document without one length for every path writes its length null") {
  OutputInfo info{"m", "png1", std::nullopt, 0.1, true};
  CHECK(nlohmann::json::parse(PathFormatter(OutputFormat::json, info).head() + "]}")["length"].is_null());
  info.length = 2.5;
  CHECK(nlohmann::json::parse(PathFormatter(OutputFormat::json, info).head() + "]}")["length"] == 2.5);
  const std::string dir = test::temp_dir();
  NpyWriter arrays(dir + "/arrays", {"m", "png1", std::nullopt, 0.1, true});
  arrays.finish();
  CHECK(nlohmann::json::parse(slurp(dir + "/arrays/meta.json"))["length"].is_null());
}
