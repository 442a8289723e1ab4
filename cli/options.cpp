#include "options.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <iostream>

#include "geotrace/mesh/build.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/format.h"
#include "geotrace/mesh/normals.h"

namespace geotrace::cli {

namespace {

// How this program names the library options that load errors name (mesh/build.h, normals.h).
constexpr std::string_view kSplitFlagHint = "(split them with --split-nonmanifold)";
constexpr std::string_view kFileNormalsFlag = "--normals file";

// `message` with `library` (where it occurs) replaced by `flag`.
std::string replaced(std::string message, std::string_view library, std::string_view flag) {
  if (const std::size_t at = message.find(library); at != std::string::npos) message.replace(at, library.size(), flag);
  return message;
}

}  // namespace

int report(const char* kind, std::string message, int code) {
  for (char& c : message) {  // one line of text, whatever the input held
    const auto u = static_cast<unsigned char>(c);
    if (c == '\n' || c == '\r' || c == '\t')
      c = ' ';
    else if (u < 0x20 || u == 0x7f)
      c = '?';
  }
  std::cerr << "geotrace: " << kind << ": " << message << "\n";
  return code;
}

void MeshArguments::add_to(CLI::App& app) {
  app.add_option("MESH", path, "Mesh file (.obj, .ply, .off)")->required();
  app.add_option("--normals", normals, "Vertex normals: auto (the file's when complete, else fitted), file, voronoi, fitted (a cubic fitted to each vertex's two-ring)")
      ->capture_default_str()
      ->check(is_name_of<NormalSource>());
  app.add_option("--surface", surface, "Smooth surface over the mesh: png1 (G1) or pn (plain PN triangles, C0)")
      ->capture_default_str()
      ->check(is_name_of<SurfaceKind>());
  app.add_option("--edge-plane", edge_plane, "PNG1 edge-plane normal from the edge's corner normals or the two face normals")
      ->capture_default_str()
      ->check(is_name_of<EdgeNormal>());
  app.add_flag("--normalize", normalize, "Scale the mesh into [-1,1]^3 (longest side 2, centred)");
  app.add_flag("--split-nonmanifold", split_nonmanifold,
               "Split non-manifold vertices into one copy per fan instead of rejecting the mesh");
  CLI::Option* repair = app.add_flag("--repair-normals", repair_normals,
                                     "Repair normals that fold the smooth surface or tilt it too far from the faces "
                                     "(the default unless --normals file)");
  app.add_flag("--no-repair-normals", no_repair_normals, "Use the normals as chosen, folds and all")->excludes(repair);
}

Model MeshArguments::load() const {
  const LoadOptions options{.normals = parse_enum<NormalSource>(normals).value(),
                            .normalize = normalize,
                            .split_nonmanifold = split_nonmanifold,
                            .surface = {.kind = parse_enum<SurfaceKind>(surface).value(),
                                        .edge_normal = parse_enum<EdgeNormal>(edge_plane).value()},
                            .repair_normals = repair_normals      ? std::optional<bool>(true)
                                              : no_repair_normals ? std::optional<bool>(false)
                                                                  : std::nullopt};
  try {
    return load_model(path, options);
  } catch (const TopologyError& e) {
    throw TopologyError(replaced(e.what(), kSplitRemedy, kSplitFlagHint));
  } catch (const InputError& e) {
    throw InputError(replaced(e.what(), kFileNormalsOption, kFileNormalsFlag));
  }
}

StepChoice parse_step(const std::string& text) {
  if (text == "auto") return {StepControl::automatic, Step{}};
  const std::optional<Length> step = parse_length(text);
  if (!step) throw InputError("--step '" + text + "': expected a number, optionally followed by h, or auto");
  if (!(step->value > 0.0)) throw InputError("--step must be positive, got '" + text + "'");
  return {StepControl::fixed, *step};
}

Length parse_tolerance(const std::string& text) {
  const std::optional<Length> tolerance = parse_length(text);
  if (!tolerance || !(tolerance->value > 0.0))
    throw InputError("--tolerance '" + text + "': expected a positive number, optionally followed by h");
  return *tolerance;
}

std::string default_tolerance_text() {
  return format_number(default_tolerance.value) + (default_tolerance.unit == Length::Unit::mean_edge ? "h" : "");
}

void set_step(TraceOptions& options, const std::string& step, const std::string& tolerance) {
  const StepChoice choice = parse_step(step);
  options.control = choice.control;
  options.step = choice.step;
  options.tolerance = parse_tolerance(tolerance);
}

TubeRadius parse_tube_radius(const std::string& text) {
  const std::optional<Quantity> q = parse_quantity(text, {"px", "h"});
  if (!q || !(q->value > 0.0))
    throw InputError("--tube-radius '" + text + "': expected a positive number, optionally followed by h or px");
  const TubeRadius::Unit unit = q->unit == "px" ? TubeRadius::Unit::pixels
                                : q->unit == "h" ? TubeRadius::Unit::mean_edge
                                                 : TubeRadius::Unit::absolute;
  return {unit, q->value};
}

Vec3 parse_vector(const std::string& text, const char* option) {
  std::array<double, 3> x{};
  std::size_t count = 0, start = 0;
  for (bool more = true; more; ++count) {
    const std::size_t end = text.find(',', start);
    more = end != std::string::npos;
    const std::string_view token = std::string_view(text).substr(start, more ? end - start : std::string_view::npos);
    double value = 0.0;
    const auto [stop, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (count == 3 || token.empty() || ec != std::errc() || stop != token.data() + token.size() || !std::isfinite(value))
      throw InputError(std::string(option) + " '" + text + "': expected three finite numbers X,Y,Z");
    x[count] = value;
    start = end + 1;
  }
  if (count != 3) throw InputError(std::string(option) + " '" + text + "': expected three finite numbers X,Y,Z");
  return {x[0], x[1], x[2]};
}

Rgb parse_color(const std::string& text) {
  const std::string hex = !text.empty() && text[0] == '#' ? text.substr(1) : text;
  const bool ok = hex.size() == 6 && std::all_of(hex.begin(), hex.end(), [](char c) { return std::isxdigit(static_cast<unsigned char>(c)); });
  if (!ok) throw InputError("colour '" + text + "': expected RRGGBB or #RRGGBB in hexadecimal");
  Rgb c;
  for (int i = 0; i < 3; ++i) c[i] = static_cast<std::uint8_t>(std::stoi(hex.substr(2 * i, 2), nullptr, 16));
  return c;
}

void check_image_path(const std::string& path) {
  namespace fs = std::filesystem;
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (fs::is_directory(path)) throw InputError(path + ": is a directory");
  if (ext != ".png") throw InputError(path + ": images are written as PNG; name the file .png");
  const fs::path folder = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  if (!fs::is_directory(folder)) throw InputError(path + ": cannot write (no folder " + folder.string() + ")");
  if (::access(folder.c_str(), W_OK) != 0)
    throw InputError(path + ": cannot write (folder " + folder.string() + " is not writable)");
}

std::string render_flag(const std::string& option, const std::string& prefix) {
  if (option == "width" || option == "height" || option == "samples") return prefix + option;
  if (option == "groups.radius") return prefix + "tube-radius";
  if (option == "fov_degrees") return "--fov";
  if (option == "checkerboard.size") return "--checker-size";
  if (option == "eye" || option == "target" || option == "view" || option == "up" || option == "threads")
    return "--" + option;
  return {};
}

std::string with_flags(const OptionError& error, const FlagNames& flags) {
  std::vector<std::string> names;
  for (const std::string& option : error.options()) {
    names.push_back(flags(option));
    if (names.back().empty()) return error.what();
  }
  return OptionError::joined(names, " and ") + error.detail();
}

}  // namespace geotrace::cli
