// One CasADi-generated C function with its work arrays and memory slot.
#pragma once

#include <initializer_list>
#include <vector>

#include "ocp_descriptor.h"
#include "sparsity.hpp"

namespace landing {

class GeneratedFunction {
 public:
  explicit GeneratedFunction(const landing_ocp_function& f);
  ~GeneratedFunction();
  GeneratedFunction(GeneratedFunction&& other) noexcept;
  GeneratedFunction(const GeneratedFunction&) = delete;
  GeneratedFunction& operator=(const GeneratedFunction&) = delete;
  GeneratedFunction& operator=(GeneratedFunction&&) = delete;

  const char* name() const { return f_.name; }
  int n_in() const { return static_cast<int>(sparsity_in_.size()); }
  int n_out() const { return static_cast<int>(sparsity_out_.size()); }
  const Sparsity& sparsity_in(int i) const { return sparsity_in_.at(i); }
  const Sparsity& sparsity_out(int i) const { return sparsity_out_.at(i); }

  // Evaluates with one pointer per argument and result (nonzeros, in order).
  // Allocates nothing; returns false if the generated code reports an error.
  bool operator()(std::initializer_list<const double*> args, std::initializer_list<double*> results);

 private:
  landing_ocp_function f_;
  int mem_ = -1;  // -1: moved from
  std::vector<Sparsity> sparsity_in_, sparsity_out_;
  std::vector<const double*> arg_;
  std::vector<double*> res_;
  std::vector<landing_casadi_int> iw_;
  std::vector<double> w_;
};

}  // namespace landing
