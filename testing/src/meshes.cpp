#include "geotrace/testing/meshes.h"

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string_view>

namespace geotrace::test {

std::string shared_mesh_folder() {
  const char* folder = std::getenv("GEOTRACE_SHARED_MESHES");
  return folder && *folder ? folder : GEOTRACE_SHARED_MESHES;
}

std::string shared_mesh(const std::string& name) { return shared_mesh_folder() + "/" + name; }

std::string bundled_mesh(const std::string& name) { return std::string(GEOTRACE_BUNDLED_MESHES) + "/" + name; }

bool shared_meshes_present(const std::string& folder) { return std::filesystem::is_directory(folder); }

bool shared_meshes_required() {
  const char* value = std::getenv("GEOTRACE_REQUIRE_SHARED");
  return value && std::string_view(value) == "1";
}

std::string missing_shared_meshes(const std::string& folder) {
  return "the shared mesh folder " + folder +
         " does not exist (../shared/data/meshes beside the checkout; CMake's or the environment's GEOTRACE_SHARED_MESHES)" +
         (shared_meshes_required() ? "; GEOTRACE_REQUIRE_SHARED=1 requires it" : "");
}

std::string obj_text(const TriangleSoup& s, const std::string& comment) {
  std::ostringstream o;
  o.precision(17);
  if (!comment.empty()) o << "# " << comment << "\n";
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

}  // namespace geotrace::test
