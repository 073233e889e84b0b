// Where each stage's variables and constraints sit in the multiple-shooting NLP
// (order fixed by python/landing/ocp/definition.py):
//   w = [goal, x_0, u_0, ..., x_{N-1}, u_{N-1}, x_N]
//   g = [x_0 - x_init, (f_k - x_{k+1}, h_k) for k < N, h_terminal, h_goal]
#pragma once

#include "ocp_problem.hpp"

namespace landing {

struct NlpLayout {
  NlpLayout(const OcpProblem& problem, int horizon)
      : NlpLayout(problem.nx(), problem.nu(), problem.ngoal(), horizon, problem.nh(LANDING_OCP_STAGE),
                  problem.nh(LANDING_OCP_TERMINAL), problem.nh(LANDING_OCP_GOAL)) {}
  NlpLayout(int nx, int nu, int ngoal, int horizon, int nh_stage, int nh_terminal, int nh_goal)
      : nx(nx), nu(nu), ngoal(ngoal), horizon(horizon), nh_stage(nh_stage), nh_terminal(nh_terminal), nh_goal(nh_goal) {}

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

  // The w index of the variable an equality row defines: x_0 for x_0 - x_init,
  // x_{k+1} for f_k - x_{k+1}. -1 for the inequality rows h >= 0.
  int defined_variable(int row) const {
    if (row < nx) return x(0) + row;
    if (row >= terminal_rows()) return -1;
    const int k = (row - nx) / (nx + nh_stage), e = (row - nx) % (nx + nh_stage);
    return e < nx ? x(k + 1) + e : -1;
  }
};

}  // namespace landing
