// Strict reader of a controller's parameter file (`key = v1 v2 ...` per line,
// '#' comments), as written by python/landing/run/controller_params.py.
// Every key must be taken exactly once: `finish()` reports the keys nobody
// asked for, and asking for a missing key or a value of the wrong shape throws
// an error that names the file and the key.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace landing {

class ParamsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ParamsFile {
 public:
  static ParamsFile read(const std::string& path);
  static ParamsFile parse(const std::string& text, const std::string& source);

  std::vector<double> numbers(const std::string& key, std::size_t size);
  double number(const std::string& key);
  int integer(const std::string& key);
  std::string text(const std::string& key);
  // All keys starting with `prefix`, with the prefix removed (each counts as taken).
  std::map<std::string, std::string> take_prefix(const std::string& prefix);
  // Throws if any key was never taken.
  void finish() const;
  // Throws ParamsError "<file>: <key>: <what>", for checks made by the caller.
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;

 private:
  std::string take(const std::string& key);

  std::string source_;
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> taken_;
};

// Numbers of a value string ("1 2 inf -inf"); throws std::invalid_argument.
std::vector<double> parse_numbers(const std::string& text);

}  // namespace landing
