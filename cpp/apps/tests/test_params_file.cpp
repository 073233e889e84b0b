// ParamsFile: the strict reader of the controllers' parameter files.
#include <cmath>
#include <string>

#include "check.hpp"
#include "params_error.hpp"
#include "params_file.hpp"

using namespace landing;
using landing::test::contains;
using landing::test::params_error;

namespace {

const char* const kSource = "cooperative_uav.params";

}  // namespace

TEST(comments_blank_lines_and_spacing_are_ignored) {
  ParamsFile file = ParamsFile::parse(
      "# a header comment\n"
      "\n"
      "   \t\n"
      "horizon_steps = 20   # trailing comment\n"
      "  param.Q=1000.0 1000.0 100.0\r\n"
      "vehicle = uav\n",
      kSource);
  CHECK(file.integer("horizon_steps") == 20);
  CHECK(file.numbers("param.Q", 3) == (std::vector<double>{1000.0, 1000.0, 100.0}));
  CHECK(file.text("vehicle") == "uav");
  file.finish();
}

TEST(inf_and_minus_inf_are_numbers_but_not_finite_scalars) {
  ParamsFile file = ParamsFile::parse("bounds.x_lower = -inf -10.0 -0.0\nbounds.x_upper = inf\n", kSource);
  const std::vector<double> lower = file.numbers("bounds.x_lower", 3);
  CHECK(std::isinf(lower[0]) && lower[0] < 0);
  CHECK(lower[1] == -10.0);
  CHECK(lower[2] == 0.0 && std::signbit(lower[2]));
  const std::string message = params_error([&] { file.number("bounds.x_upper"); });
  CHECK(contains(message, kSource) && contains(message, "bounds.x_upper"));
}

TEST(a_missing_key_names_the_file_and_the_key) {
  ParamsFile file = ParamsFile::parse("vehicle = uav\n", kSource);
  const std::string message = params_error([&] { file.number("control_period"); });
  CHECK(contains(message, kSource) && contains(message, "control_period"));
}

TEST(a_repeated_key_names_the_file_and_the_key) {
  const std::string message =
      params_error([] { ParamsFile::parse("landing.eps2 = 0.1\nlanding.eps3 = 0.2\nlanding.eps2 = 0.3\n", kSource); });
  CHECK(contains(message, kSource) && contains(message, "landing.eps2"));
  CHECK(contains(message, ":3:"));  // the line of the repeat
}

TEST(a_line_without_equals_or_key_is_malformed) {
  const std::string no_equals = params_error([] { ParamsFile::parse("vehicle = uav\nhorizon_steps 20\n", kSource); });
  CHECK(contains(no_equals, kSource) && contains(no_equals, ":2:") && contains(no_equals, "horizon_steps 20"));
  const std::string no_key = params_error([] { ParamsFile::parse(" = 20\n", kSource); });
  CHECK(contains(no_key, kSource) && contains(no_key, ":1:"));
}

TEST(a_wrong_count_of_numbers_names_the_file_and_the_key) {
  ParamsFile file = ParamsFile::parse("param.Q = 1000.0 1000.0\nparam.R = 0.1 0.1 0.1 0.1 0.1\nparam.W =\n", kSource);
  for (const char* key : {"param.Q", "param.R", "param.W"}) {
    const std::string message = params_error([&] { file.numbers(key, 3); });
    CHECK(contains(message, kSource) && contains(message, key));
  }
}

TEST(a_word_that_is_not_a_number_names_the_file_and_the_key) {
  for (const char* value : {"1000.0 x", "10m", "nan", "1e999", "1,5", "--1"}) {
    ParamsFile file = ParamsFile::parse(std::string("param.h_d = ") + value + "\n", kSource);
    const std::string message = params_error([&] { file.numbers("param.h_d", 1); });
    const bool named = contains(message, kSource) && contains(message, "param.h_d");
    if (!named) std::printf("  value '%s': '%s'\n", value, message.c_str());
    CHECK(named);
  }
}

TEST(an_integer_key_rejects_a_fraction) {
  ParamsFile file = ParamsFile::parse("horizon_steps = 20.5\nmax_iter = 3e10\nexact = 20.0\n", kSource);
  for (const char* key : {"horizon_steps", "max_iter"}) {
    const std::string message = params_error([&] { file.integer(key); });
    CHECK(contains(message, kSource) && contains(message, key));
  }
  CHECK(file.integer("exact") == 20);
}

TEST(finish_names_every_key_never_taken) {
  ParamsFile file = ParamsFile::parse("vehicle = uav\nlanding.eps9 = 1\nextra_thing = 2\nipopt.tol = 1e-4\n", kSource);
  file.text("vehicle");
  CHECK(file.take_prefix("ipopt.") == (std::map<std::string, std::string>{{"tol", "1e-4"}}));
  const std::string message = params_error([&] { file.finish(); });
  CHECK(contains(message, kSource) && contains(message, "landing.eps9") && contains(message, "extra_thing"));
  CHECK(!contains(message, "vehicle") && !contains(message, "ipopt.tol"));
}

TEST(an_unreadable_file_names_its_path) {
  const std::string message = params_error([] { ParamsFile::read("/nonexistent/usv.params"); });
  CHECK(contains(message, "/nonexistent/usv.params"));
}

RUN_TESTS()
