// Where each stage's variables and constraints sit in the multiple-shooting NLP
// (order fixed by python/landing/ocp/definition.py):
//   w = [goal, x_0, u_0, ..., x_{N-1}, u_{N-1}, x_N]
//   g = [x_0 - x_init, (f_k - x_{k+1}, h_k) for k < N, h_terminal, h_goal]
#pragma once

#include "ocp_problem.hpp"

namespace landing {

struct NlpLayout {
  NlpLayout(const OcpProblem& problem, int horizon)
      : nx(problem.nx()),
        nu(problem.nu()),
        ngoal(problem.ngoal()),
        horizon(horizon),
        nh_stage(problem.nh(LANDING_OCP_STAGE)),
        nh_terminal(problem.nh(LANDING_OCP_TERMINAL)),
        nh_goal(problem.nh(LANDING_OCP_GOAL)) {}

  int nx, nu, ngoal, horizon, nh_stage, nh_terminal, nh_goal;

  int goal() const { return 0; }
  int x(int k) const { return ngoal + k * (nx + nu); }
  int u(int k) const { return x(k) + nx; }
  int n_w() const { return x(horizon) + nx; }

  int init_rows() const { return 0; }
  int stage_rows(int k) const { return nx + k * (nx + nh_stage); }
  int terminal_rows() const { return stage_rows(horizon); }
  int goal_rows() const { return terminal_rows() + nh_terminal; }
  int n_g() const { return goal_rows() + nh_goal; }
};

}  // namespace landing
