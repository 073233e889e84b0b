// The descriptor tables and the sparsity reader against the contract.
#include <string>
#include <vector>

#include "check.hpp"
#include "ocp_problem.hpp"
#include "vehicles.hpp"

using namespace landing;

TEST(compact_dense_sparsity_reads_as_dense) {
  const landing_casadi_int compact[] = {3, 1, 1};
  const Sparsity s = Sparsity::from_casadi(compact);
  CHECK(s.is_dense_column(3));
  CHECK((s.row == std::vector<int>{0, 1, 2}));
}

TEST(full_sparsity_reads_rows_and_columns) {
  // 3 x 2: (2, 0), (0, 1), (1, 1)
  const landing_casadi_int full[] = {3, 2, 0, 1, 3, 2, 0, 1};
  const Sparsity s = Sparsity::from_casadi(full);
  CHECK(s.nnz() == 3);
  CHECK((s.row == std::vector<int>{2, 0, 1}));
  CHECK((s.columns() == std::vector<int>{0, 1, 1}));
  CHECK(!s.is_dense());
  const landing_casadi_int lower[] = {2, 2, 0, 2, 3, 0, 1, 1};  // (0,0), (1,0), (1,1)
  CHECK(Sparsity::from_casadi(lower).is_lower_triangular());
  const landing_casadi_int upper[] = {2, 2, 0, 1, 3, 0, 0, 1};  // (0,0), (0,1), (1,1)
  CHECK(!Sparsity::from_casadi(upper).is_lower_triangular());
}

TEST(every_vehicle_descriptor_fits_the_contract) {
  for (const std::string& vehicle : vehicle_names()) {
    const OcpProblem problem(ocp_descriptor(vehicle));
    const landing_ocp_descriptor& d = problem.descriptor();
    CHECK(vehicle == d.vehicle);
    CHECK(problem.group(LANDING_OCP_STAGE).info.nz == d.nx + d.nu + d.ngoal);
    CHECK(problem.group(LANDING_OCP_STAGE).info.n_dynamics == d.nx);
    CHECK(problem.group(LANDING_OCP_TERMINAL).info.nz == d.nx + d.ngoal);
    CHECK(problem.n_groups() > LANDING_OCP_FIRST_SAMPLE);
    CHECK(problem.group(LANDING_OCP_FIRST_SAMPLE).info.nc == 0);
    CHECK((problem.cost_names() == std::vector<std::string>{"track", "coop", "tilt"}));
    CHECK(problem.cost_index(LANDING_OCP_TERMINAL) == problem.cost_index(LANDING_OCP_STAGE));
    for (int which = 0; which < problem.n_groups(); ++which) {
      const OcpGroup& g = problem.group(which);
      CHECK(g.jacobian_sparsity().nrow == g.info.nc);
      CHECK(g.hessian_sparsity().is_lower_triangular());
      CHECK(g.hessian_sparsity().nnz() > 0 || which == LANDING_OCP_TERMINAL);
    }
  }
}

TEST(path_constraints_may_be_empty) {
  const OcpProblem usv(ocp_descriptor("usv"));
  CHECK(usv.nh(LANDING_OCP_STAGE) == 0);
  CHECK(usv.nh(LANDING_OCP_TERMINAL) == 0);
  CHECK(usv.nh(LANDING_OCP_GOAL) == 0);
  const OcpProblem uav(ocp_descriptor("uav"));
  CHECK(uav.nh(LANDING_OCP_STAGE) == 2);  // (18) and the flare
  CHECK(uav.nh(LANDING_OCP_GOAL) == 1);
}

TEST(a_descriptor_that_breaks_the_contract_is_rejected) {
  const landing_ocp_descriptor& good = ocp_descriptor("uav");
  std::vector<landing_ocp_group> groups(good.groups, good.groups + good.n_groups);
  landing_ocp_descriptor wrong_nz = good;
  groups[LANDING_OCP_STAGE].nz += 1;
  wrong_nz.groups = groups.data();
  CHECK_THROWS(OcpProblem{wrong_nz});
  groups.assign(good.groups, good.groups + good.n_groups);
  landing_ocp_descriptor swapped = good;
  groups[LANDING_OCP_STAGE].hessian = good.groups[LANDING_OCP_TERMINAL].hessian;
  swapped.groups = groups.data();
  CHECK_THROWS(OcpProblem{swapped});
  landing_ocp_descriptor no_goal = good;
  no_goal.n_groups = LANDING_OCP_GOAL;
  CHECK_THROWS(OcpProblem{no_goal});
  landing_ocp_descriptor wrong_np = good;
  wrong_np.np += 1;
  CHECK_THROWS(OcpProblem{wrong_np});
}

TEST(unknown_names_are_rejected) {
  const OcpProblem problem(ocp_descriptor("uav"));
  CHECK(problem.param_block("Q").size == 3);
  CHECK_THROWS(problem.param_block("q"));
  CHECK(problem.stage_param_index("after_start") == 0);
  CHECK_THROWS(problem.stage_param_index("tracking"));
  CHECK_THROWS(ocp_descriptor("boat"));
}

RUN_TESTS()
