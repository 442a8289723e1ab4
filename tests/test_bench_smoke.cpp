// The paper benchmark's smoke run: bench_paper --quick writes every result file as valid JSON
// with the keys the issue asks for and finite numbers, and --summary turns them into Markdown.
// (The full benchmark is bench/run; its numbers are never checked by a test.)
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "support.h"

namespace {

using json = nlohmann::json;

int run(const std::string& args, const std::string& log) {
  const std::string command = std::string(GEOTRACE_BENCH_PAPER) + " " + args + " >" + log + " 2>&1 </dev/null";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

json read(const std::string& path) {
  INFO(path);
  REQUIRE(std::filesystem::exists(path));
  json j;
  CHECK_NOTHROW(j = json::parse(slurp(path)));
  return j;
}

// Every key present and a finite number; returns how many failed.
int check_numbers(const json& row, std::initializer_list<const char*> keys) {
  int bad = 0;
  for (const char* key : keys) {
    const bool ok = row.contains(key) && row[key].is_number() && std::isfinite(row[key].get<double>());
    if (!ok) MESSAGE("missing or not a finite number: " << key << " in " << row.dump().substr(0, 200));
    bad += !ok;
  }
  return bad;
}

}  // namespace

TEST_CASE("bench_paper --quick writes the paper's tables and figures as valid JSON") {
  const std::string dir = geotrace::test::temp_dir();
  REQUIRE(run("--quick --out " + dir + " --shared " + GEOTRACE_SHARED_MESHES, dir + "/log") == 0);

  const json t1 = read(dir + "/table1.json");
  REQUIRE(t1["rows"].is_array());
  std::set<std::string> cells;
  for (const json& row : t1["rows"]) {
    const std::string method = row.value("method", "");
    CHECK((method == "png1" || method == "straightest"));
    CHECK(check_numbers(row, {"vertices", "faces", "h", "time_s", "deviation", "deviation_max"}) == 0);
    if (method == "png1") {
      CHECK(check_numbers(row, {"delta_L", "steps_per_second", "paper_delta_L", "paper_time_s", "deviation_flat"}) ==
            0);
      cells.insert(row["surface"].get<std::string>() + " " + row["step"].get<std::string>());
    }
  }
  for (const char* surface : {"sphere", "ellipsoid", "hyperboloid", "torus"})
    for (const char* step : {"h/2", "h/4", "h/8", "h/16", "adaptive"})
      CHECK_MESSAGE(cells.count(std::string(surface) + " " + step) == 1, surface << " " << step);
  CHECK(t1["rows"].size() == 24);  // 4 surfaces x (5 steps + straightest)

  const json f8 = read(dir + "/fig8.json");
  REQUIRE(!f8["rows"].empty());
  for (const json& row : f8["rows"])
    CHECK(check_numbers(row, {"faces", "h", "step_length", "time_s", "steps_per_second"}) == 0);

  const json f13 = read(dir + "/fig13.json");
  REQUIRE(!f13["rows"].empty());
  for (const json& row : f13["rows"])
    CHECK(check_numbers(row, {"h", "gap_area", "delta_L", "surface_distance_max", "deviation"}) == 0);
  for (const char* surface : {"sphere", "ellipsoid", "parabolic_cylinder", "hyperboloid", "torus"}) {
    INFO(surface);
    REQUIRE(f13["orders"].contains(surface));
    CHECK(check_numbers(f13["orders"][surface], {"gap_area", "delta_L"}) == 0);
  }

  const json f16 = read(dir + "/fig16.json");
  REQUIRE(!f16["geodesics"].empty());
  for (const json& g : f16["geodesics"])
    for (const json& c : g["curves"]) {
      CHECK(check_numbers(c, {"length", "gap_area", "mean_distance"}) == 0);
      CHECK(c["profile"].size() >= 2);
    }

  const json tp = read(dir + "/throughput.json");
  CHECK(check_numbers(tp["tracing"], {"steps_per_second_per_core", "paths_per_second_1_thread",
                                      "paths_per_second_2_threads", "speed_vs_paper_per_core"}) == 0);
  REQUIRE(!tp["preprocessing"]["rows"].empty());
  for (const json& row : tp["preprocessing"]["rows"])
    CHECK(check_numbers(row, {"faces", "make_model_s", "bytes_per_face"}) == 0);
  CHECK(check_numbers(tp["preprocessing"]["growth"], {"time_exponent", "memory_exponent"}) == 0);

  // The summary and the plot tables come from these files alone.
  REQUIRE(run("--summary --out " + dir, dir + "/log") == 0);
  const std::string md = slurp(dir + "/summary.md");
  CHECK(md.find("## Table 1") != std::string::npos);
  CHECK(md.find("**Accuracy**") != std::string::npos);
  REQUIRE(run("--plot-data " + dir + "/plot --out " + dir, dir + "/log") == 0);
  for (const char* file : {"fig8.dat", "fig13.dat", "fig16_0.dat", "counts.gp"})
    CHECK(std::filesystem::exists(dir + "/plot/" + file));
  CHECK(run("--no-such-option", dir + "/log") == 2);
  std::filesystem::remove_all(dir);
}
