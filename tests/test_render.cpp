// Pictures: with a known camera, pixels at the projections of known points show the path colour,
// the shaded mesh colour, the exponential map's checks or the background; two-sided shading;
// the automatic camera frames the mesh; images do not depend on the thread count; and the
// command line writes PNGs of the requested size or fails with one clear line and no file.
#include <doctest/doctest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "geotrace/engine/expmap.h"
#include "geotrace/engine/seed.h"
#include "geotrace/engine/trace.h"
#include "geotrace/formats/path_writer.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/generators.h"
#include "geotrace/render/render.h"
#include "support.h"

using namespace geotrace;
using geotrace::test::run_geotrace;

namespace {

Model exact(TriangleSoup soup) { return make_model(std::move(soup), {.normals = NormalSource::file}); }

// The pixel that the point p falls in, by the pinhole model render.h states, written out here
// independently of the renderer.
std::array<int, 2> project(const RenderOptions& o, const Vec3& p) {
  const Vec3 forward = normalize(*o.target - *o.eye);
  const Vec3 right = normalize(cross(forward, o.up));
  const Vec3 up = cross(right, forward);
  const Vec3 q = p - *o.eye;
  const double depth = dot(q, forward), s = std::tan(o.fov_degrees * std::acos(-1.0) / 360.0);
  const double x = dot(q, right) / (depth * s * o.width / o.height), y = dot(q, up) / (depth * s);
  return {int(std::floor(0.5 * (x + 1.0) * o.width)), int(std::floor(0.5 * (1.0 - y) * o.height))};
}

// The unit sphere seen from +z at distance 4.
RenderOptions front_view(int width = 320, int height = 240) {
  RenderOptions o;
  o.width = width;
  o.height = height;
  o.eye = Vec3{0.0, 0.0, 4.0};
  o.target = Vec3{0.0, 0.0, 0.0};
  o.fov_degrees = 40.0;
  return o;
}

double linear(std::uint8_t c) {
  const double s = c / 255.0;
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}

// How far pixel colour c is from being `base` scaled by one factor in linear light (0: exactly),
// and that factor.
std::pair<double, double> scaled_from(const Rgb& c, const Rgb& base) {
  double factor = 0.0;
  for (int i = 0; i < 3; ++i) factor += linear(c[i]) / linear(base[i]) / 3.0;
  double off = 0.0;
  for (int i = 0; i < 3; ++i) off = std::max(off, std::abs(linear(c[i]) / linear(base[i]) - factor) / factor);
  return {off, factor};
}

bool dominated_by(const Rgb& c, int channel) {
  for (int i = 0; i < 3; ++i)
    if (i != channel && !(c[channel] > c[i] + 80)) return false;
  return true;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Width and height from a PNG's IHDR chunk; {0, 0} when the file is not a PNG.
std::array<std::uint32_t, 2> png_size(const std::string& path) {
  const std::string b = read_file(path);
  if (b.size() < 24 || b.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || b.compare(12, 4, "IHDR") != 0) return {0, 0};
  const auto be32 = [&](std::size_t i) {
    return std::uint32_t(std::uint8_t(b[i])) << 24 | std::uint32_t(std::uint8_t(b[i + 1])) << 16 |
           std::uint32_t(std::uint8_t(b[i + 2])) << 8 | std::uint32_t(std::uint8_t(b[i + 3]));
  };
  return {be32(16), be32(20)};
}

std::string write_obj(const TriangleSoup& s, const std::string& name) {
  std::ostringstream o;
  o.precision(17);
  for (const Vec3& p : s.positions) o << "v " << p.x << " " << p.y << " " << p.z << "\n";
  for (const auto& t : s.triangles) o << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
  return test::write_temp(name, o.str());
}

// An error run: exit code, exactly one line on stderr that contains `needle`, no image written.
void check_error(const std::string& args, int code, const std::string& needle, const std::string& image) {
  test::check_error_run(args, code, needle);
  CHECK_FALSE(std::filesystem::exists(image));
}

}  // namespace

TEST_CASE("render: the image has the requested size, and misses are exactly the background") {
  const Model m = exact(make_icosphere(3));
  RenderOptions o = front_view(97, 53);
  o.background = {10, 20, 30};
  const Image image = render(m, {}, o);
  CHECK(image.width == 97);
  CHECK(image.height == 53);
  CHECK(image.rgb.size() == 3u * 97 * 53);
  for (const auto& [x, y] : {std::pair{0, 0}, {96, 0}, {0, 52}, {96, 52}}) CHECK(image.pixel(x, y) == Rgb{10, 20, 30});
  CHECK(image.pixel(48, 26) != Rgb{10, 20, 30});  // the sphere is in the middle

  o.target = Vec3{0.0, 0.0, 8.0};  // looking away from the sphere: nothing is hit
  const Image away = render(m, {}, o);
  std::size_t background = 0;
  for (int y = 0; y < away.height; ++y)
    for (int x = 0; x < away.width; ++x) background += away.pixel(x, y) == Rgb{10, 20, 30};
  CHECK(background == std::size_t(away.width * away.height));
}

TEST_CASE("render: pixels of the bare mesh are the mesh colour, shaded, on both sides of the surface") {
  const Model m = exact(make_icosphere(3));
  RenderOptions o = front_view();
  o.mesh_color = {200, 120, 60};
  const Image outside = render(m, {}, o);
  // Points of the sphere facing the camera, away from the silhouette.
  int checked = 0;
  for (const Vec3& p : {Vec3{0, 0, 1}, normalize(Vec3{0.3, 0.2, 1}), normalize(Vec3{-0.4, -0.3, 1}), normalize(Vec3{0.5, -0.5, 1})}) {
    const auto [x, y] = project(o, p);
    const auto [off, factor] = scaled_from(outside.pixel(x, y), o.mesh_color);
    CAPTURE(p.x);
    CHECK(off < 0.05);
    CHECK(factor > 0.2);
    CHECK(factor <= 1.0 + 1e-9);
    ++checked;
  }
  CHECK(checked == 4);
  // From inside the sphere the camera sees the faces' backs: shaded the same way, not black.
  o.eye = Vec3{0.0, 0.0, -0.5};
  o.target = Vec3{0.0, 0.0, 1.0};
  o.fov_degrees = 30.0;
  const Image inside = render(m, {}, o);
  const auto [off, factor] = scaled_from(inside.pixel(o.width / 2, o.height / 2), o.mesh_color);
  CHECK(off < 0.05);
  CHECK(factor > 0.3);
}

TEST_CASE("render: a non-orientable strip is shaded like the mesh wherever it is hit") {
  const Model m = make_model(make_moebius(80, 0.3));
  RenderOptions o;
  o.width = 160;
  o.height = 120;
  o.mesh_color = {90, 180, 90};
  o.up = {0.0, 0.0, 1.0};
  const Image image = render(m, {}, o);
  std::size_t hit = 0, dark = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const Rgb c = image.pixel(x, y);
      if (c == o.background) continue;
      ++hit;
      dark += scaled_from(c, o.mesh_color).second < 0.05;  // ambient light alone is 0.03
    }
  CHECK(hit > std::size_t(o.width * o.height / 10));
  CHECK(double(dark) < 0.02 * double(hit));  // only the grazing rims
}

TEST_CASE("render: pixels at the projections of path points have the path colour, hidden ones do not") {
  const Model m = exact(make_icosphere(4));
  RenderOptions o = front_view();
  o.groups = {PathStyle{.color = Rgb{20, 40, 230}, .radius = {TubeRadius::Unit::pixels, 2.5}}};
  TraceOptions t;
  t.length = 5.0;  // most of a great circle: over the front and round the back of the sphere
  t.step = Step::absolute(m.mean_edge_length() / 8);
  t.control = StepControl::fixed;
  const auto foot = m.scene().closest_point({0.0, -0.2, 1.0});
  const SurfacePoint start{Face{foot->face}, foot->bary};
  const GeodesicPath path = trace(m, Method::png1, start, {1.0, 0.3, 0.0}, t);
  REQUIRE(path.points.size() > 10);
  RenderPath drawn{{}, 0, 0, 0};
  for (const PathPoint& p : path.points) drawn.points.push_back(p.xyz);
  const Image with = render(m, std::vector{drawn}, o);
  const Image without = render(m, {}, o);
  int front = 0, back = 0;
  for (const PathPoint& p : path.points) {
    const auto [x, y] = project(o, p.xyz);
    CAPTURE(x);
    CAPTURE(y);
    if (p.xyz.z > 0.4) {  // facing the camera: the tube is seen there
      CHECK(dominated_by(with.pixel(x, y), 2));
      CHECK_FALSE(dominated_by(without.pixel(x, y), 2));
      ++front;
    } else if (p.xyz.z < -0.4) {  // behind the sphere: hidden, the pixel is the sphere's front
      CHECK(with.pixel(x, y) == without.pixel(x, y));
      ++back;
    }
  }
  CHECK(front > 10);
  CHECK(back > 10);
}

TEST_CASE("render: paths are coloured by direction, by seed or by their group's colour") {
  const Model m = exact(make_icosphere(3));
  RenderOptions o = front_view();
  const auto foot = m.scene().closest_point({0.0, 0.0, 1.0});
  const SurfacePoint start{Face{foot->face}, foot->bary};
  TraceOptions t;
  t.length = 0.6;
  t.step = Step::absolute(m.mean_edge_length() / 8);
  t.control = StepControl::fixed;
  std::vector<RenderPath> paths;
  for (const auto& [dir, index] : {std::pair{Vec3{1, 0, 0}, 0}, std::pair{Vec3{-1, 0, 0}, 1}}) {
    RenderPath& p = paths.emplace_back(RenderPath{{}, std::size_t(index), std::size_t(index), 0});
    for (const PathPoint& q : trace(m, Method::png1, start, dir, t).points) p.points.push_back(q.xyz);
  }
  o.groups = {PathStyle{.radius = {TubeRadius::Unit::pixels, 3.0}}};
  const auto [rx, ry] = project(o, normalize(Vec3{0.4, 0.0, 1.0}));    // on the path of direction 0
  const auto [cx, cy] = project(o, normalize(Vec3{-0.4, 0.0, 1.0}));   // direction 1
  o.color_by = ColorBy::direction;  // two directions: hues 0 (red) and 1/2 (cyan)
  const Image by_direction = render(m, paths, o);
  CHECK(dominated_by(by_direction.pixel(rx, ry), 0));
  const Rgb cyan = by_direction.pixel(cx, cy);
  CHECK((cyan[1] > cyan[0] + 80 && cyan[2] > cyan[0] + 80));
  o.color_by = ColorBy::group;  // one group: the palette's first colour, red
  const Image by_group = render(m, paths, o);
  CHECK(dominated_by(by_group.pixel(rx, ry), 0));
  CHECK(dominated_by(by_group.pixel(cx, cy), 0));
  o.groups[0].color = Rgb{0, 200, 0};
  const Image fixed = render(m, paths, o);
  CHECK(dominated_by(fixed.pixel(rx, ry), 1));
  CHECK(dominated_by(fixed.pixel(cx, cy), 1));
}

TEST_CASE("render: the checkerboard shows the exponential map's checks on a flat disc") {
  const Model m = make_model(make_disc(16, 64));
  const SurfacePoint seed = resolve_seed(m.mesh(), parse_seed("v:0"));
  ExpMapOptions e{.radius = 0.9, .directions = 90};
  e.trace.step = Step::absolute(m.mean_edge_length() / 4);
  e.trace.control = StepControl::fixed;
  ExpMap map = compute_expmap(m, seed, e);
  RenderOptions o;
  o.width = o.height = 300;
  o.eye = Vec3{0.0, 0.0, 3.0};
  o.target = Vec3{0.0, 0.0, 0.0};
  o.fov_degrees = 40.0;
  o.mesh_color = {200, 120, 60};
  o.checkerboard = Checkerboard{std::move(map.uv), 0.2};
  const Image image = render(m, {}, o);
  // On the plane uv = ((q - p).e0, (q - p).e1): the centre of check (i, j) is light when i + j is even.
  const Vec3 e0 = direction_at_angle(m, seed, 0.0), e1 = direction_at_angle(m, seed, 90.0);
  int light = 0, dark = 0;
  for (int i = -2; i < 2; ++i)
    for (int j = -2; j < 2; ++j) {
      const Vec3 q = (0.2 * (i + 0.5)) * e0 + (0.2 * (j + 0.5)) * e1;
      const auto [x, y] = project(o, q);
      const Rgb c = image.pixel(x, y);
      CAPTURE(i);
      CAPTURE(j);
      if ((i + j) % 2 == 0) {
        CHECK(scaled_from(c, o.checkerboard->light).first < 0.05);
        ++light;
      } else {
        CHECK(scaled_from(c, o.checkerboard->dark).first < 0.05);
        ++dark;
      }
    }
  CHECK(light == 8);
  CHECK(dark == 8);
  // Watertight: rays through the disc's many shared edges and vertices never slip through.
  std::size_t holes = 0;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) {
      const double wx = (x + 0.5 - 150.0) / 150.0 * 3.0 * std::tan(20.0 * std::acos(-1.0) / 180.0);
      const double wy = (150.0 - y - 0.5) / 150.0 * 3.0 * std::tan(20.0 * std::acos(-1.0) / 180.0);
      holes += std::hypot(wx, wy) < 0.95 && image.pixel(x, y) == o.background;
    }
  CHECK(holes == 0);
  // Beyond the radius the disc has no uv: the mesh colour.
  const auto [x, y] = project(o, Vec3{0.97, 0.0, 0.0});
  CHECK(scaled_from(image.pixel(x, y), o.mesh_color).first < 0.05);
}

TEST_CASE("render: the automatic camera frames the whole mesh") {
  const Model m = make_model(make_torus(40, 20, 1.0, 0.3));
  for (const Vec3& up : {Vec3{0, 1, 0}, Vec3{0, 0, 1}}) {
    RenderOptions o;
    o.width = 400;
    o.height = 250;
    o.up = up;
    const Camera c = resolve_camera(m.mesh(), o);
    o.eye = c.eye;
    o.target = c.target;
    int x0 = o.width, x1 = -1, y0 = o.height, y1 = -1;
    for (const Vec3& p : m.mesh().positions()) {
      const auto [x, y] = project(o, p);
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
      y0 = std::min(y0, y);
      y1 = std::max(y1, y);
    }
    CAPTURE(up.z);
    CHECK(x0 >= 0);
    CHECK(y0 >= 0);
    CHECK(x1 < o.width);
    CHECK(y1 < o.height);
    CHECK(std::max(double(x1 - x0) / o.width, double(y1 - y0) / o.height) > 0.85);  // and fills the frame
  }
}

TEST_CASE("render: the image does not depend on the thread count") {
  const Model m = exact(make_icosphere(3));
  const SurfacePoint start{Face{7}, {0.2, 0.3, 0.5}};
  TraceOptions t;
  t.length = 4.0;
  t.step = Step::absolute(m.mean_edge_length() / 8);
  t.control = StepControl::fixed;
  std::vector<RenderPath> paths;
  for (int k = 0; k < 12; ++k) {
    RenderPath& p = paths.emplace_back(RenderPath{{}, 0, std::size_t(k), 0});
    for (const PathPoint& q : trace(m, Method::png1, start, direction_at_angle(m, start, 30.0 * k), t).points)
      p.points.push_back(q.xyz);
  }
  RenderOptions o;
  o.width = 200;
  o.height = 150;
  o.wireframe = true;
  o.groups = {PathStyle{.dashed = true}};
  const tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, 8);
  o.threads = 1;
  const Image one = render(m, paths, o);
  o.threads = 2;
  CHECK(render(m, paths, o).rgb == one.rgb);
  o.threads = 5;
  CHECK(render(m, paths, o).rgb == one.rgb);
}

TEST_CASE("render: polylines are thinned to the tolerance, keeping their ends") {
  std::vector<Vec3> line;
  for (int k = 0; k <= 100; ++k) line.push_back({0.01 * k, k == 50 ? 0.02 : 0.0, 0.0});
  std::vector<Vec3> thin = line;
  simplify_polyline(thin, 1e-3);
  REQUIRE(thin.size() == 5);  // the ends, the spike and its two feet
  CHECK(thin.front() == line.front());
  CHECK(thin[2] == line[50]);
  CHECK(thin.back() == line.back());
  thin = line;
  simplify_polyline(thin, 0.05);  // the spike is within tolerance
  CHECK(thin.size() == 2);
}

TEST_CASE("render: paths files are read back as drawn, and refused for another mesh") {
  const Model m = exact(make_icosphere(2));
  const SurfacePoint start{Face{3}, {0.2, 0.3, 0.5}};
  TraceOptions t;
  t.length = 2.0;
  t.step = Step::absolute(m.mean_edge_length() / 4);
  t.control = StepControl::fixed;
  std::vector<TracedPath> traced;
  for (std::size_t d = 0; d < 3; ++d)
    traced.push_back({0, d, {}, trace(m, Method::png1, start, direction_at_angle(m, start, 100.0 * double(d)), t)});
  std::ostringstream json;
  write_paths(json, OutputFormat::json, {"ico", "png1", 2.0, t.step.value, true}, traced);
  const std::string file = test::write_temp("paths.json", json.str());
  const std::vector<RenderPath> read = read_paths_json(file, m.mesh(), 4);
  REQUIRE(read.size() == 3);
  for (std::size_t d = 0; d < 3; ++d) {
    CHECK(read[d].direction == d);
    CHECK(read[d].group == 4);
    REQUIRE(read[d].points.size() == traced[d].path.points.size());
    for (std::size_t k = 0; k < read[d].points.size(); ++k) CHECK(norm(read[d].points[k] - traced[d].path.points[k].xyz) < 1e-15);
  }
  CHECK_THROWS_WITH_AS(read_paths_json(file, exact(make_icosphere(1)).mesh()), doctest::Contains("another mesh"), InputError);
  CHECK_THROWS_WITH_AS(read_paths_json(file, exact(make_icosphere(3)).mesh()), doctest::Contains("another mesh"), InputError);
  for (const std::string& bad : {std::string("v 0 0 0\n"), std::string("[1, 2]"), std::string("{\"mesh\": \"m\"}"),
                                 std::string("{\"paths\": {\"a\": 1}}"), std::string("{\"paths\": [{\"seed\": 0}]}"),
                                 std::string("{\"paths\": [{\"seed\": 0, \"direction\": 0, \"points\": [{\"face\": 0}]}]}")}) {
    CAPTURE(bad);
    CHECK_THROWS_AS(read_paths_json(test::write_temp("bad.json", bad), m.mesh()), InputError);
  }
}

TEST_CASE("geotrace render and trace --render write PNGs of the requested size") {
  const std::string dir = test::temp_dir();
  const std::string mesh = write_obj(make_icosphere(2), "ico.obj");
  const test::CommandResult traced =
      run_geotrace("trace " + mesh + " --seed v:0 --directions 6 --length 2 --out " + dir + "/p.json --render " + dir +
                   "/t.png --render-width 160 --render-height 90");
  REQUIRE(traced.exit_code == 0);
  CHECK(png_size(dir + "/t.png") == std::array<std::uint32_t, 2>{160, 90});
  CHECK(std::filesystem::exists(dir + "/p.json"));
  const test::CommandResult only_picture =
      run_geotrace("trace " + mesh + " --seed v:0 --directions 6 --length 2 --render " + dir + "/u.png");
  REQUIRE(only_picture.exit_code == 0);
  CHECK(only_picture.out.empty());  // with --render and no --out, no points are written
  CHECK(png_size(dir + "/u.png") == std::array<std::uint32_t, 2>{1200, 800});
  const test::CommandResult rendered =
      run_geotrace("render " + mesh + " --paths " + dir + "/p.json --paths " + dir + "/p.json --tube-radius 0.02 " +
                   "--path-style dashed --path-style solid --out " + dir + "/r.png --width 321 --height 123 --wireframe " +
                   "--eye 3,1,2 --target 0,0,0 --up 0,0,1 --fov 35 --samples 9 --threads 2 --color-by seed " +
                   "--background 000000 --mesh-color '#808080'");
  CHECK(rendered.err.empty());
  REQUIRE(rendered.exit_code == 0);
  CHECK(png_size(dir + "/r.png") == std::array<std::uint32_t, 2>{321, 123});
  const test::CommandResult checks =
      run_geotrace("render " + mesh + " --checkerboard v:0 --radius 1 --checker-size 0.1 --out " + dir + "/c.png --width 64 --height 64");
  REQUIRE(checks.exit_code == 0);
  CHECK(png_size(dir + "/c.png") == std::array<std::uint32_t, 2>{64, 64});
}

TEST_CASE("geotrace render: bad options fail with one line and write no image") {
  const std::string dir = test::temp_dir();
  const std::string mesh = write_obj(make_icosphere(2), "ico.obj");
  const std::string other = write_obj(make_torus(12, 8, 1.0, 0.3), "torus.obj");
  const std::string paths = dir + "/p.json";
  REQUIRE(run_geotrace("trace " + mesh + " --seed v:0 --directions 4 --length 1 --out " + paths).exit_code == 0);
  const std::string out = dir + "/x.png";
  const std::string r = "render " + mesh + " --out " + out + " ";
  check_error(r + "--width 0", 1, "--width", out);
  check_error(r + "--height -5", 1, "--height", out);
  check_error(r + "--width 20000", 1, "--width", out);
  check_error(r + "--width abc", 2, "--width", out);
  check_error(r + "--samples 3", 1, "--samples", out);
  check_error(r + "--fov 180", 1, "--fov", out);
  check_error(r + "--fov 0", 1, "--fov", out);
  check_error(r + "--eye 1,1,1 --target 1,1,1", 1, "differ", out);
  check_error(r + "--eye 0,3,0 --target 0,0,0 --up 0,1,0", 1, "parallel", out);
  check_error(r + "--eye 0,nan,3", 1, "--eye", out);
  check_error(r + "--camera auto --eye 0,0,3", 2, "excludes", out);
  check_error(r + "--camera orbit", 2, "--camera", out);
  check_error(r + "--tube-radius 0", 1, "--tube-radius", out);
  check_error(r + "--tube-radius 2pt", 1, "--tube-radius", out);
  check_error(r + "--paths " + paths + " --tube-radius 1px --tube-radius 2px", 2, "--tube-radius", out);
  check_error(r + "--mesh-color red", 1, "RRGGBB", out);
  check_error(r + "--checkerboard v:0", 2, "--radius", out);
  check_error(r + "--checkerboard v:0 --radius 1 --checker-size 0", 1, "--checker-size", out);
  check_error(r + "--paths " + dir + "/missing.json", 1, "missing.json", out);
  check_error(r + "--paths " + mesh, 1, "not a geotrace paths file", out);
  check_error("render " + other + " --out " + out + " --paths " + paths, 1, "another mesh", out);
  check_error("render " + mesh + " --paths " + paths + " --out " + dir + "/no/such/folder/x.png", 1, "cannot write",
              dir + "/no/such/folder/x.png");
  check_error("render " + mesh + " --out " + dir + "/x.jpg", 1, "PNG", dir + "/x.jpg");
  check_error("render " + mesh + " --out " + dir, 1, "directory", out);
  check_error("trace " + mesh + " --seed v:0 --directions 4 --length 1 --render " + out + " --render-width 0", 1,
              "--render-width", out);
  check_error("trace " + mesh + " --seed v:0 --directions 4 --length 1 --render " + dir + "/none/x.png", 1, "cannot write",
              dir + "/none/x.png");
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) files += entry.is_regular_file();
  CHECK(files == 1);  // no temporary files left behind either
}
