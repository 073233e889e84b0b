"""The C++-assembled NLP derivatives equal CasADi's derivatives of `build_nlp`.

At random points, parameters, multipliers and sample lists, `ocp_tool eval`
gives the gradient, the Jacobian and the Hessian triangle that Ipopt would
get; CasADi differentiates the full SX NLP of `landing.ocp.nlp` itself.
"""
import casadi as ca
import numpy as np
import pytest

from landing.ocp import VEHICLES, get_definition
from landing.ocp.nlp import Instance, build_nlp, run_ocp_tool

# (vehicle, horizon, samples, sample group)
TOLERANCE = 1e-14  # entrywise, relative (absolute below 1); measured at most 6.3e-16 (pytest -s prints each)
CASES = [(v, n, s, "tilt_known") for v in VEHICLES for n in (1, 2, 6) for s in (0, 3)] + [
    (v, 2, 3, group) for v in VEHICLES for group in ("tilt_learned", "tilt_learned_period_mean", "tilt_known_sea")]


def random_instance(d, horizon, n_samples, sample_group, rng) -> Instance:
    params = {b.name: rng.uniform(0.5, 1.5, b.size).tolist() for b in d.params}
    # A step near the prediction step: one much longer than the Otter's propeller
    # lag (0.1 s) makes RK4 blow second derivatives up to 1e15.
    params["dt"] = [rng.uniform(0.05, 0.15)]
    return Instance(
        vehicle=d.name,
        horizon=horizon,
        params=params,
        stage_params={name: rng.uniform(0.0, 1.0, horizon).tolist() for name in d.stage_params},
        x_init=rng.normal(size=d.nx).tolist(),
        cold_input=[0.0] * d.nu,
        cold_goal=[0.0] * d.ngoal,
        samples=[(rng.uniform(0.0, 5.0), rng.uniform(0.5, 2.0)) for _ in range(n_samples)],
        sample_group=sample_group,
    )


def dense(rows, cols, values, shape) -> np.ndarray:
    """Sum the triplets (duplicates add up, as in Ipopt)."""
    out = np.zeros(shape)
    np.add.at(out, (rows.astype(int), cols.astype(int)), values)
    return out


def assert_close(actual, expected, what):
    """Entrywise, relative to the entry (absolute below 1)."""
    error = np.abs(actual - expected) / np.maximum(1.0, np.abs(expected))
    print(f"{what}: {error.max(initial=0.0):.1e}")
    assert error.max(initial=0.0) <= TOLERANCE, f"{what}: relative error {error.max():.3e} at {np.argmax(error)}"


@pytest.mark.parametrize("vehicle,horizon,n_samples,sample_group", CASES)
def test_assembled_derivatives_match_casadi(vehicle, horizon, n_samples, sample_group, tmp_path):
    rng = np.random.default_rng([VEHICLES.index(vehicle), horizon, n_samples, len(sample_group)])
    d = get_definition(vehicle)
    instance = random_instance(d, horizon, n_samples, sample_group, rng)
    nlp = build_nlp(d, horizon, n_samples, sample_group)
    n, m = nlp.w.numel(), nlp.g.numel()
    w, lam, sigma = rng.normal(size=n), rng.normal(size=m), rng.uniform(0.5, 2.0)
    problem = tmp_path / "problem.txt"
    problem.write_text(instance.to_text(**{"point": w, "obj_factor": sigma, "lambda": lam}))
    cpp = run_ocp_tool("eval", problem)

    lam_sym, sigma_sym = ca.SX.sym("lam", m), ca.SX.sym("sigma")
    lagrangian = sigma_sym * nlp.f + ca.dot(lam_sym, nlp.g)
    reference = ca.Function(
        "reference",
        [nlp.w, nlp.P, sigma_sym, lam_sym],
        [nlp.f, ca.gradient(nlp.f, nlp.w), nlp.g, ca.jacobian(nlp.g, nlp.w), ca.hessian(lagrangian, nlp.w)[0]],
    )
    f, grad, g, jac, hess = (np.array(v) for v in reference(w, nlp.parameters(instance), sigma, lam))

    triangle = dense(cpp["hess_rows"], cpp["hess_cols"], cpp["hess_values"], (n, n))
    assert np.all(cpp["hess_rows"] >= cpp["hess_cols"]), "the Hessian must be a lower triangle"
    assert_close(cpp["f"], f.ravel(), "objective")
    assert_close(cpp["grad_f"], grad.ravel(), "gradient")
    assert_close(cpp["g"], g.ravel(), "constraints")
    assert_close(dense(cpp["jac_rows"], cpp["jac_cols"], cpp["jac_values"], (m, n)), jac, "Jacobian")
    assert_close(triangle + triangle.T - np.diag(np.diag(triangle)), hess, "Hessian")
