// The real-time backend: acados's SQP real-time iteration on one vehicle's OCP.
//
// landing.ocp.acados_ocp gives acados the OCP of definition.py with the goal carried as stage
// states, the exact Hessian made convex stage by stage (acados's PROJECT), the path rows as HPIPM's
// general constraints; it generates and compiles acados's solver for the controller's shapes
// (horizon, sample slots, bounded entries) and names it in the controller's settings
// (rti.library). This class loads that library, at the horizon it was generated for, and runs one
// SQP step a control period:
//   preparation  the plan shifted to the new time, the stage parameters that changed written, and
//                the QP linearised around it (acados rti_phase 1): nothing here waits on the state;
//   feedback     the measured state pinned as x_0 and the QP solved by HPIPM (rti_phase 2);
// then, with `iterations` > 1, further whole SQP steps at the same state (rti.iterations): a
// period with time to spare comes nearer the converged plan. Each period writes the instance's
// bounds too (the multirotor's goal height moves with its landing and its descent guard).
// Its first plan comes from elsewhere (seed: the cold guess, or an Ipopt solve).
//
// The stage parameters are [p, s_k, then per sample slot its times and weights]; the slots are the
// tilt groups the controller gives samples, each with room for `capacity` samples, as the library
// was generated for them (rti.slots, landing.run.settings.rti_slots); unused room has weight 0.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "nlp_layout.hpp"
#include "ocp_instance.hpp"
#include "primal_dual.hpp"

namespace landing {

struct RtiSlot {
  int group;     // the OCP's sample group
  int capacity;  // samples it holds
};

struct RtiOptions {
  int iterations = 1;   // SQP steps a period (rti.iterations)
  double bound = 1e4;   // an infinite side of a bounded entry, as the library clips it (rti.bound)
};

struct RtiResult {
  int status = 0;          // acados's: 0 a step taken, 4 its QP failed (ACADOS_QP_FAILURE), ...
  int qp_status = 0;       // HPIPM's: 0 solved, 1 at its iteration limit, ...
  int qp_iterations = 0;   // over the period's steps
  long long preparation_us = 0, feedback_us = 0;  // wall time of each phase
  std::vector<double> w;   // the new plan, NlpLayout order (the goal from the last stage)
  bool success() const { return status == 0 && qp_status == 0; }
};

class SqpRtiSolver {
 public:
  // Loads `library` (throws std::runtime_error naming it, or naming what it lacks).
  SqpRtiSolver(const OcpProblem& problem, int horizon, const std::string& library, std::vector<RtiSlot> slots,
               RtiOptions options = {});
  ~SqpRtiSolver();
  SqpRtiSolver(const SqpRtiSolver&) = delete;
  SqpRtiSolver& operator=(const SqpRtiSolver&) = delete;

  // The plan the next step starts from (NlpLayout order); until one is given, solve() refuses.
  void seed(const std::vector<double>& w);
  bool seeded() const { return seeded_; }
  void reset() { seeded_ = false; }

  // One real-time iteration for the instance's parameters and x_init, from the plan shifted by
  // `shift_stages`. Throws std::logic_error before a seed, std::invalid_argument if the
  // instance's samples do not fit their slot.
  const RtiResult& solve(const OcpInstance& instance, const std::vector<double>& x_init, double shift_stages);
  const NlpLayout& layout() const { return layout_; }
  // The plan the last step started from (shifted), NlpLayout order.
  const std::vector<double>& start() const { return start_; }

 private:
  struct Library;
  void write_plan();
  void write_parameters(const OcpInstance& instance);
  void read_plan();
  void count_qp_iterations();  // adds the last QP's iterations to the result, and its status
  struct BoundedSides {
    std::vector<double> lower, upper;
    bool checked = false;  // against the library's count of bounded entries at the stage
  };
  void write_bounds(const OcpInstance& instance);
  void append_bounded(const Bounds& b, BoundedSides& out) const;
  void write_sides(int stage, bool inputs, const BoundedSides& sides);

  const OcpProblem& problem_;
  NlpLayout layout_;
  std::vector<RtiSlot> slots_;
  RtiOptions options_;
  std::unique_ptr<Library> lib_;
  bool seeded_ = false;
  std::vector<double> plan_;  // NlpLayout order
  std::vector<double> start_;
  PrimalDual shift_in_, shift_out_;  // the shift's buffers (its multipliers stay zero)
  std::vector<double> stage_;        // one stage's [x, goal], to and from acados
  std::vector<double> values_;       // one stage's parameters, as written this step
  std::vector<double> statistics_;   // acados's table of the last step
  std::vector<std::vector<double>> written_;  // the parameters each stage's functions hold
  BoundedSides inputs_, states_, terminal_;  // this step's bounded entries, per kind of stage
  std::vector<BoundedSides> input_bounds_written_, state_bounds_written_;  // what each stage holds
  std::vector<int> changed_index_;
  std::vector<double> changed_value_;
  RtiResult result_;
};

}  // namespace landing
