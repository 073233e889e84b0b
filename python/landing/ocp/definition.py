"""The shape every optimal control problem of this project takes.

A vehicle's OCP is defined once, per stage, by four CasADi SX functions. The
code generator exports them (with their derivatives) to C, the C++ solver
assembles the horizon from them at run time, and `landing.ocp.nlp` stacks the
very same functions into a full NLP for CasADi's own `nlpsol`. The horizon
length N and the sampled-cost times are therefore run-time quantities: nothing
in the generated code depends on them.

Decision vector (multiple shooting), in this order:

    w = [goal, x_0, u_0, x_1, u_1, ..., x_{N-1}, u_{N-1}, x_N]

Objective:

    J = sum_{k=0}^{N-1} stage.l(x_k, u_k, goal, p, s_k)
      + terminal.l(x_N, goal, p)
      + goal.l(goal, p)
      + sum_j weight_j * tilt.l(goal, p, t_j)

`tilt` is one function per wave map (`TiltGroup` names them): `tilt_known`
takes f_W from the analytic wave (block `wave`), `tilt_learned` from the
learned periodic map (blocks `map_*`, landing.wavemap.kernel) at t_j,
`tilt_learned_period_mean` that map's slow spatial part (t_j unused:
one sample stands for the Calm strategy's mean over a period, its N_W + 1
samples), and `tilt_learned_field` the learned tilt field's upper bound
(blocks `field_*`, landing.wavemap.field), the same at every t. The controller picks one for all its samples (scenario key
wave_map), so none costs the others; a new wave map is one more entry.

Constraints, in this order (h >= 0 elementwise, the rest equalities = 0):

    g = [x_0 - x_init,
         for k in 0..N-1: stage.f(x_k, u_k, goal, p, s_k) - x_{k+1}, stage.h(...),
         terminal.h(x_N, goal, p),
         goal.h(goal, p)]

`p` is one flat vector made of named blocks (`params`); a block marked `live`
is written by the controller itself (state-dependent, received over the radio,
or derived from its landing settings), every other block comes from the
scenario as `param.<block>` in the controller's parameter file. `s_k` are per-stage
values set by the controller (for example a 0/1 flag on the tracking term).
The cost of each function group is reported under its own name: stage and
terminal form the tracking cost, goal the co-operation cost, the tilt terms the tilt.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from landing.models import sea, wave
from landing.wavemap import field, kernel


@dataclass(frozen=True)
class ParamBlock:
    """A named slice of the parameter vector p."""

    name: str
    size: int
    live: bool = False
    unit: str = ""
    doc: str = ""


@dataclass(frozen=True)
class TiltGroup:
    """A sample group by what its f_W is: as `wave_map` has it, at t or its mean over a period; a
    term that holds on one wave model only (scenario key wave_model) carries its name, and a
    learned one the model the map learns (scenario key learning.model).

    The controllers pick their group by these four (MpcController::tilt_group, from the table
    landing.ocp.codegen_shared writes): the wave model's own if there is one, else the map's; a
    wave map without a period-mean group has its mean sampled at N_W + 1 times instead.
    """

    wave_map: str
    period_mean: bool = False
    wave_model: str | None = None
    learning: str | None = None

    @property
    def name(self) -> str:
        """The group's name, in the descriptor, problem files and logs (the periodic map's carry no model)."""
        model = f"_{self.wave_model}" if self.wave_model else ""
        learning = f"_{self.learning}" if self.learning and self.learning != "periodic" else ""
        return f"tilt_{self.wave_map}{model}{learning}" + ("_period_mean" if self.period_mean else "")


def tilt_group(wave_map: str, period_mean: bool = False, wave_model: str | None = None,
               learning: str | None = None) -> str:
    """The name of the sample group of `TiltGroup(wave_map, period_mean, wave_model, learning)`."""
    return TiltGroup(wave_map, period_mean, wave_model, learning).name


@dataclass(frozen=True)
class OcpDefinition:
    """One vehicle's OCP, stage by stage (see the module docstring)."""

    name: str
    nx: int
    nu: int
    ngoal: int
    params: tuple[ParamBlock, ...]
    stage_params: tuple[str, ...]
    stage: ca.Function  # (x, u, goal, p, s) -> (l, f, h)
    terminal: ca.Function  # (x, goal, p) -> (l, h)
    goal: ca.Function  # (goal, p) -> (l, h)
    # The tilt terms (goal, p, t) -> (l), the sample groups: f_W at t as each wave map has it, and
    # where a map has one, its mean over a period (t unused)
    tilt: tuple[tuple[TiltGroup, ca.Function], ...]
    state_names: tuple[str, ...] = ()
    input_names: tuple[str, ...] = ()
    # where each OCP state is in the plant's state (the USV's OCP predicts a reduction of its hull)
    plant_state_indices: tuple[int, ...] = ()
    # Auxiliary (goal, p, t) -> scalar functions the controller evaluates at the
    # solution (not part of the NLP), by name.
    aux: tuple[tuple[str, ca.Function], ...] = ()
    # (x, reference) -> u: the input after too many failed solves (landing.models.failsafe)
    failsafe: ca.Function | None = None
    failsafe_reference_names: tuple[str, ...] = ()  # the failsafe law's reference, by name

    @property
    def np(self) -> int:
        return sum(b.size for b in self.params)

    @property
    def ns(self) -> int:
        return len(self.stage_params)

    @property
    def nh_stage(self) -> int:
        return self.stage.size1_out(2)

    @property
    def nh_terminal(self) -> int:
        return self.terminal.size1_out(1)

    @property
    def nh_goal(self) -> int:
        return self.goal.size1_out(1)

    def param_offset(self, name: str) -> int:
        """Index of the first element of block `name` in p."""
        offset = 0
        for block in self.params:
            if block.name == name:
                return offset
            offset += block.size
        raise KeyError(f"{self.name} OCP has no parameter block '{name}'")

    def tilt_function(self, group: str) -> ca.Function:
        """The tilt term of the sample group named `group`."""
        for key, fn in self.tilt:
            if key.name == group:
                return fn
        raise KeyError(f"{self.name} OCP has no tilt term '{group}' (known: {[key.name for key, _ in self.tilt]})")

    def param_block(self, name: str) -> ParamBlock:
        for block in self.params:
            if block.name == name:
                return block
        raise KeyError(f"{self.name} OCP has no parameter block '{name}'")

    def check(self) -> None:
        """Raise ValueError if the functions do not have the declared shapes."""
        expect_in = {
            "stage": (self.stage, [self.nx, self.nu, self.ngoal, self.np, self.ns]),
            "terminal": (self.terminal, [self.nx, self.ngoal, self.np]),
            "goal": (self.goal, [self.ngoal, self.np]),
            **{key.name: (fn, [self.ngoal, self.np, 1]) for key, fn in self.tilt},
        }
        for label, (fn, sizes) in expect_in.items():
            got = [fn.size1_in(i) for i in range(fn.n_in())]
            if got != sizes or any(fn.size2_in(i) != 1 for i in range(fn.n_in())):
                raise ValueError(f"{self.name}.{label} inputs are {got}, expected column vectors {sizes}")
            if fn.size_out(0) != (1, 1):
                raise ValueError(f"{self.name}.{label} first output must be the scalar cost")
        if self.stage.size1_out(1) != self.nx:
            raise ValueError(f"{self.name}.stage f has {self.stage.size1_out(1)} rows, expected nx={self.nx}")
        for name, fn in self.aux:
            sizes = [fn.size_in(i) for i in range(fn.n_in())]
            if sizes != [(self.ngoal, 1), (self.np, 1), (1, 1)] or fn.n_out() != 1 or fn.size_out(0) != (1, 1):
                raise ValueError(f"{self.name} aux '{name}' must map (goal, p, t) to a scalar")
        if self.failsafe is None:
            raise ValueError(f"{self.name} has no failsafe law")
        fs = self.failsafe
        if fs.n_in() != 2 or fs.size_in(0) != (self.nx, 1) or fs.n_out() != 1 or fs.size_out(0) != (self.nu, 1):
            raise ValueError(f"{self.name} failsafe must map (x, reference) to u")
        for what, names, size in (("state_names", self.state_names, self.nx), ("input_names", self.input_names, self.nu),
                                  ("plant_state_indices", self.plant_state_indices, self.nx),
                                  ("failsafe_reference_names", self.failsafe_reference_names, fs.size1_in(1))):
            if len(names) != size:
                raise ValueError(f"{self.name}.{what} has {len(names)} entries, expected {size}")
        names = [b.name for b in self.params]
        if len(set(names)) != len(names):
            raise ValueError(f"{self.name} parameter block names repeat: {names}")


@dataclass(frozen=True)
class Symbols:
    """The symbolic arguments of an OCP's four functions, p split into its blocks."""

    x: ca.SX
    u: ca.SX
    goal: ca.SX
    p: ca.SX
    s: ca.SX
    t: ca.SX
    blocks: dict[str, ca.SX]


def symbols(nx: int, nu: int, ngoal: int, params: tuple[ParamBlock, ...], stage_params: tuple[str, ...]) -> Symbols:
    p = ca.SX.sym("p", sum(b.size for b in params))
    blocks, offset = {}, 0
    for b in params:
        blocks[b.name] = p[offset : offset + b.size]
        offset += b.size
    return Symbols(
        x=ca.SX.sym("x", nx),
        u=ca.SX.sym("u", nu),
        goal=ca.SX.sym("goal", ngoal),
        p=p,
        s=ca.SX.sym("s", len(stage_params)),
        t=ca.SX.sym("t"),
        blocks=blocks,
    )


def tilt_terms(vehicle: str, goal: ca.SX, p: ca.SX, t: ca.SX, x: ca.SX, y: ca.SX, blocks: dict[str, ca.SX],
               weight: ca.SX | None = None, timed: bool = False) -> tuple[tuple[TiltGroup, ca.Function], ...]:
    """The tilt terms of every wave map: f_W at (x, y), times `weight` if given.

    The one place where a wave map's f_W enters the OCPs: a new map is one more entry here
    (and its name among the scenario's wave_map choices). A `timed` term is there to time the
    landing (J_M^tilt): the tilt field, which has no phase to time it by, gives it none.
    """
    on_sea = expected_sea_tilt(x, blocks["sea"])  # the same at any t: its own period mean
    tilt_field = learned_tilt_bound(x, y, blocks)  # likewise
    f_w = {
        TiltGroup("known"): wave.wave_map(x, y, t, blocks["wave"]),
        TiltGroup("known", wave_model="sea"): on_sea,
        TiltGroup("known", period_mean=True, wave_model="sea"): on_sea,
        TiltGroup("learned", learning="periodic"): learned_wave_map(x, y, t, blocks),
        TiltGroup("learned", period_mean=True, learning="periodic"): learned_envelope(x, y, blocks),
        TiltGroup("learned", learning="field"): tilt_field,
        TiltGroup("learned", period_mean=True, learning="field"): tilt_field,
    }
    if timed:
        f_w = {key: f for key, f in f_w.items() if key.learning != "field"}
    return tuple((key, ca.Function(f"{vehicle}_{key.name}", [goal, p, t], [f if weight is None else weight * f]))
                 for key, f in f_w.items())


def heave_aux(goal: ca.SX, p: ca.SX, t: ca.SX, wave_params: ca.SX) -> tuple[tuple[str, ca.Function], ...]:
    """The auxes of the analytic wave's heave at the point (goal[0], goal[1]) at time t: its
    `heave_amplitude` (how far it lifts the water), `heave_frequency` and `heave_phase`
    (landing.models.wave.heave_phase), the deck's motion as the USV sends it with its goal."""
    x, y = goal[0], goal[1]
    heave = {
        "heave_amplitude": wave.heave_amplitude(x, y, wave_params),
        "heave_frequency": wave_params[2],
        "heave_phase": wave.heave_phase(x, y, t, wave_params),
    }
    return tuple((name, ca.Function(name, [goal, p, t], [value])) for name, value in heave.items())


# The learned wave map's blocks (wave_map_t.lcm), laid out and sized by landing.wavemap.kernel.MAP_BLOCKS.
_MAP_DOCS = {
    "map_support": ("m, m, s", "learned wave map: (x, y, t) of each support point"),
    "map_weights": ("m^2/s^2", "learned wave map: weights"),
    "map_prior": ("m^2/s^2", "learned wave map: prior mean"),
    "map_hyper": ("see landing.wavemap.kernel", "learned wave map: kernel hyperparameters"),
}


# What the OCPs know of a real sea (wave_model = sea, wave_map = known): its f_W is the hull's
# expected squared tilt, the open water's times the shelter field squared (landing.models.sea).
SEA_BLOCK = ParamBlock("sea", 4, unit="rad^2, m, -, m",
                       doc="the real sea: open water's E[tilt^2] of the hull, calm_x, calm_hs / hs, calm_width")


def expected_sea_tilt(x, sea_block):
    """E[tilt^2] (rad^2) of the hull at world x on the real sea."""
    return sea.expected_tilt(x, sea_block, ca.exp)


# The co-operation cost (15), (19) is of the goals alone, the same at every stage: counted N times
# (ocp.goal_costs_per_stage) it weighs as if each stage had it, counted once as the paper writes it.
GOAL_COST_STAGES = ParamBlock("goal_cost_stages", 1, unit="-",
                              doc="how many times the goal-only costs count: N per stage, or 1")

WAVE_MAP_BLOCKS = tuple(ParamBlock(name, size, live=True, unit=_MAP_DOCS[name][0], doc=_MAP_DOCS[name][1])
                        for name, size in kernel.MAP_BLOCKS)

# The learned tilt field's blocks (wave_map_t.lcm), laid out and sized by landing.wavemap.field.FIELD_BLOCKS.
_FIELD_DOCS = {
    "field_support": ("m", "learned tilt field: (x, y) of each window"),
    "field_weights": ("-", "learned tilt field: weights of the log field"),
    "field_prior": ("log rad^2", "learned tilt field: the log field's mean far from the data"),
    "field_hyper": ("-, m", "learned tilt field: the log field's prior std and length scale"),
    "field_factor": ("-", "learned tilt field: the posterior's variance factor (row-major)"),
}
FIELD_BLOCKS = (*(ParamBlock(name, size, live=True, unit=_FIELD_DOCS[name][0], doc=_FIELD_DOCS[name][1])
                  for name, size in field.FIELD_BLOCKS),
                ParamBlock("field_kappa", 1, live=True, unit="-",
                           doc="kappa of the tilt terms' bound exp(mu + kappa sigma) of the tilt field"))


def _map_blocks(blocks: dict[str, ca.SX]) -> tuple:
    return tuple(blocks[name] for name, _ in kernel.MAP_BLOCKS)


def learned_wave_map(x, y, t, blocks: dict[str, ca.SX]):
    """The learned map's mean at (x, y, t) from its parameter blocks."""
    return kernel.mean(x, y, t, *_map_blocks(blocks))


def learned_envelope(x, y, blocks: dict[str, ca.SX]):
    """The learned map's envelope at (x, y): its slow spatial part (kernel.envelope)."""
    return kernel.envelope(x, y, *_map_blocks(blocks))


def _field_blocks(blocks: dict[str, ca.SX]) -> tuple:
    return tuple(blocks[name] for name, _ in field.FIELD_BLOCKS)


def learned_tilt_bound(x, y, blocks: dict[str, ca.SX]):
    """The learned tilt field's bound of E[phi^2] (rad^2) at (x, y), kappa the block field_kappa (field.bound)."""
    return field.bound(x, y, blocks["field_kappa"][0], *_field_blocks(blocks))


def tilt_field_aux(goal: ca.SX, p: ca.SX, t: ca.SX, blocks: dict[str, ca.SX]) -> tuple[tuple[str, ca.Function], ...]:
    """`tilt_log_mean` and `tilt_log_std`: mu and sigma of the learned log tilt field at (goal[0], goal[1]),
    from which the controller makes the bounds of its landing decision."""
    mu, sigma = field.log_mean_and_std(goal[0], goal[1], *_field_blocks(blocks))
    return tuple((name, ca.Function(name, [goal, p, t], [value]))
                 for name, value in (("tilt_log_mean", mu), ("tilt_log_std", sigma)))
