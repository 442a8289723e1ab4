// Helpers shared by the test files.
#pragma once

#include <string>

#include "geotrace/mesh/build.h"
#include "geotrace/mesh/soup.h"
#include "geotrace/testing/meshes.h"  // shared_mesh, bundled_mesh, obj_text

namespace geotrace::test {

// For a test case that reads the shared mesh folder, called first: `if
// (test::skip_without_shared_meshes()) return;`. Without the folder it prints one line,
// "SKIPPED: <why>", which ctest reads as a skip (tests/CMakeLists.txt), and returns true; with
// GEOTRACE_REQUIRE_SHARED=1 set the missing folder fails the test case instead.
bool skip_without_shared_meshes();
// Path of a mesh bundled with the tests (tests/data): copies of shared meshes whose licenses allow
// it (the notes beside them), for the tests that need their shape in every clone: hand_lowres.obj
// (open: the wrist cut), moebius.obj (a real quad Moebius strip), wingnut.obj (creases, 0.6 degree
// triangles, wild fitted normals), bob_small.ply (binary PLY, genus 1).
std::string test_mesh(const std::string& name);
// Writes `content` to a fresh file under the test temp folder and returns its path.
std::string write_temp(const std::string& name, const std::string& content);
// A fresh, empty temp folder.
std::string temp_dir();

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};
// Runs the geotrace binary with `args` (a shell-quoted string).
CommandResult run_geotrace(const std::string& args);

// Runs geotrace with `args` and checks that it failed cleanly: exit code `code`, nothing on
// stdout, exactly one line on stderr that contains `needle`. Returns the run for further checks.
CommandResult check_error_run(const std::string& args, int code, const std::string& needle);

// Builds (validate_soup + build + validate) and returns the mesh.
BuiltMesh build_checked(const TriangleSoup& soup, const BuildOptions& options = {});

}  // namespace geotrace::test
