#include "ipopt_options.hpp"

#include <cstdlib>
#include <stdexcept>

namespace landing {

IpoptOption parse_ipopt_option(const std::string& text) {
  char* end = nullptr;
  const long integer = std::strtol(text.c_str(), &end, 10);
  if (!text.empty() && *end == '\0') return static_cast<int>(integer);
  const double real = std::strtod(text.c_str(), &end);
  if (!text.empty() && *end == '\0') return real;
  return text;
}

void apply_ipopt_options(Ipopt::IpoptApplication& app, const IpoptOptions& options) {
  for (const auto& [name, value] : options) {
    const Ipopt::SmartPtr<const Ipopt::RegisteredOption> registered = app.RegOptions()->GetOption(name);
    if (!Ipopt::IsValid(registered)) throw std::invalid_argument("unknown Ipopt option '" + name + "'");
    bool accepted = false;
    switch (registered->Type()) {
      case Ipopt::OT_Number:
        if (const double* d = std::get_if<double>(&value)) accepted = app.Options()->SetNumericValue(name, *d);
        if (const int* i = std::get_if<int>(&value)) accepted = app.Options()->SetNumericValue(name, *i);
        break;
      case Ipopt::OT_Integer:
        if (const int* i = std::get_if<int>(&value)) accepted = app.Options()->SetIntegerValue(name, *i);
        break;
      default:
        if (const std::string* s = std::get_if<std::string>(&value)) accepted = app.Options()->SetStringValue(name, *s);
    }
    if (!accepted) throw std::invalid_argument("Ipopt rejected the value of option '" + name + "'");
  }
}

}  // namespace landing
