// Helpers shared by the test files.
#pragma once

#include <string>

#include "geotrace/mesh/build.h"
#include "geotrace/mesh/soup.h"

namespace geotrace::test {

// Path of a file in the shared mesh folder.
std::string shared_mesh(const std::string& name);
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

// The text of an OBJ file for a soup (17 significant digits; a vn per corner, referenced by the
// faces, when the soup has corner normals).
std::string obj_text(const TriangleSoup& soup);

// Builds (validate_soup + build + validate) and returns the mesh.
BuiltMesh build_checked(const TriangleSoup& soup, const BuildOptions& options = {});

}  // namespace geotrace::test
