// What the commands of the geotrace program share: exit codes and the one-line error report, the
// mesh options, the parsers of values with units, vectors and colours, and the names of the
// library's options as this program's flags.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geotrace/engine/model.h"
#include "geotrace/engine/names.h"
#include "geotrace/engine/option_error.h"
#include "geotrace/engine/path.h"
#include "geotrace/render/render.h"

namespace geotrace::cli {

constexpr int exit_input_error = 1;  // bad input: unreadable or malformed mesh, bad seed or value
constexpr int exit_usage_error = 2;  // whatever CLI11 rejects while parsing

// Prints "geotrace: KIND: MESSAGE" on stderr as one line (control characters replaced) and
// returns `code`.
int report(const char* kind, std::string message, int code);

// CLI11's check that a value is one of an enum's names, in its table's order (names.h).
template <class E>
CLI::IsMember is_name_of() {
  return CLI::IsMember(enum_names<E>());
}

// The names of some of E's values, in the order given (a command that offers only those).
template <class E>
std::vector<std::string> names_of(std::initializer_list<E> values) {
  std::vector<std::string> names;
  for (const E value : values) names.emplace_back(enum_name(value));
  return names;
}

}  // namespace geotrace::cli

namespace geotrace {

// How paths are coloured, as this program names it: a group of paths is a --paths file.
template <>
struct EnumTable<ColorBy> {
  static constexpr std::array<EnumName<ColorBy>, 3> entries{
      {{ColorBy::direction, "direction"}, {ColorBy::seed, "seed"}, {ColorBy::group, "file"}}};
};

}  // namespace geotrace

namespace geotrace::cli {

// Options every command that loads a mesh shares.
struct MeshArguments {
  std::string path;
  std::string normals = "auto";
  std::string surface = "png1";
  std::string edge_plane = "corners";
  bool normalize = false;
  bool split_nonmanifold = false;
  bool repair_normals = false, no_repair_normals = false;  // neither: on unless --normals file

  void add_to(CLI::App& app);
  // Loads the model; errors as the library words them, its option named as this program's flag.
  Model load() const;
};

// A step: "auto" (error-controlled) or "0.0625h" (a multiple of the mean edge length h) or an
// absolute length, positive. Errors name --step (--checker-step's too).
struct StepChoice {
  StepControl control;
  Step step;
};
StepChoice parse_step(const std::string& text);
// --tolerance: "1e-4h" (a multiple of h) or an absolute length, positive.
Length parse_tolerance(const std::string& text);
// default_tolerance as --tolerance writes it ("0.0001h").
std::string default_tolerance_text();
// --step and --tolerance into `options`.
void set_step(TraceOptions& options, const std::string& step, const std::string& tolerance);
// A tube radius: "R" (absolute), "Rh" (a multiple of h) or "Rpx" (pixels), positive.
TubeRadius parse_tube_radius(const std::string& text);
// "X,Y,Z": three finite numbers, as a point seed writes them; throws InputError naming `option`.
Vec3 parse_vector(const std::string& text, const char* option);
// "RRGGBB" or "#RRGGBB" in hexadecimal.
Rgb parse_color(const std::string& text);

// An image --out: a .png file in an existing folder that we may write to, checked before the work.
void check_image_path(const std::string& path);

// The flag of a library option (an OptionError's option name) in one command's vocabulary; ""
// when the command has none for it.
using FlagNames = std::function<std::string(const std::string& option)>;
// RenderOptions' members as flags: width, height, samples and the tube radius as `prefix` +
// "width" and so on ("--" for render, "--render-" for trace --render), the others as render's own.
std::string render_flag(const std::string& option, const std::string& prefix);
// The error's message with its options named as flags, when `flags` names them all; else what().
std::string with_flags(const OptionError& error, const FlagNames& flags);

}  // namespace geotrace::cli
