// The scene reader's checked JSON access: every malformed value is a scene_error whose path() is the
// JSON pointer of the value and whose message says what was expected; unknown keys are rejected;
// syntax errors name line and column.
#include <anydim/scene.hpp>

#include <doctest/doctest.h>
#include <functional>
#include <string>

#if defined(ANYDIM_HAS_JSON)
using namespace anydim;

namespace {
struct Case {
  const char* json;
  std::function<void(const JsonNode&)> read;
  const char* path;    // expected scene_error::path()
  const char* message; // a substring of what()
};

void expect_error(const Case& c) {
  const nlohmann::json j = parse_json_text(c.json);
  INFO("scene " << std::string(c.json));
  try {
    c.read(JsonNode(j));
    FAIL("no error");
  } catch (const scene_error& e) {
    CHECK(e.path() == c.path);
    INFO("error: " << std::string(e.what()));
    CHECK(std::string(e.what()).find(c.message) != std::string::npos);
    CHECK(std::string(e.what()).rfind(std::string(c.path).empty() ? "/" : c.path, 0) == 0); // starts with it
  }
}
} // namespace

TEST_CASE("JsonNode: each malformed value is a scene_error naming its JSON pointer") {
  const Case cases[] = {
      {R"({})", [](const JsonNode& r) { (void)r["meshes"]; }, "", "missing key \"meshes\""},
      {R"([])", [](const JsonNode& r) { (void)r["meshes"]; }, "", "must be an object (got array)"},
      {R"({"a": {"young": "soft"}})", [](const JsonNode& r) { (void)r["a"]["young"].positive(); }, "/a/young",
       "must be a number (got string)"},
      {R"({"young": -3})", [](const JsonNode& r) { (void)r["young"].positive(); }, "/young",
       "must be > 0 (got -3)"},
      {R"({"young": 0})", [](const JsonNode& r) { (void)r["young"].positive(); }, "/young", "must be > 0"},
      {R"({"d": -1e-9})", [](const JsonNode& r) { (void)r["d"].non_negative(); }, "/d", "must be >= 0"},
      {R"({"nu": 0.5})", [](const JsonNode& r) { (void)r["nu"].in_range(-1.0, 0.4999); }, "/nu",
       "must be in [-1, 0.4999] (got 0.5)"},
      {R"({"n": 2.5})", [](const JsonNode& r) { (void)r["n"].integer(1, 10); }, "/n",
       "must be an integer (got 2.5)"},
      {R"({"n": true})", [](const JsonNode& r) { (void)r["n"].integer(1, 10); }, "/n",
       "must be an integer (got boolean)"},
      {R"({"n": 0})", [](const JsonNode& r) { (void)r["n"].integer(1, 10); }, "/n",
       "must be in [1, 10] (got 0)"},
      {R"({"n": 18446744073709551615})", [](const JsonNode& r) { (void)r["n"].integer(1, 10); }, "/n",
       "must be in [1, 10] (got 18446744073709551615)"},
      {R"({"n": -9223372036854775808})", [](const JsonNode& r) { (void)r["n"].integer(1, 10); }, "/n",
       "must be in [1, 10]"},
      {R"({"on": 1})", [](const JsonNode& r) { (void)r["on"].boolean(); }, "/on",
       "must be true or false (got number)"},
      {R"({"model": 3})", [](const JsonNode& r) { (void)r["model"].string(); }, "/model",
       "must be a string (got number)"},
      {R"({"model": "plate"})",
       [](const JsonNode& r) {
         (void)r["model"].choice({"rod", "shell", "solid"});
       },
       "/model", "\"plate\" is not one of rod, shell, solid"},
      {R"({"g": [0, -9.81]})", [](const JsonNode& r) { (void)r["g"].vec3(); }, "/g",
       "must be an array of 3 numbers (got 2 elements)"},
      {R"({"g": {"x": 0}})", [](const JsonNode& r) { (void)r["g"].vec3(); }, "/g",
       "must be an array of 3 numbers (got object)"},
      {R"({"g": [0, "down", 0]})", [](const JsonNode& r) { (void)r["g"].vec3(); }, "/g/1",
       "must be a number (got string)"},
      {R"({"meshes": [{"cells": 4}, {"cells": -4}]})",
       [](const JsonNode& r) {
         for (const JsonNode& m : r["meshes"].elements())
           (void)m["cells"].integer(1, 1 << 20);
       },
       "/meshes/1/cells", "must be in [1, 1048576] (got -4)"},
      {R"({"meshes": {"cells": 4}})", [](const JsonNode& r) { (void)r["meshes"].elements(); }, "/meshes",
       "must be an array (got object)"},
      {R"({"p": [1, 2]})", [](const JsonNode& r) { (void)r["p"].at(2); }, "/p",
       "has 2 elements, element 2 is needed"},
      {R"({"a/b": {"c~d": -1}})", [](const JsonNode& r) { (void)r["a/b"]["c~d"].positive(); }, "/a~1b/c~0d",
       "must be > 0"},
      {R"({"young": 1, "yuong": 2})",
       [](const JsonNode& r) {
         (void)r["young"].positive();
         (void)r.optional("poisson");
         r.finish();
       },
       "/yuong", "unknown key (known here: poisson, young)"},
      {R"({"m": {"young": 1, "extra": null}})",
       [](const JsonNode& r) {
         const JsonNode m = r["m"];
         (void)m["young"].positive();
         m.finish();
       },
       "/m/extra", "unknown key (known here: young)"},
      {R"({"x": null})", [](const JsonNode& r) { (void)r["x"].number(); }, "/x",
       "must be a number (got null)"},
  };
  for (const Case& c : cases)
    expect_error(c);
  CHECK(std::size(cases) >= 24);
}

TEST_CASE("JsonNode: well-formed values read back; optional keys and finish()") {
  const nlohmann::json j = parse_json_text(
      R"({"young": 2e6, "cells": 8, "model": "shell", "g": [0, 0, -9.81], "on": false, "list": [1, 2]})");
  const JsonNode r(j);
  CHECK(r["young"].positive() == 2e6);
  CHECK(r["cells"].integer(1, 100) == 8);
  CHECK(r["model"].choice({"rod", "shell"}) == "shell");
  CHECK(r["g"].vec3() == Vec3(0, 0, -9.81));
  CHECK(r["on"].boolean() == false);
  CHECK(r["list"].size() == 2);
  CHECK(r["list"].at(1).integer(0, 5) == 2);
  CHECK(!r.optional("poisson").has_value());
  r.finish(); // every key was read
  CHECK(r["list"].at(0).path() == "/list/0");
}

TEST_CASE(
    "parse_json_text / parse_json_file: syntax errors name line and column, missing files are io_errors") {
  try {
    (void)parse_json_text("{\n  \"a\": 1,\n  \"b\": ]\n}", "scene.json");
    FAIL("no error");
  } catch (const scene_error& e) {
    INFO(std::string(e.what()));
    CHECK(std::string(e.what()).find("scene.json:3:8") != std::string::npos);
  }
  CHECK_THROWS_WITH_AS((void)parse_json_text(R"({"x": 1e999})", "big.json"),
                       doctest::Contains("big.json: invalid JSON"), scene_error);
  CHECK_THROWS_AS((void)parse_json_file("/nonexistent/dir/scene.json"), io_error);
}
#endif
