// Checks on the ParamsError a piece of code throws.
#pragma once

#include <exception>
#include <string>

#include "check.hpp"
#include "params_file.hpp"

namespace landing::test {

// The message of the ParamsError `body` throws; "" (and a failed check) if it
// throws nothing or another type.
template <class Body>
std::string params_error(Body body) {
  try {
    body();
  } catch (const ParamsError& e) {
    return e.what();
  } catch (const std::exception& e) {
    fail(__FILE__, __LINE__, std::string("not a ParamsError: ") + e.what());
    return "";
  }
  fail(__FILE__, __LINE__, "no ParamsError");
  return "";
}

inline bool contains(const std::string& message, const std::string& word) {
  return message.find(word) != std::string::npos;
}

}  // namespace landing::test
