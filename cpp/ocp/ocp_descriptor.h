/* The table that `landing.ocp.codegen` generates for each vehicle's OCP.
 *
 * It is plain C so that the generated C files can define it; the C++ core
 * reads it and knows nothing else about the vehicle. The meaning of every
 * function is in python/landing/ocp/codegen.py and definition.py.
 */
#ifndef LANDING_OCP_DESCRIPTOR_H
#define LANDING_OCP_DESCRIPTOR_H

#ifdef __cplusplus
extern "C" {
#endif

/* casadi_int of the generated code (CasADi's default, long long int). */
typedef long long landing_casadi_int;

/* The entry points of one CasADi-generated function. */
typedef struct {
  const char* name;
  int (*eval)(const double** arg, double** res, landing_casadi_int* iw, double* w, int mem);
  int (*work)(landing_casadi_int* sz_arg, landing_casadi_int* sz_res, landing_casadi_int* sz_iw,
              landing_casadi_int* sz_w);
  landing_casadi_int (*n_in)(void);
  landing_casadi_int (*n_out)(void);
  const landing_casadi_int* (*sparsity_in)(landing_casadi_int i);
  const landing_casadi_int* (*sparsity_out)(landing_casadi_int i);
  int (*checkout)(void);
  void (*release)(int mem);
  void (*incref)(void);
  void (*decref)(void);
} landing_ocp_function;

#define LANDING_OCP_FUNCTION(fn)                                                            \
  {                                                                                         \
    #fn, fn, fn##_work, fn##_n_in, fn##_n_out, fn##_sparsity_in, fn##_sparsity_out,        \
        fn##_checkout, fn##_release, fn##_incref, fn##_decref                               \
  }

/* A named slice p[offset, offset + size) of the parameter vector. */
typedef struct {
  const char* name;
  int size;
  int offset;
  int live; /* written by the controller before every solve */
} landing_ocp_param_block;

/* One function group: decision variables z, own parameter q, constraints c. */
typedef struct {
  const char* name;      /* "stage", "terminal", "goal", then one "tilt_<wave map>[_period_mean]" per tilt term */
  const char* cost_name; /* the cost its objective counts towards: "track", "coop", "tilt" */
  int nz;                /* stage: nx + nu + ngoal, terminal: nx + ngoal, goal and samples: ngoal */
  int nq;                /* stage: ns (s_k), samples: 1 (t_j), otherwise 0 */
  int nc;                /* rows of c: stage nx + nh, others nh (samples 0) */
  int n_dynamics;        /* leading rows of c that equal x_{k+1} at a solution (stage: nx) */
  landing_ocp_function value;       /* (z, p, q) -> (l, c), both dense */
  landing_ocp_function derivatives; /* (z, p, q) -> (dl/dz dense, dc/dz sparse) */
  landing_ocp_function hessian;     /* (z, p, q, sigma, lam) -> tril of d2(sigma l + lam'c)/dz2 */
} landing_ocp_group;

/* The three fixed groups, then the sample groups from LANDING_OCP_FIRST_SAMPLE
 * on: one per tilt term of the definition, f_W as one wave map has it, at t_j or
 * as its mean over a period (t_j unused); an instance's samples all use one of
 * them (landing.ocp.definition names them). */
enum { LANDING_OCP_STAGE = 0, LANDING_OCP_TERMINAL, LANDING_OCP_GOAL, LANDING_OCP_FIRST_SAMPLE };

typedef struct {
  const char* vehicle;
  int nx, nu, ngoal, np, ns;
  int n_params;
  const landing_ocp_param_block* params;
  const char* const* stage_param_names; /* ns entries, NULL when ns = 0 */
  const char* const* state_names;       /* nx entries or NULL */
  const char* const* input_names;       /* nu entries or NULL */
  int n_groups;
  const landing_ocp_group* groups; /* n_groups entries */
  /* Auxiliary (goal, p, t) -> scalar functions, evaluated by the controller at a
   * solution (not part of the NLP): n_aux names and functions. */
  int n_aux;
  const char* const* aux_names;
  const landing_ocp_function* aux;
  /* The failsafe law (x, reference) -> u the controller applies after too many
   * failed solves (python/landing/models/failsafe.py); its reference has
   * n_failsafe_ref entries. */
  landing_ocp_function failsafe;
  int n_failsafe_ref;
} landing_ocp_descriptor;

#ifdef __cplusplus
}
#endif

#endif
