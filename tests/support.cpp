#include "support.h"

#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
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

std::string obj_text(const TriangleSoup& s) {
  std::ostringstream o;
  o.precision(17);
  for (const Vec3& p : s.positions) o << "v " << p.x << " " << p.y << " " << p.z << "\n";
  for (const Vec3& n : s.corner_normals) o << "vn " << n.x << " " << n.y << " " << n.z << "\n";
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    o << "f";
    for (int i = 0; i < 3; ++i) {
      o << " " << s.triangles[t][i] + 1;
      if (!s.corner_normals.empty()) o << "//" << 3 * t + i + 1;
    }
    o << "\n";
  }
  return o.str();
}

std::string shared_mesh(const std::string& name) { return std::string(GEOTRACE_SHARED_MESHES) + "/" + name; }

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
