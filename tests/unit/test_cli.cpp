#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "runtime/host/cli/args.hpp"
#include "runtime/host/cli/json_writer.hpp"
#include "runtime/host/cli/number_file.hpp"
#include "runtime/host/cli/summary_stats.hpp"

using namespace erm::cli;

TEST_CASE("JsonWriter writes valid, indented JSON") {
  std::ostringstream out;
  {
    JsonWriter json(out);
    json.begin_object().field("name", "a \"q\"\n").field("n", 3).field("x", 0.1);
    json.key("list").begin_array().value(1.5).null().value(true).end_array();
    json.key("empty").begin_object().end_object();
    json.field("nan", std::numeric_limits<double>::quiet_NaN());
    json.end_object();
  }
  REQUIRE(out.str() ==
          "{\n"
          "  \"name\": \"a \\\"q\\\"\\n\",\n"
          "  \"n\": 3,\n"
          "  \"x\": 0.1,\n"
          "  \"list\": [\n"
          "    1.5,\n"
          "    null,\n"
          "    true\n"
          "  ],\n"
          "  \"empty\": {},\n"
          "  \"nan\": null\n"
          "}\n");
}

TEST_CASE("JsonWriter prints doubles that read back exactly") {
  std::ostringstream out;
  { JsonWriter(out).value(35.65228549769429); }
  REQUIRE(std::stod(out.str()) == 35.65228549769429);
}

TEST_CASE("summary statistics use linear interpolation") {
  const auto s = summarize({5, 1, 4, 2, 3});
  REQUIRE(s.n == 5);
  REQUIRE(s.median == 3.0);
  REQUIRE(s.min == 1.0);
  REQUIRE(s.max == 5.0);
  REQUIRE(s.mean == 3.0);
  REQUIRE(s.p99 == Approx(4.96));  // position 0.99 * 4 = 3.96 between 4 and 5
}

TEST_CASE("Args parses options, flags and defaults, and names bad values") {
  Args args("tool", "summary");
  args.option("rho", "R", "level", "0.995").required("errors", "FILE", "input").flag("json", "json");
  const char* argv[] = {"tool", "--errors", "e.txt", "--rho=0.9", "--json"};
  REQUIRE(args.parse(5, argv));
  REQUIRE(args.get("errors") == "e.txt");
  REQUIRE(args.get_double("rho") == 0.9);
  REQUIRE(args.given("json"));

  Args bad("tool", "summary");
  bad.option("rho", "R", "level", "x").required("errors", "FILE", "input");
  const char* missing[] = {"tool"};
  REQUIRE_THROWS_WITH(bad.parse(1, missing), "missing --errors (see --help)");
  const char* unknown[] = {"tool", "--bogus"};
  REQUIRE_THROWS_WITH(bad.parse(2, unknown), "unknown option --bogus (see --help)");
  const char* ok[] = {"tool", "--errors", "f"};
  REQUIRE(bad.parse(3, ok));
  REQUIRE_THROWS_WITH(bad.get_double("rho"), "--rho: expected a number, got 'x'");
}

TEST_CASE("Args' usage lines up every line of an option's help in one column") {
  Args args("tool", "summary");
  args.option("distance", "M", "first line\nsecond line", "9").flag("a-very-long-flag-name-here", "one\ntwo");
  const std::string usage = args.usage();
  const std::string column(28, ' ');
  CHECK(usage.find("  --distance M              first line\n" + column + "second line (default 9)\n") != std::string::npos);
  CHECK(usage.find("  --a-very-long-flag-name-here\n" + column + "one\n" + column + "two\n") != std::string::npos);
}

TEST_CASE("split_list keeps the non-empty items in order") {
  REQUIRE(split_list("bo,random,,none,") == std::vector<std::string>{"bo", "random", "none"});
  REQUIRE(split_list("a=1;b=2", ';') == std::vector<std::string>{"a=1", "b=2"});
  REQUIRE(split_list("").empty());
}

TEST_CASE("parse_double is strict") {
  REQUIRE(parse_double("1.5").value() == 1.5);
  REQUIRE(parse_double("+2").value() == 2.0);
  REQUIRE(parse_double("-1e-3").value() == -0.001);
  REQUIRE_FALSE(parse_double(""));
  REQUIRE_FALSE(parse_double("1.5x"));
  REQUIRE_FALSE(parse_double("nan"));
  REQUIRE_FALSE(parse_double("inf"));
}

TEST_CASE("read_numbers reads lines or a CSV column and names the bad line") {
  const std::string path = "test_cli_numbers.csv";
  {
    std::ofstream f(path);
    f << "# comment\n"
         "tick,error\n"
         "1, 30.5\n"
         "\n"
         "2,31\n";
  }
  REQUIRE(read_numbers(path, "error") == std::vector<double>{30.5, 31.0});
  REQUIRE_THROWS_WITH(read_numbers(path), path + ":2: not a number: 'tick,error'");
  REQUIRE_THROWS_WITH(read_numbers(path, "e"), path + ":2: no column 'e' in the header");
  REQUIRE_THROWS_WITH(read_numbers("no_such_file.txt"), "no_such_file.txt: cannot open file: No such file or directory");
  std::remove(path.c_str());
}
