#include "support.h"

#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

namespace geotrace::test {

CommandResult check_error_run(const std::string& args, int code, const std::string& needle) {
  CAPTURE(args);
  CommandResult r = run_geotrace(args);
  CHECK(r.exit_code == code);
  CHECK(r.out.empty());
  REQUIRE_FALSE(r.err.empty());
  CHECK(r.err.find('\n') == r.err.size() - 1);
  CHECK_MESSAGE(r.err.find(needle) != std::string::npos, r.err);
  return r;
}

bool skip_without_shared_meshes() {
  if (shared_meshes_present()) return false;
  if (shared_meshes_required()) FAIL(missing_shared_meshes());
  std::cout << "SKIPPED: " << missing_shared_meshes() << std::endl;
  return true;
}

std::string test_mesh(const std::string& name) { return std::string(GEOTRACE_TEST_DATA_DIR) + "/" + name; }

std::string temp_dir() {
  static std::atomic<int> counter{0};
  const auto dir = std::filesystem::temp_directory_path() /
                   ("geotrace-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

std::string write_temp(const std::string& name, const std::string& content) {
  const std::string path = temp_dir() + "/" + name;
  std::ofstream(path, std::ios::binary) << content;
  return path;
}

CommandResult run_geotrace(const std::string& args) {
  const std::string dir = temp_dir();
  const std::string out = dir + "/stdout", err = dir + "/stderr";
  const std::string command = std::string(GEOTRACE_BINARY) + " " + args + " >" + out + " 2>" + err + " </dev/null";
  const int status = std::system(command.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove_all(dir);
  return r;
}

BuiltMesh build_checked(const TriangleSoup& soup, const BuildOptions& options) {
  validate_soup(soup);
  BuiltMesh built = build_halfedge_mesh(soup, options);
  built.mesh.validate();
  return built;
}

}  // namespace geotrace::test
