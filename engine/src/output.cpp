#include "geotrace/engine/output.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>

#include "geotrace/mesh/errors.h"

namespace geotrace {

OutputFormat parse_output_format(const std::string& name) {
  if (name == "json") return OutputFormat::json;
  if (name == "csv") return OutputFormat::csv;
  if (name == "obj") return OutputFormat::obj;
  throw InputError("unknown output format '" + name + "' (expected json, csv or obj)");
}

OutputFormat format_from_path(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".csv" || ext == ".CSV") return OutputFormat::csv;
  if (ext == ".obj" || ext == ".OBJ") return OutputFormat::obj;
  return OutputFormat::json;
}

namespace {

nlohmann::json vec(const Vec3& v) { return nlohmann::json::array({v.x, v.y, v.z}); }

void write_json(std::ostream& out, const OutputInfo& info, const std::vector<TracedPath>& paths) {
  nlohmann::json list = nlohmann::json::array();
  for (const TracedPath& t : paths) {
    nlohmann::json points = nlohmann::json::array();
    for (const PathPoint& p : t.path.points) {
      nlohmann::json q = {{"face", p.point.face.idx()}, {"bary", p.point.bary}, {"xyz", vec(p.xyz)}};
      if (info.with_surface_points) q["surface_xyz"] = vec(p.surface_xyz);
      if (p.crossing) q["crossing"] = true;
      points.push_back(std::move(q));
    }
    nlohmann::json j = {{"seed", t.seed},
                        {"direction", t.direction},
                        {"direction_xyz", vec(t.start_direction)},
                        {"termination", to_string(t.path.termination)},
                        {"length_mesh", t.path.length_mesh},
                        {"length_surface", t.path.length_surface},
                        {"steps", t.path.steps},
                        {"points", std::move(points)}};
    if (!t.path.message.empty()) j["message"] = t.path.message;
    list.push_back(std::move(j));
  }
  const nlohmann::json doc = {{"mesh", info.mesh}, {"method", info.method}, {"length", info.length},
                              {"step", info.step},  {"paths", std::move(list)}};
  out << doc.dump() << "\n";
}

void write_csv(std::ostream& out, const OutputInfo& info, const std::vector<TracedPath>& paths) {
  out.precision(17);
  out << "path,seed,direction,point,face,b0,b1,b2,x,y,z" << (info.with_surface_points ? ",sx,sy,sz" : "")
      << ",termination\n";
  for (std::size_t i = 0; i < paths.size(); ++i) {
    const TracedPath& t = paths[i];
    for (std::size_t k = 0; k < t.path.points.size(); ++k) {
      const PathPoint& p = t.path.points[k];
      out << i << "," << t.seed << "," << t.direction << "," << k << "," << p.point.face.idx() << "," << p.point.bary[0]
          << "," << p.point.bary[1] << "," << p.point.bary[2] << "," << p.xyz.x << "," << p.xyz.y << "," << p.xyz.z;
      if (info.with_surface_points) out << "," << p.surface_xyz.x << "," << p.surface_xyz.y << "," << p.surface_xyz.z;
      out << "," << to_string(t.path.termination) << "\n";
    }
  }
}

void write_obj(std::ostream& out, const OutputInfo& info, const std::vector<TracedPath>& paths) {
  out.precision(17);
  out << "# geotrace " << info.method << " geodesics on " << info.mesh << ": one polyline (l) per path\n";
  std::size_t base = 1;
  for (const TracedPath& t : paths) {
    for (const PathPoint& p : t.path.points) out << "v " << p.xyz.x << " " << p.xyz.y << " " << p.xyz.z << "\n";
    if (t.path.points.size() >= 2) {
      out << "l";
      for (std::size_t k = 0; k < t.path.points.size(); ++k) out << " " << base + k;
      out << "\n";
    }
    base += t.path.points.size();
  }
}

}  // namespace

void write_paths(std::ostream& out, OutputFormat format, const OutputInfo& info, const std::vector<TracedPath>& paths) {
  switch (format) {
    case OutputFormat::json: write_json(out, info, paths); break;
    case OutputFormat::csv: write_csv(out, info, paths); break;
    case OutputFormat::obj: write_obj(out, info, paths); break;
  }
}

void write_file_atomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (fs::is_directory(target)) throw InputError(path + ": is a directory");
  std::string name(1, '.');  // appended piecewise: GCC 12 misreports `"." + std::string` (-Wrestrict)
  name += target.filename().string();
  name += ".tmp";
  name += std::to_string(::getpid());
  const fs::path temp = target.parent_path() / name;
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path + ": cannot write (" + std::string(std::strerror(errno)) + ")");
    try {
      write(out);
    } catch (...) {
      out.close();
      std::error_code ec;
      fs::remove(temp, ec);
      throw;
    }
    out.flush();
    if (!out) {
      out.close();
      std::error_code ec;
      fs::remove(temp, ec);
      throw InputError(path + ": write failed");
    }
  }
  std::error_code ec;
  fs::rename(temp, target, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw InputError(path + ": cannot write (" + ec.message() + ")");
  }
}

}  // namespace geotrace
