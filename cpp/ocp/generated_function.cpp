#include "generated_function.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace landing {

GeneratedFunction::GeneratedFunction(const landing_ocp_function& f) : f_(f) {
  f_.incref();
  mem_ = f_.checkout();
  for (landing_casadi_int i = 0; i < f_.n_in(); ++i) sparsity_in_.push_back(Sparsity::from_casadi(f_.sparsity_in(i)));
  for (landing_casadi_int i = 0; i < f_.n_out(); ++i) sparsity_out_.push_back(Sparsity::from_casadi(f_.sparsity_out(i)));
  landing_casadi_int sz_arg = 0, sz_res = 0, sz_iw = 0, sz_w = 0;
  if (f_.work(&sz_arg, &sz_res, &sz_iw, &sz_w) != 0) {
    throw std::runtime_error(std::string("work size query failed for ") + f_.name);
  }
  arg_.assign(std::max<landing_casadi_int>(sz_arg, f_.n_in()), nullptr);
  res_.assign(std::max<landing_casadi_int>(sz_res, f_.n_out()), nullptr);
  iw_.resize(sz_iw);
  w_.resize(sz_w);
}

GeneratedFunction::~GeneratedFunction() {
  if (mem_ < 0) return;
  f_.release(mem_);
  f_.decref();
}

GeneratedFunction::GeneratedFunction(GeneratedFunction&& other) noexcept
    : f_(other.f_),
      mem_(other.mem_),
      sparsity_in_(std::move(other.sparsity_in_)),
      sparsity_out_(std::move(other.sparsity_out_)),
      arg_(std::move(other.arg_)),
      res_(std::move(other.res_)),
      iw_(std::move(other.iw_)),
      w_(std::move(other.w_)) {
  other.mem_ = -1;
}

bool GeneratedFunction::operator()(std::initializer_list<const double*> args, std::initializer_list<double*> results) {
  if (static_cast<int>(args.size()) != n_in() || static_cast<int>(results.size()) != n_out()) {
    throw std::logic_error(std::string(f_.name) + " called with the wrong number of arguments or results");
  }
  std::copy(args.begin(), args.end(), arg_.begin());
  std::copy(results.begin(), results.end(), res_.begin());
  return f_.eval(arg_.data(), res_.data(), iw_.data(), w_.data(), mem_) == 0;
}

}  // namespace landing
