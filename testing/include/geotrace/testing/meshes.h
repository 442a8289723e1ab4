// Where the tests and benchmarks find mesh files: the shared mesh folder beside the checkout
// (../shared/data/meshes, the CMake cache variable GEOTRACE_SHARED_MESHES), which a clone of the
// repository does not have, and the meshes bundled in the repository (examples/data).
//
// Without the shared folder, what reads it is skipped with one line saying why (doctest cases:
// tests/support.h; benchmark programs: exit code skip_exit_code, a ctest SKIP_RETURN_CODE),
// unless the environment sets GEOTRACE_REQUIRE_SHARED=1 (CI, which has the folder and must run
// everything): then a missing folder is a failure.
#pragma once

#include <string>

#include "geotrace/mesh/soup.h"

namespace geotrace::test {

// The shared mesh folder: the environment's GEOTRACE_SHARED_MESHES where set and not empty (so that
// one build can run as a clone without the folder would), else CMake's.
std::string shared_mesh_folder();
// Path of a file in the shared mesh folder.
std::string shared_mesh(const std::string& name);
// Path of a mesh bundled in the repository (examples/data: spot_low_resolution.obj).
std::string bundled_mesh(const std::string& name);

// Does `folder` exist?
bool shared_meshes_present(const std::string& folder = shared_mesh_folder());
// GEOTRACE_REQUIRE_SHARED=1 in the environment: a missing shared folder fails instead of skipping.
bool shared_meshes_required();
// The one line that says why something reading `folder` did not run (or, when required, failed).
std::string missing_shared_meshes(const std::string& folder = shared_mesh_folder());

// The exit code of a benchmark program that skipped its run (ctest's SKIP_RETURN_CODE, the
// automake convention).
inline constexpr int skip_exit_code = 77;

// The text of an OBJ file for a soup (17 significant digits; a vn per corner, referenced by the
// faces, when the soup has corner normals), opening with "# comment" unless the comment is empty.
std::string obj_text(const TriangleSoup& soup, const std::string& comment = "");

}  // namespace geotrace::test
