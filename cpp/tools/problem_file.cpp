#include "problem_file.hpp"

#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace landing {

namespace {

std::vector<double> read_numbers(std::istringstream& in) {
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    values.push_back(std::strtod(token.c_str(), &end));
    if (*end != '\0') throw std::runtime_error("not a number: '" + token + "'");
  }
  return values;
}

std::string read_word(std::istringstream& in) {
  std::string word;
  if (!(in >> word)) throw std::runtime_error("a name is missing");
  return word;
}

double read_one(std::istringstream& in) {
  const std::vector<double> v = read_numbers(in);
  if (v.size() != 1) throw std::runtime_error("expected one number");
  return v[0];
}

Block read_block(std::istringstream& in) {
  static const std::map<std::string, Block> blocks = {
      {"state", Block::state}, {"input", Block::input}, {"goal", Block::goal}};
  const auto it = blocks.find(read_word(in));
  if (it == blocks.end()) throw std::runtime_error("expected state, input or goal");
  return it->second;
}

Bounds& bounds_of(ProblemFile& f, Block block) {
  for (auto& [b, bounds] : f.bounds) {
    if (b == block) return bounds;
  }
  f.bounds.push_back({block, {}});
  return f.bounds.back().second;
}

void read_entry(const std::string& key, std::istringstream& in, ProblemFile& f) {
  if (key == "vehicle") {
    f.vehicle = read_word(in);
  } else if (key == "horizon") {
    f.horizon = static_cast<int>(read_one(in));
  } else if (key == "param" || key == "stage_param") {
    const std::string name = read_word(in);
    (key == "param" ? f.params : f.stage_params).push_back({name, read_numbers(in)});
  } else if (key == "sample") {
    const std::vector<double> v = read_numbers(in);
    if (v.size() != 2) throw std::runtime_error("a sample is a time and a weight");
    f.sample_times.push_back(v[0]);
    f.sample_weights.push_back(v[1]);
  } else if (key == "sample_group") {
    f.sample_group = read_word(in);
  } else if (key == "x_init") {
    f.x_init = read_numbers(in);
  } else if (key == "lower" || key == "upper") {
    Bounds& b = bounds_of(f, read_block(in));
    (key == "lower" ? b.lower : b.upper) = read_numbers(in);
  } else if (key == "option" || key == "warm_option") {
    const std::string name = read_word(in);
    (key == "option" ? f.options : f.warm_options)[name] = parse_ipopt_option(read_word(in));
  } else if (key == "cold_input") {
    f.cold_input = read_numbers(in);
  } else if (key == "cold_goal") {
    f.cold_goal = read_numbers(in);
  } else if (key == "point") {
    f.point = read_numbers(in);
  } else if (key == "lambda") {
    f.lambda = read_numbers(in);
  } else if (key == "obj_factor") {
    f.obj_factor = read_one(in);
  } else if (key == "shift") {
    f.shift = read_one(in);
  } else if (key == "repeats") {
    f.repeats = static_cast<int>(read_one(in));
  } else if (key == "start_w") {
    f.start.w = read_numbers(in);
  } else if (key == "start_z_lower") {
    f.start.z_lower = read_numbers(in);
  } else if (key == "start_z_upper") {
    f.start.z_upper = read_numbers(in);
  } else if (key == "start_lambda") {
    f.start.lambda = read_numbers(in);
  } else if (key == "start_warm") {
    const double warm = read_one(in);
    if (warm != 0 && warm != 1) throw std::runtime_error("start_warm is 0 or 1");
    f.start_warm = warm == 1;
  } else {
    throw std::runtime_error("unknown key '" + key + "'");
  }
}

}  // namespace

ProblemFile read_problem_file(const std::string& path) {
  std::ifstream file(path);
  if (!file) throw std::runtime_error("cannot open " + path);
  ProblemFile f;
  std::string line;
  for (int number = 1; std::getline(file, line); ++number) {
    std::istringstream in(line);
    std::string key;
    if (!(in >> key) || key[0] == '#') continue;
    try {
      read_entry(key, in, f);
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": " + e.what());
    }
  }
  return f;
}

void configure_instance(const ProblemFile& f, OcpInstance& instance) {
  for (const auto& [name, values] : f.params) instance.set_param(name, values);
  for (const auto& [name, values] : f.stage_params) instance.set_stage_param(name, values);
  instance.set_samples(f.sample_times, f.sample_weights, instance.problem().group_index(f.sample_group));
  for (const auto& [block, b] : f.bounds) instance.set_bounds(block, b.lower, b.upper);
  if (!f.x_init.empty()) instance.set_initial_state(f.x_init);
}

}  // namespace landing
