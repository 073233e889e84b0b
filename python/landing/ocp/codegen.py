"""Export a vehicle's OCP functions and their derivatives as C for the solver core.

    python -m landing.ocp.codegen --vehicle uav --out DIR

Each function group of `definition` (stage, terminal, goal, then a sample group
per tilt term) becomes three C functions of the group's own decision variables z (stage: [x; u; goal],
terminal: [x; goal], goal and the samples: [goal]), its parameter vector p and its
own per-instance parameter q (stage: s_k, samples: t_j, otherwise empty):

    <vehicle>_<group>_value(z, p, q)               -> (l, c)       c = [f; h] or h
    <vehicle>_<group>_derivatives(z, p, q)         -> (dl/dz, dc/dz)
    <vehicle>_<group>_hessian(z, p, q, sigma, lam) -> lower triangle of
                                                     d2(sigma l + lam' c)/dz2

l, c and dl/dz are dense; the Jacobian and the Hessian are sparse. The
definition's auxiliary functions (goal, p, t) -> scalar go with the values as
`<vehicle>_aux_<name>`, and so does its failsafe law (x, reference) -> u as
`<vehicle>_failsafe`. The C
descriptor `<vehicle>_ocp_descriptor()` (type in cpp/ocp/ocp_descriptor.h)
lists the dimensions, the parameter blocks and these functions, so the C++
core assembles any horizon N and any number of samples without knowing the
vehicle. Files are rewritten only when their content changes.
"""
from __future__ import annotations

import argparse
import re
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

from landing.ocp import VEHICLES, get_definition
from landing.ocp.definition import OcpDefinition

COST_NAMES = {"stage": "track", "terminal": "track", "goal": "coop"}  # the sample groups' cost is "tilt"
KINDS = ("value", "derivatives", "hessian")
FUNCTION_OPTIONS = {"cse": True}


@dataclass(frozen=True)
class GroupExpressions:
    """One group in the uniform form (z, p, q) -> (l, c)."""

    name: str
    z: ca.SX
    p: ca.SX
    q: ca.SX
    l: ca.SX
    c: ca.SX
    n_dynamics: int  # leading rows of c that predict x_{k+1}


def group_expressions(d: OcpDefinition) -> list[GroupExpressions]:
    """The groups of `d` with their decision variables stacked into z: the fixed three, then the tilt terms."""
    x, u = ca.SX.sym("x", d.nx), ca.SX.sym("u", d.nu)
    goal, p = ca.SX.sym("goal", d.ngoal), ca.SX.sym("p", d.np)
    s, t, none = ca.SX.sym("s", d.ns), ca.SX.sym("t"), ca.SX.sym("none", 0)
    l_stage, f, h_stage = d.stage(x, u, goal, p, s)
    l_terminal, h_terminal = d.terminal(x, goal, p)
    l_goal, h_goal = d.goal(goal, p)
    return [
        GroupExpressions("stage", ca.vertcat(x, u, goal), p, s, l_stage, ca.vertcat(f, h_stage), d.nx),
        GroupExpressions("terminal", ca.vertcat(x, goal), p, none, l_terminal, h_terminal, 0),
        GroupExpressions("goal", goal, p, none, l_goal, h_goal, 0),
        *(GroupExpressions(key.name, goal, p, t, fn(goal, p, t), ca.SX(0, 1), 0) for key, fn in d.tilt),
    ]


def group_functions(vehicle: str, g: GroupExpressions) -> dict[str, ca.Function]:
    """The value, derivative and Hessian functions of one group."""
    sigma, lam = ca.SX.sym("sigma"), ca.SX.sym("lam", g.c.numel())
    lagrangian = sigma * g.l + ca.dot(lam, g.c)
    hessian = ca.tril(ca.hessian(lagrangian, g.z)[0])
    args, names = [g.z, g.p, g.q], ["z", "p", "q"]
    prefix = f"{vehicle}_{g.name}"
    return {
        "value": ca.Function(
            f"{prefix}_value", args, [g.l, ca.densify(g.c)], names, ["l", "c"], FUNCTION_OPTIONS
        ),
        "derivatives": ca.Function(
            f"{prefix}_derivatives",
            args,
            [ca.densify(ca.gradient(g.l, g.z)), ca.jacobian(g.c, g.z)],
            names,
            ["grad_l", "jac_c"],
            FUNCTION_OPTIONS,
        ),
        "hessian": ca.Function(
            f"{prefix}_hessian", args + [sigma, lam], [hessian], names + ["sigma", "lam"], ["hess"], FUNCTION_OPTIONS
        ),
    }


def aux_symbol(vehicle: str, name: str) -> str:
    return f"{vehicle}_aux_{name}"


def aux_functions(d: OcpDefinition) -> list[ca.Function]:
    """The auxiliary functions under their C symbol names."""
    goal, p, t = ca.SX.sym("goal", d.ngoal), ca.SX.sym("p", d.np), ca.SX.sym("t")
    return [
        ca.Function(aux_symbol(d.name, name), [goal, p, t], [fn(goal, p, t)], ["goal", "p", "t"], [name],
                    FUNCTION_OPTIONS)
        for name, fn in d.aux
    ]


def failsafe_symbol(vehicle: str) -> str:
    return f"{vehicle}_failsafe"


def failsafe_function(d: OcpDefinition) -> ca.Function:
    """The failsafe law (x, reference) -> u under its C symbol name."""
    x, ref = ca.SX.sym("x", d.nx), ca.SX.sym("ref", d.failsafe.size1_in(1))
    return ca.Function(failsafe_symbol(d.name), [x, ref], [d.failsafe(x, ref)], ["x", "ref"], ["u"], FUNCTION_OPTIONS)


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _c_string_array(name: str, items) -> tuple[str, str]:
    """A static array of C strings (definition, reference); NULL when empty: C has no empty arrays."""
    if not items:
        return "", "NULL"
    body = ", ".join(_c_string(i) for i in items)
    return f"static const char* const {name}[] = {{{body}}};\n", name


def descriptor_source(d: OcpDefinition, groups: list[GroupExpressions]) -> str:
    """C source of `<vehicle>_ocp_descriptor()`."""
    v = d.name
    blocks, offset = [], 0
    for b in d.params:
        blocks.append(f"    {{{_c_string(b.name)}, {b.size}, {offset}, {int(b.live)}}},")
        offset += b.size
    arrays = [
        _c_string_array(f"{v}_stage_param_names", d.stage_params),
        _c_string_array(f"{v}_state_names", d.state_names),
        _c_string_array(f"{v}_input_names", d.input_names),
    ]
    group_entries = []
    for g in groups:
        fns = ", ".join(f"LANDING_OCP_FUNCTION({v}_{g.name}_{kind})" for kind in KINDS)
        group_entries.append(
            f"    {{{_c_string(g.name)}, {_c_string(COST_NAMES.get(g.name, 'tilt'))}, "
            f"{g.z.numel()}, {g.q.numel()}, {g.c.numel()}, {g.n_dynamics}, {fns}}},"
        )
    aux_names, aux_ref = _c_string_array(f"{v}_aux_names", [name for name, _ in d.aux])
    aux_table = (
        f"static const landing_ocp_function {v}_aux[] = {{\n"
        + "\n".join(f"    LANDING_OCP_FUNCTION({aux_symbol(v, name)})," for name, _ in d.aux)
        + "\n};\n"
        if d.aux
        else ""
    )
    stage_names, state_names, input_names = (ref for _, ref in arrays)
    return (
        f"/* Generated by landing.ocp.codegen: the {v} OCP for the solver core. */\n"
        "#include <stddef.h>\n"
        f'#include "{v}_ocp.h"\n'
        + "".join(f'#include "{v}_ocp_{kind}.h"\n' for kind in KINDS)
        + "\n"
        f"static const landing_ocp_param_block {v}_params[] = {{\n" + "\n".join(blocks) + "\n};\n"
        + "".join(definition for definition, _ in arrays)
        + aux_names
        + aux_table
        + f"static const landing_ocp_group {v}_groups[] = {{\n" + "\n".join(group_entries) + "\n};\n"
        + f"\nstatic const landing_ocp_descriptor {v}_descriptor = {{\n"
        f"  {_c_string(v)}, {d.nx}, {d.nu}, {d.ngoal}, {d.np}, {d.ns},\n"
        f"  {len(d.params)}, {v}_params, {stage_names}, {state_names}, {input_names},\n"
        f"  {len(groups)}, {v}_groups,\n"
        f"  {len(d.aux)}, {aux_ref}, {f'{v}_aux' if d.aux else 'NULL'},\n"
        f"  LANDING_OCP_FUNCTION({failsafe_symbol(v)}), {d.failsafe.size1_in(1)}\n}};\n\n"
        f"const landing_ocp_descriptor* {v}_ocp_descriptor(void) {{ return &{v}_descriptor; }}\n"
    )


def _c_identifier(prefix: str, name: str) -> str:
    """`<prefix>_<NAME>`; ValueError if `name` cannot be part of a C identifier."""
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        raise ValueError(f"'{name}' cannot name a C constant")
    return f"{prefix}_{name.upper()}"


def _identifiers(prefix: str, names) -> list[str]:
    identifiers = [_c_identifier(prefix, name) for name in names]
    if len(set(identifiers)) != len(identifiers):
        raise ValueError(f"{prefix}: the names {list(names)} are alike in upper case")
    return identifiers


def _named_indices(prefix: str, names, count: str) -> str:
    entries = "".join(f"  {identifier} = {i},\n" for i, identifier in enumerate(_identifiers(prefix, names)))
    return f"enum {{\n{entries}  {count} = {len(names)}\n}};\n"


def ocp_names(d: OcpDefinition) -> dict[str, tuple[str, ...]]:
    """The names C++ code passes to the core, by kind (the infix of their constants)."""
    return {
        "PARAM": tuple(b.name for b in d.params),
        "STAGE_PARAM": d.stage_params,
        "AUX": tuple(name for name, _ in d.aux),
        "SAMPLE_GROUP": tuple(key.name for key, _ in d.tilt),
    }


def named_strings(prefix: str, names: dict[str, tuple[str, ...]]) -> str:
    """`#define <prefix>_<KIND>_<NAME> "name"` for each: a name the definition drops or renames then
    fails to compile where C++ uses it."""
    return "".join(
        f"#define {identifier} {_c_string(name)}\n"
        for kind, of_kind in names.items()
        for identifier, name in zip(_identifiers(f"{prefix}_{kind}", of_kind), of_kind)
    )


def descriptor_header(d: OcpDefinition) -> str:
    """The descriptor's declaration, the OCP's state, input and failsafe reference entries, and the
    names of its parameter blocks, stage parameters, auxiliary functions and sample groups."""
    v, V = d.name, f"LANDING_{d.name.upper()}"
    plant = ", ".join(str(i) for i in d.plant_state_indices)
    return (
        f"/* Generated by landing.ocp.codegen. */\n#ifndef {V}_OCP_H\n#define {V}_OCP_H\n"
        '#include "ocp_descriptor.h"\n#ifdef __cplusplus\nextern "C" {\n#endif\n'
        f"const landing_ocp_descriptor* {v}_ocp_descriptor(void);\n"
        f"/* The OCP's state, input and failsafe reference entries (landing.ocp.{v}). */\n"
        + _named_indices(f"{V}_STATE", d.state_names, f"{V}_NX")
        + _named_indices(f"{V}_INPUT", d.input_names, f"{V}_NU")
        + _named_indices(f"{V}_FAILSAFE", d.failsafe_reference_names, f"{V}_NFAILSAFE")
        + f"/* where each OCP state is in the plant's state */\nstatic const int {v}_state_in_plant[{V}_NX] = {{{plant}}};\n"
        + "/* The names of its parameter blocks, stage parameters, auxiliary functions and sample groups. */\n"
        + named_strings(V, ocp_names(d))
        + "#ifdef __cplusplus\n}\n#endif\n#endif\n"
    )


def generated_files(vehicle: str) -> dict[str, str]:
    """File name -> content of everything generated for `vehicle`."""
    d = get_definition(vehicle)
    groups = group_expressions(d)
    functions = [group_functions(vehicle, g) for g in groups]
    with tempfile.TemporaryDirectory() as tmp:
        for kind in KINDS:  # one file per kind: the Hessians compile in parallel with the rest
            cg = ca.CodeGenerator(f"{vehicle}_ocp_{kind}.c", {"with_header": True})
            for fns in functions:
                cg.add(fns[kind])
            if kind == "value":
                for fn in aux_functions(d):
                    cg.add(fn)
                cg.add(failsafe_function(d))
            cg.generate(tmp + "/")
        files = {p.name: p.read_text() for p in Path(tmp).iterdir()}
    files[f"{vehicle}_ocp.h"] = descriptor_header(d)
    files[f"{vehicle}_ocp.c"] = descriptor_source(d, groups)
    return files


def write_if_changed(path: Path, content: str) -> bool:
    """Write `content` unless `path` already holds it (keeps mtimes, so no rebuild)."""
    if path.exists() and path.read_text() == content:
        return False
    path.write_text(content)
    return True


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--vehicle", required=True, choices=VEHICLES)
    parser.add_argument("--out", required=True, type=Path, help="output directory")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    for name, content in sorted(generated_files(args.vehicle).items()):
        if write_if_changed(args.out / name, content):
            print(f"wrote {args.out / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
