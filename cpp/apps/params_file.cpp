#include "params_file.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

namespace landing {
namespace {

std::string trim(const std::string& s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string::npos) return "";
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

}  // namespace

std::vector<double> parse_numbers(const std::string& text) {
  std::istringstream in(text);
  std::vector<double> out;
  std::string word;
  while (in >> word) {
    if (word == "inf") {
      out.push_back(std::numeric_limits<double>::infinity());
    } else if (word == "-inf") {
      out.push_back(-std::numeric_limits<double>::infinity());
    } else {
      std::size_t used = 0;
      const double v = std::stod(word, &used);  // throws std::invalid_argument
      if (used != word.size() || !std::isfinite(v)) throw std::invalid_argument(word);
      out.push_back(v);
    }
  }
  return out;
}

ParamsFile ParamsFile::read(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ParamsError(path + ": cannot be opened");
  std::stringstream buffer;
  buffer << in.rdbuf();
  return parse(buffer.str(), path);
}

ParamsFile ParamsFile::parse(const std::string& text, const std::string& source) {
  ParamsFile file;
  file.source_ = source;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string content = trim(line.substr(0, line.find('#')));
    if (content.empty()) continue;
    const auto eq = content.find('=');
    if (eq == std::string::npos) {
      throw ParamsError(source + ":" + std::to_string(number) + ": expected `key = value`, got '" + content + "'");
    }
    const std::string key = trim(content.substr(0, eq));
    if (key.empty() || file.values_.count(key)) {
      throw ParamsError(source + ":" + std::to_string(number) + ": " + (key.empty() ? "empty key" : "repeated key " + key));
    }
    file.values_[key] = trim(content.substr(eq + 1));
    file.taken_[key] = false;
  }
  return file;
}

void ParamsFile::fail(const std::string& key, const std::string& what) const {
  throw ParamsError(source_ + ": " + key + ": " + what);
}

std::string ParamsFile::take(const std::string& key) {
  const auto it = values_.find(key);
  if (it == values_.end()) fail(key, "missing key");
  taken_[key] = true;
  return it->second;
}

std::vector<double> ParamsFile::numbers(const std::string& key, std::size_t size) {
  const std::string raw = take(key);
  std::vector<double> v;
  try {
    v = parse_numbers(raw);
  } catch (const std::exception&) {
    fail(key, "'" + raw + "' is not a list of numbers");
  }
  if (v.size() != size) fail(key, "expected " + std::to_string(size) + " numbers, got " + std::to_string(v.size()));
  return v;
}

double ParamsFile::number(const std::string& key) {
  const double v = numbers(key, 1)[0];
  if (!std::isfinite(v)) fail(key, "must be finite");
  return v;
}

int ParamsFile::integer(const std::string& key) {
  const double v = number(key);
  if (v != std::floor(v) || std::fabs(v) > 1e9) fail(key, "expected an integer");
  return static_cast<int>(v);
}

std::string ParamsFile::text(const std::string& key) {
  const std::string v = take(key);
  if (v.empty()) fail(key, "empty value");
  return v;
}

std::map<std::string, std::string> ParamsFile::take_prefix(const std::string& prefix) {
  std::map<std::string, std::string> out;
  for (auto& [key, value] : values_) {
    if (key.compare(0, prefix.size(), prefix) == 0) {
      out[key.substr(prefix.size())] = value;
      taken_[key] = true;
    }
  }
  return out;
}

void ParamsFile::finish() const {
  std::string unknown;
  for (const auto& [key, taken] : taken_) {
    if (!taken) unknown += (unknown.empty() ? "" : ", ") + key;
  }
  if (!unknown.empty()) throw ParamsError(source_ + ": unknown key(s): " + unknown);
}

}  // namespace landing
