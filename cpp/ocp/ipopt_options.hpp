// Ipopt options from a name -> value map, checked against Ipopt's registry.
#pragma once

#include <map>
#include <string>
#include <variant>

#include <IpIpoptApplication.hpp>

namespace landing {

using IpoptOption = std::variant<int, double, std::string>;
using IpoptOptions = std::map<std::string, IpoptOption>;

// "100" -> int, "1e-4" -> double, anything else -> string.
IpoptOption parse_ipopt_option(const std::string& text);

// Sets every option on `app`; an int is accepted for a real-valued option.
// Throws std::invalid_argument on an unknown option or a value Ipopt rejects.
void apply_ipopt_options(Ipopt::IpoptApplication& app, const IpoptOptions& options);

}  // namespace landing
