// A minimal test harness: TEST(name) { CHECK(...); } and RUN_TESTS() as main.
#pragma once

#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <string>
#include <vector>

namespace landing::test {

struct Case {
  const char* name;
  std::function<void()> body;
};

inline std::vector<Case>& cases() {
  static std::vector<Case> all;
  return all;
}

inline int& failures() {
  static int count = 0;
  return count;
}

inline std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

inline void fail(const char* file, int line, const std::string& what) {
  std::printf("  %s:%d: %s\n", file, line, what.c_str());
  ++failures();
}

struct Register {
  Register(const char* name, std::function<void()> body) { cases().push_back({name, std::move(body)}); }
};

inline int run_all() {
  int failed_cases = 0;
  for (const Case& c : cases()) {
    const int before = failures();
    try {
      c.body();
    } catch (const std::exception& e) {
      fail(c.name, 0, std::string("unexpected exception: ") + e.what());
    }
    const bool ok = failures() == before;
    failed_cases += ok ? 0 : 1;
    std::printf("%s %s\n", ok ? "PASS" : "FAIL", c.name);
  }
  std::printf("%d passed, %d failed\n", static_cast<int>(cases().size()) - failed_cases, failed_cases);
  return failed_cases == 0 ? 0 : 1;
}

}  // namespace landing::test

#define TEST(name)                                                   \
  static void name();                                                \
  static const landing::test::Register register_##name(#name, name); \
  static void name()

#define CHECK(cond) \
  ((cond) ? void(0) : landing::test::fail(__FILE__, __LINE__, "CHECK(" #cond ") failed"))

#define CHECK_NEAR(a, b, tol)                                                                               \
  do {                                                                                                      \
    const double a_ = (a), b_ = (b);                                                                        \
    if (!(std::fabs(a_ - b_) <= (tol))) {                                                                   \
      landing::test::fail(__FILE__, __LINE__,                                                               \
                          std::string(#a " = ") + landing::test::number(a_) + " != " #b " = " + landing::test::number(b_)); \
    }                                                                                                       \
  } while (0)

#define CHECK_THROWS(expr)                                                                       \
  do {                                                                                           \
    bool threw_ = false;                                                                         \
    try {                                                                                        \
      expr;                                                                                      \
    } catch (const std::exception&) {                                                            \
      threw_ = true;                                                                             \
    }                                                                                            \
    if (!threw_) landing::test::fail(__FILE__, __LINE__, "CHECK_THROWS(" #expr ") did not throw"); \
  } while (0)

#define RUN_TESTS() \
  int main() { return landing::test::run_all(); }
