#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "runtime/host/cli/number_file.hpp"  // InputError
#include "sim/render/lighting.hpp"
#include "sim/scenario/scenario.hpp"

using namespace erm::sim;
namespace fs = std::filesystem;

namespace {

// A minimal valid scenario; each malformed case below edits one thing in it.
const std::string kValid = R"({
  "format": "erm-scenario/1",
  "id": 1,
  "name": "test",
  "location": "A",
  "obstacle": {
    "type": "car",
    "lateral_offset_m": 0.0,
    "yaw_deg": 0,
    "parts": [{"box": {"size_m": [4.5, 1.8, 1.45], "offset_m": [0, 0, 0]}, "colour_rgb": [30, 160, 50]}]
  },
  "ego": {"start_distance_m": 60, "target_speed_kmh": 20},
  "manual_trigger_distance_m": 9,
  "randomisation": {
    "start_distance_m": [-10, 10], "lateral_offset_m": [-0.2, 0.2], "speed_kmh": [-1, 1],
    "sun_elevation_deg": [15, 75], "sun_azimuth_deg": [0, 360], "brightness": [0.8, 1.2], "haze": [0, 0.2]
  },
  "episode_s": 30,
  "paper": {"ule": 35, "replications_20kmh": 20, "replications_30kmh": 100,
            "success_pct": {"bo_20kmh": 80, "random_20kmh": 10, "bo_30kmh": 82, "random_30kmh": 5}}
}
)";

// A fresh directory under the system's temporary directory, removed afterwards; the process id
// keeps concurrent test runs apart.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("erm_test_scenario_" + std::to_string(::getpid()) + "_" + name)) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path file = path / name;
    std::ofstream(file) << text;
    return file.string();
  }
};

// kValid with the first occurrence of each `from` replaced by its `to` (which must be there: a
// typo in a test fails loudly rather than testing the valid file).
std::string edited(std::initializer_list<std::pair<std::string, std::string>> edits) {
  std::string text = kValid;
  for (const auto& [from, to] : edits) {
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  }
  return text;
}
std::string edited(const std::string& from, const std::string& to) { return edited({{from, to}}); }

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const erm::cli::InputError& e) {
    return e.what();
  }
  return "";
}

// The message loading `text` gives, with the file's path replaced by "bad.json".
std::string load_error(const std::string& text) {
  const TempDir dir("bad");
  const std::string path = dir.write("bad.json", text);
  std::string message = error_of([&] { load_scenario(path); });
  if (message.rfind(path, 0) == 0) message.replace(0, path.size(), "bad.json");
  return message;
}

}  // namespace

TEST_CASE("the nine committed scenarios load with the paper's Table D2 values") {
  const std::vector<Scenario> suite = load_suite(ERM_SCENARIO_DIR);
  REQUIRE(suite.size() == 9);
  struct Expected {
    char location;
    const char* type;
    double ule;
    int replications_30kmh;
    double bo_20, random_20, bo_30, random_30;  // Table 1 (METHOD.md section 7)
  };
  const Expected expected[9] = {{'A', "car", 35, 100, 80, 10, 82, 5},
                                {'B', "garbage_container", 38, 20, 65, 20, 90, 25},
                                {'B', "motorcycle", 38, 20, 75, 35, 75, 10},
                                {'C', "car", 38, 20, 75, 50, 80, 25},
                                {'C', "vending_machine", 38, 20, 75, 25, 85, 70},
                                {'D', "car", 29, 20, 45, 5, 55, 40},
                                {'D', "atm", 29, 20, 75, 30, 70, 25},
                                {'E', "car", 32, 40, 70, 25, 25, 7.5},
                                {'E', "street_sign", 32, 40, 80, 15, 57.5, 17.5}};
  for (std::size_t i = 0; i < suite.size(); ++i) {
    const Scenario& s = suite[i];
    INFO(s.source);
    CHECK(s.id == static_cast<int>(i) + 1);
    CHECK(s.location == expected[i].location);
    CHECK(s.obstacle.type == expected[i].type);
    CHECK(s.paper.ule == expected[i].ule);
    CHECK(s.paper.replications_20kmh == 20);
    CHECK(s.paper.replications_30kmh == expected[i].replications_30kmh);
    CHECK(s.paper.bo_20kmh_pct == expected[i].bo_20);
    CHECK(s.paper.random_20kmh_pct == expected[i].random_20);
    CHECK(s.paper.bo_30kmh_pct == expected[i].bo_30);
    CHECK(s.paper.random_30kmh_pct == expected[i].random_30);
    CHECK(s.ego.target_speed_kmh == 20.0);
    // METHOD.md D5: Test 2 triggers 12 m centre to centre in every scenario (1.44 s at 30 km/h,
    // as the paper's "about 8 m" detections at 20 km/h).
    CHECK(s.manual_trigger_distance_m == 12.0);
    REQUIRE_FALSE(s.obstacle.parts.empty());
    for (const ObstaclePart& part : s.obstacle.parts) {
      if (const auto* box = std::get_if<BoxShape>(&part.shape)) {
        CHECK(box->size_m.x > 0.0);
        CHECK(box->size_m.y > 0.0);
        CHECK(box->size_m.z > 0.0);
      } else {
        const auto& cylinder = std::get<CylinderShape>(part.shape);
        CHECK(cylinder.radius_m > 0.0);
        CHECK(cylinder.height_m > 0.0);
      }
    }
  }
}

TEST_CASE("the committed cars have a car's size and their named colour") {
  const std::vector<Scenario> suite = load_suite(ERM_SCENARIO_DIR);
  REQUIRE(suite.size() == 9);
  // The body is the first part; green, red, blue, orange are scenarios 1, 4, 6, 8.
  const std::pair<std::size_t, Rgb> cars[] = {{0, {30, 160, 50}}, {3, {200, 25, 25}}, {5, {25, 60, 200}}, {7, {245, 130, 20}}};
  for (const auto& [index, colour] : cars) {
    const ObstaclePart& body = suite[index].obstacle.parts.at(0);
    const auto& box = std::get<BoxShape>(body.shape);
    CHECK(box.size_m.x == Approx(4.5));
    CHECK(box.size_m.y == Approx(1.8));
    CHECK(body.colour.r == colour.r);
    CHECK(body.colour.g == colour.g);
    CHECK(body.colour.b == colour.b);
  }
}

TEST_CASE("a valid file loads every field") {
  const TempDir dir("ok");
  const Scenario s = load_scenario(dir.write("ok.json", edited(R"("target_speed_kmh": 20)", R"("target_speed_kmh": 25)")));
  CHECK(s.id == 1);
  CHECK(s.name == "test");
  CHECK(s.location == 'A');
  CHECK(s.obstacle.type == "car");
  REQUIRE(s.obstacle.parts.size() == 1);
  CHECK(std::holds_alternative<BoxShape>(s.obstacle.parts[0].shape));
  CHECK(s.obstacle.parts[0].colour.g == 160);
  CHECK(s.ego.start_distance_m == 60.0);
  CHECK(s.ego.target_speed_kmh == 25.0);
  CHECK(s.manual_trigger_distance_m == 9.0);
  CHECK(s.randomisation.haze.hi == Approx(0.2));
  CHECK(s.randomisation.sun_azimuth_deg.hi == 360.0);
  CHECK(s.episode_s == 30.0);
  CHECK(s.paper.replications_30kmh == 100);
}

TEST_CASE("target_speed_kmh defaults to 20; a cylinder part loads") {
  const TempDir dir("ok");
  std::string text = edited(R"(, "target_speed_kmh": 20)", "");
  const std::string box = R"({"box": {"size_m": [4.5, 1.8, 1.45], "offset_m": [0, 0, 0]}, "colour_rgb": [30, 160, 50]})";
  text.replace(text.find(box), box.size(),
               R"({"cylinder": {"radius_m": 0.04, "height_m": 2.5, "offset_m": [0.1, -0.2, 0.08]}, "colour_rgb": [1, 2, 3]})");
  const Scenario s = load_scenario(dir.write("ok.json", text));
  CHECK(s.ego.target_speed_kmh == 20.0);
  const auto& cylinder = std::get<CylinderShape>(s.obstacle.parts.at(0).shape);
  CHECK(cylinder.radius_m == 0.04);
  CHECK(cylinder.height_m == 2.5);
  CHECK(s.obstacle.parts[0].offset_m.y == -0.2);
  CHECK(s.obstacle.parts[0].offset_m.z == 0.08);
  CHECK(s.obstacle.parts[0].colour.b == 3);
}

TEST_CASE("malformed files: one line naming the file, the field and the problem") {
  CHECK(load_error(edited(R"(  "episode_s": 30,
)",
                          "")) == "bad.json: missing field 'episode_s'");
  CHECK(load_error(edited(R"("ego": {"start_distance_m": 60, )", R"("ego": {)")) ==
        "bad.json: ego: missing field 'start_distance_m'");
  CHECK(load_error(edited(R"("id": 1)", R"("id": "1")")) == "bad.json: id: expected a number, got a string");
  CHECK(load_error(edited(R"("id": 1)", R"("id": 1.5)")) == "bad.json: id: expected an integer, got 1.5");
  CHECK(load_error(edited("[-10, 10]", "{}")) == "bad.json: randomisation.start_distance_m: expected an array, got an object");
  CHECK(load_error(edited("[4.5, 1.8, 1.45]", "[4.5, 35, 1.45]")) ==
        "bad.json: obstacle.parts[0].box.size_m[1]: must be in [0.01, 20], got 35");
  CHECK(load_error(edited("[4.5, 1.8, 1.45]", "[4.5, 1.8]")) ==
        "bad.json: obstacle.parts[0].box.size_m: expected 3 elements, got 2");
  CHECK(load_error(edited("[4.5, 1.8, 1.45]", "[4.5, 0, 1.45]")) ==
        "bad.json: obstacle.parts[0].box.size_m[1]: must be in [0.01, 20], got 0");
  CHECK(load_error(edited(R"("offset_m": [0, 0, 0])", R"("offset_m": [0, 0, -0.5])")) ==
        "bad.json: obstacle.parts[0].box.offset_m[2]: must be in [0, 10], got -0.5");
  CHECK(load_error(edited(R"("lateral_offset_m": 0.0)", R"("lateral_offset_m": 2.5)")) ==
        "bad.json: obstacle.lateral_offset_m: must be in [-1.75, 1.75], got 2.5");
  CHECK(load_error(edited(R"("ule": 35)", R"("ule": -1)")) == "bad.json: paper.ule: must be in [0, 12288], got -1");
  CHECK(load_error(edited(R"("bo_30kmh": 82)", R"("bo_30kmh": 101)")) ==
        "bad.json: paper.success_pct.bo_30kmh: must be in [0, 100], got 101");
  CHECK(load_error(edited(R"("replications_30kmh": 100)", R"("replications_30kmh": 0)")) ==
        "bad.json: paper.replications_30kmh: must be in [1, 10000], got 0");
}

TEST_CASE("malformed files: ranges, unknown fields, location, colour, parts, format") {
  CHECK(load_error(edited(R"("haze": [0, 0.2])", R"("haze": [0.3, 0.1])")) ==
        "bad.json: randomisation.haze: lo must not exceed hi, got [0.3, 0.1]");
  CHECK(load_error(edited(R"("haze": [0, 0.2])", R"("haze": [0, 0.95])")) ==
        "bad.json: randomisation.haze[1]: must be in [0, 0.9], got 0.95");
  CHECK(load_error(edited(R"("haze": [0, 0.2])", R"("haze": [0, 0.2], "fog": [0, 1])")) ==
        "bad.json: randomisation: unknown field 'fog'");
  CHECK(load_error(edited(R"("episode_s": 30)", R"("episode_s": 30, "seed": 4)")) == "bad.json: unknown field 'seed'");
  CHECK(load_error(edited(R"("offset_m": [0, 0, 0])", R"("offset_m": [0, 0, 0], "mass_kg": 1)")) ==
        "bad.json: obstacle.parts[0].box: unknown field 'mass_kg'");
  CHECK(load_error(edited(R"("location": "A")", R"("location": "F")")) ==
        "bad.json: location: must be one of 'A'..'E', got 'F'");
  CHECK(load_error(edited(R"("location": "A")", R"("location": "AB")")) ==
        "bad.json: location: must be one of 'A'..'E', got 'AB'");
  CHECK(load_error(edited("[30, 160, 50]", "[30, 256, 50]")) ==
        "bad.json: obstacle.parts[0].colour_rgb[1]: must be in [0, 255], got 256");
  CHECK(load_error(edited("[30, 160, 50]", "[30, 160, 12.5]")) ==
        "bad.json: obstacle.parts[0].colour_rgb[2]: expected an integer, got 12.5");
  CHECK(load_error(edited(R"(, "colour_rgb": [30, 160, 50])", "")) ==
        "bad.json: obstacle.parts[0]: missing field 'colour_rgb'");
  const std::string part = R"([{"box": {"size_m": [4.5, 1.8, 1.45], "offset_m": [0, 0, 0]}, "colour_rgb": [30, 160, 50]}])";
  CHECK(load_error(edited(part, "[]")) == "bad.json: obstacle.parts: must have at least one part");
  CHECK(load_error(edited(part, R"([{"colour_rgb": [1, 2, 3]}])")) ==
        "bad.json: obstacle.parts[0]: expected exactly one of 'box' or 'cylinder'");
  CHECK(load_error(edited(R"("colour_rgb": [30, 160, 50])",
                          R"("colour_rgb": [30, 160, 50], "cylinder": {"radius_m": 1, "height_m": 1, "offset_m": [0, 0, 0]})")) ==
        "bad.json: obstacle.parts[0]: expected exactly one of 'box' or 'cylinder'");
  CHECK(load_error(edited(R"("type": "car")", R"("type": "Car 2")")) ==
        "bad.json: obstacle.type: must be lower-case letters and '_', got 'Car 2'");
  CHECK(load_error(edited(R"("name": "test")", R"("name": "")")) == "bad.json: name: must not be empty");
  CHECK(load_error(edited("erm-scenario/1", "erm-scenario/2")) ==
        "bad.json: format: unknown format 'erm-scenario/2' (expected 'erm-scenario/1')");
  CHECK(load_error("[1, 2]") == "bad.json: expected an object, got an array");
}

TEST_CASE("malformed files: relations between fields") {
  CHECK(load_error(edited({{R"("lateral_offset_m": 0.0)", R"("lateral_offset_m": 1.5)"},
                           {R"("lateral_offset_m": [-0.2, 0.2])", R"("lateral_offset_m": [-0.5, 0.5])"}})) ==
        "bad.json: randomisation.lateral_offset_m: the drawn offset reaches [1, 2] m, outside the lane [-1.75, 1.75]");
  CHECK(load_error(edited(R"("manual_trigger_distance_m": 9)", R"("manual_trigger_distance_m": 50)")) ==
        "bad.json: randomisation.start_distance_m: the nearest start, 50 m, is not beyond manual_trigger_distance_m (50 m)");
  CHECK(load_error(edited(R"("target_speed_kmh": 20)", R"("target_speed_kmh": 1)")) ==
        "bad.json: randomisation.speed_kmh: the slowest drawn speed, 0 km/h, is below 1 km/h");
  CHECK(load_error(edited(R"("episode_s": 30)", R"("episode_s": 10)")) ==
        "bad.json: episode_s: too short: the farthest start, 70 m at 19 km/h, needs 14 s");
  CHECK(load_error(edited(R"("sun_azimuth_deg": [0, 360])", R"("sun_azimuth_deg": [-90, 360])")) ==
        "bad.json: randomisation.sun_azimuth_deg: must span at most 360 degrees");
}

TEST_CASE("JSON syntax errors carry the parser's line and column") {
  CHECK(load_error("{\n  \"format\": \"erm-scenario/1\",\n}\n") == "bad.json:3:1: trailing comma before '}'");
  CHECK(load_error(edited(R"("id": 1,)", R"("id": 01,)")) == "bad.json:3:9: leading zeros are not allowed");
}

TEST_CASE("load_suite: sorted by id, ids unique, only scenario_*.json") {
  const TempDir dir("ok");
  dir.write("scenario_b.json", edited(R"("id": 1)", R"("id": 7)"));
  dir.write("scenario_a.json", edited(R"("id": 1)", R"("id": 3)"));
  dir.write("notes.json", "not even JSON");
  const std::vector<Scenario> suite = load_suite(dir.path.string());
  REQUIRE(suite.size() == 2);
  CHECK(suite[0].id == 3);
  CHECK(suite[1].id == 7);

  const std::string second = dir.write("scenario_c.json", edited(R"("id": 1)", R"("id": 3)"));
  CHECK(error_of([&] { load_suite(dir.path.string()); }) ==
        second + ": id: 3 is also the id of " + (dir.path / "scenario_a.json").string());

  const TempDir empty("empty");
  CHECK(error_of([&] { load_suite(empty.path.string()); }) == empty.path.string() + ": no scenario_*.json files");
  CHECK(error_of([&] { load_suite((empty.path / "nope").string()); }) ==
        (empty.path / "nope").string() + ": not a directory");
}

// METHOD.md D3: the paper suite has one fixed light; the robustness suite draws it per run.
TEST_CASE("suites: the paper suite's light is fixed, the robustness suite's the same scenarios drawn") {
  const std::vector<Scenario> paper = load_suite(ERM_SCENARIO_DIR);
  const std::vector<Scenario> robustness = load_suite(std::string(ERM_SCENARIO_DIR) + "/robustness");
  REQUIRE(paper.size() == 9);
  REQUIRE(robustness.size() == 9);
  for (std::size_t i = 0; i < paper.size(); ++i) {
    INFO("scenario " << paper[i].id);
    CHECK(robustness[i].id == paper[i].id);
    CHECK(robustness[i].obstacle.parts.size() == paper[i].obstacle.parts.size());
    CHECK(robustness[i].manual_trigger_distance_m == paper[i].manual_trigger_distance_m);
    for (std::uint32_t rep = 0; rep < 20; ++rep) {
      const ScenarioDraw d = draw(paper[i], 1, rep);
      REQUIRE(d.sun_elevation_deg == FixedLight::sun_elevation_deg);
      REQUIRE(d.sun_azimuth_deg == FixedLight::sun_azimuth_deg);
      REQUIRE(d.brightness == FixedLight::brightness);
      REQUIRE(d.haze == FixedLight::haze);
      // The same placement in both suites: only the light differs.
      const ScenarioDraw drawn = draw(robustness[i], 1, rep);
      REQUIRE(drawn.start_distance_m == d.start_distance_m);
      REQUIRE(drawn.lateral_offset_m == d.lateral_offset_m);
    }
    CHECK(draw(robustness[i], 1, 0).sun_azimuth_deg != draw(robustness[i], 1, 1).sun_azimuth_deg);
  }
}

TEST_CASE("draw: reproducible, varied, within the ranges, centred") {
  const std::vector<Scenario> suite = load_suite(std::string(ERM_SCENARIO_DIR) + "/robustness");  // drawn light
  const Scenario& s = suite.at(0);
  const Randomisation& r = s.randomisation;

  const ScenarioDraw a = draw(s, 42, 3);
  const ScenarioDraw b = draw(s, 42, 3);
  CHECK(a.start_distance_m == b.start_distance_m);
  CHECK(a.haze == b.haze);
  CHECK(a.noise_seed == b.noise_seed);
  CHECK(draw(s, 42, 4).start_distance_m != a.start_distance_m);
  CHECK(draw(s, 43, 3).start_distance_m != a.start_distance_m);
  CHECK(draw(suite.at(1), 42, 3).sun_azimuth_deg != a.sun_azimuth_deg);  // the id is part of the key

  // Uniform on [lo, hi]: the mean of n draws has standard deviation (hi - lo) / sqrt(12 n),
  // 0.65 % of the width for n = 2000; the tolerance, 3 % of the width, is 4.6 of those.
  constexpr std::uint32_t n = 2000;
  struct Sum {
    double start = 0, lateral = 0, speed = 0, elevation = 0, azimuth = 0, brightness = 0, haze = 0;
  } sum;
  for (std::uint32_t i = 0; i < n; ++i) {
    const ScenarioDraw d = draw(s, 7, i);
    const auto within = [](double v, double lo, double hi) { return v >= lo && v <= hi; };
    REQUIRE(within(d.start_distance_m - s.ego.start_distance_m, r.start_distance_m.lo, r.start_distance_m.hi));
    REQUIRE(within(d.lateral_offset_m - s.obstacle.lateral_offset_m, r.lateral_offset_m.lo, r.lateral_offset_m.hi));
    REQUIRE(within(d.speed_offset_kmh, r.speed_kmh.lo, r.speed_kmh.hi));
    REQUIRE(d.speed_kmh == s.ego.target_speed_kmh + d.speed_offset_kmh);
    REQUIRE(within(d.sun_elevation_deg, r.sun_elevation_deg.lo, r.sun_elevation_deg.hi));
    REQUIRE(within(d.sun_azimuth_deg, r.sun_azimuth_deg.lo, r.sun_azimuth_deg.hi));
    REQUIRE(within(d.brightness, r.brightness.lo, r.brightness.hi));
    REQUIRE(within(d.haze, r.haze.lo, r.haze.hi));
    sum.start += d.start_distance_m;
    sum.lateral += d.lateral_offset_m;
    sum.speed += d.speed_offset_kmh;
    sum.elevation += d.sun_elevation_deg;
    sum.azimuth += d.sun_azimuth_deg;
    sum.brightness += d.brightness;
    sum.haze += d.haze;
  }
  const auto centred = [&](double total, double nominal, Range range) {
    const double centre = nominal + (range.lo + range.hi) / 2.0;
    return std::abs(total / n - centre) <= 0.03 * (range.hi - range.lo);
  };
  CHECK(centred(sum.start, s.ego.start_distance_m, r.start_distance_m));
  CHECK(centred(sum.lateral, s.obstacle.lateral_offset_m, r.lateral_offset_m));
  CHECK(centred(sum.speed, 0.0, r.speed_kmh));
  CHECK(centred(sum.elevation, 0.0, r.sun_elevation_deg));
  CHECK(centred(sum.azimuth, 0.0, r.sun_azimuth_deg));
  CHECK(centred(sum.brightness, 0.0, r.brightness));
  CHECK(centred(sum.haze, 0.0, r.haze));
}

TEST_CASE("draw: an empty range gives its one value") {
  const TempDir dir("ok");
  const Scenario s = load_scenario(dir.write("ok.json", edited(R"("haze": [0, 0.2])", R"("haze": [0.1, 0.1])")));
  for (std::uint32_t i = 0; i < 100; ++i) CHECK(draw(s, 1, i).haze == 0.1);
}
