"""A small fixed-step co-simulation master (FMI 2.0 or FMI 3.0) for the plant + controller pair.

It couples a plant FMU (``FlexibleJoint`` or any FMU with the same interface: input ``u``,
outputs ``x[1]`` .. ``x[4]``) and the controller FMU ``TsFuzzyMrac`` with the controller's timing
contract (``src/models/ts_fuzzy_mrac.rs``), a Gauss-Seidel sampled-data loop::

    for k = 0, 1, ..., N-1 with t_k = k * step (computed, never accumulated):
        controller.x[1..4]        <- plant.y[1..4]          (measured plant outputs at t_k;
                                                             x[1..4] if the plant has no y)
        controller.qd, qd_d1..d4  <- trajectory_derivs(t_k) (exact derivatives)
        controller.doStep(t_k, step)                          (samples, computes u for [t_k, t_k+1])
        plant.u                   <- controller.u
        plant.doStep(t_k, step)                               (torque held over the step)

With ``scheme="jacobi"`` the plant instead gets the torque of the previous sample (u = 0 over
the first step), which is what libcosim's fixed-step algorithm does: both slaves step in
parallel from the outputs exchanged after the previous step.

Initialization: both FMUs are instantiated and given their start values; the plant is
initialized first, then the controller's inputs are set from the plant's initial outputs and
qd(0) *inside* the controller's initialization mode (before fmi2ExitInitializationMode, which
starts the reference model and the differentiator at those values).

The recorded rows follow the closed-loop FMU ``FlexibleJointMrac`` at communication step
``step``: row k holds the plant outputs at t_k, qd(t_k), and the controller outputs of the last
sample before t_k (the torque ``u`` applied over [t_{k-1}, t_k], its e1, V, gains); row 0 holds
the controller's initial outputs (u = 0). So ``run_two_fmu(...)["x1"]`` is directly comparable
with ``fmpy.simulate_fmu(FlexibleJointMrac, output_interval=step)["x[1]"]``.

Public API
----------
``trajectory_derivs(kind, t)``   desired trajectory and its first four derivatives.
``run_two_fmu(plant_fmu, controller_fmu, stop_time, step=1e-3, trajectory=..., plant_start={},
controller_start={}, record_gains=True, scheme="gauss-seidel")``  the master loop; a dict of
numpy arrays.
``run_one_fmu(fmu, stop_time, step=1e-3, start={}, output=None, steps="constant")``  one FMU
(the closed loop) stepped at t_k = k*step, with the constant step (as fmucontainer steps what it
embeds) or with t_{k+1} - t_k (as fmpy.simulate_fmu does).
``rms(a)``, ``GAIN_NAMES``, ``CONTROLLER_INPUTS``, ``PLANT_STATE``  small helpers/constants.

The FMUs may be FMI 2.0 (``fmpy.fmi2.FMU2Slave``) or FMI 3.0 (``fmpy.fmi3.FMU3Slave``) Co-Simulation
archives, told apart by their model description: ``slaves.py`` makes the same calls in the same
order under either standard (FMI 3.0 has no fmi2SetupExperiment: the start and stop time go to
fmi3EnterInitializationMode) and addresses variables by their FMI 2.0 names, mapping them onto
FMI 3.0 array variables where the FMI 3.0 XML declares ``<Dimension>`` (``fmi3_names.py``). With
the same model code the FMI 3.0 run is the FMI 2.0 run bit for bit
(``tests/python/test_fmi3_scenarios.py``).

Only numpy, fmpy and the two sibling modules are needed. Example::

    import cosim
    r = cosim.run_two_fmu("fmu/FlexibleJoint.fmu", "fmu/TsFuzzyMrac.fmu", 30.0,
                          trajectory=("sine", 0.5, 1.0),
                          plant_start={"x0[1]": 0.0, "x0[3]": 0.0})
    print(cosim.rms(r["x1"] - r["qd"]))
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence, Union

import numpy as np

from slaves import open_slave

__all__ = [
    "trajectory_derivs",
    "run_two_fmu",
    "run_one_fmu",
    "rms",
    "normalize_trajectory",
    "GAIN_NAMES",
    "CONTROLLER_INPUTS",
    "PLANT_STATE",
]

#: Plant outputs, in the order of the controller inputs x[1..4].
PLANT_STATE = ("x[1]", "x[2]", "x[3]", "x[4]")
#: The plant's measured signals (its sensor model); fed to the controller when the plant has them.
PLANT_MEASURED = ("y[1]", "y[2]", "y[3]", "y[4]")
#: Controller trajectory inputs: qd and its first four derivatives.
TRAJECTORY_INPUTS = ("qd", "qd_d1", "qd_d2", "qd_d3", "qd_d4")
CONTROLLER_INPUTS = PLANT_STATE + TRAJECTORY_INPUTS
#: Adaptive gains exposed by the controller (3 rows; EFM uses rows 1-2, row 3 stays constant).
GAIN_NAMES = tuple(f"K[{j},{i}]" for j in (1, 2, 3) for i in (1, 2, 3, 4)) + tuple(
    f"Lg[{j}]" for j in (1, 2, 3)
)
#: Scalar controller outputs recorded besides the gains.
CONTROLLER_SCALARS = ("u", "e1", "V", "xm[1]", "xm[2]", "xm[3]", "xm[4]")

# Coefficients of tau^5 .. tau^9 of the smooth step s(tau) (src/control/trajectory.rs).
_SMOOTH = (126.0, -420.0, 540.0, -315.0, 70.0)

TrajectorySpec = Union[str, Sequence]


def normalize_trajectory(kind: TrajectorySpec) -> tuple:
    """Canonical form of a trajectory spec.

    Accepted: ``"regulation"`` or ``("regulation",)`` (qd = 0); ``("sine", amp, freq)``
    (qd = amp sin(freq t)); ``("smoothstep", amp, rise_time)`` (the closed-loop FMU's
    trajectory 3). Returns ``("regulation",)``, ``("sine", amp, freq)`` or
    ``("smoothstep", amp, rise_time)`` with float parameters."""
    if isinstance(kind, str):
        kind = (kind,)
    if not kind:
        raise ValueError("empty trajectory spec")
    name = str(kind[0]).lower()
    if name == "regulation" and len(kind) == 1:
        return ("regulation",)
    if name == "sine" and len(kind) == 3:
        return ("sine", float(kind[1]), float(kind[2]))
    if name in ("smoothstep", "smooth_step") and len(kind) == 3:
        if not float(kind[2]) > 0.0:
            raise ValueError("smoothstep rise time must be > 0")
        return ("smoothstep", float(kind[1]), float(kind[2]))
    raise ValueError(
        f"unknown trajectory {kind!r}: use ('regulation',), ('sine', amp, freq) or "
        "('smoothstep', amp, rise_time)"
    )


def trajectory_derivs(kind: TrajectorySpec, t) -> np.ndarray:
    """[qd, qd', qd'', qd''', qd''''] at time(s) t, exact (no numerical differentiation).

    ``t`` may be a scalar (returns shape (5,)) or an array (returns shape (5, len(t)))."""
    spec = normalize_trajectory(kind)
    ts = np.asarray(t, dtype=float)
    out = np.zeros((5,) + ts.shape)
    if spec[0] == "sine":
        _, a, w = spec
        s, c = np.sin(w * ts), np.cos(w * ts)
        out[0] = a * s
        out[1] = a * w * c
        out[2] = -a * w**2 * s
        out[3] = -a * w**3 * c
        out[4] = a * w**4 * s
    elif spec[0] == "smoothstep":
        _, a, dur = spec
        tau = np.clip(ts / dur, 0.0, 1.0)
        scale = a
        for d in range(5):
            acc = np.zeros_like(tau)
            for i, coef in enumerate(_SMOOTH):
                n = 5 + i
                falling = math.prod(range(n - d + 1, n + 1))
                acc = acc + coef * falling * tau ** (n - d)
            out[d] = scale * acc
            scale /= dur
        # outside (0, dur) the step is flat: value 0 before, amp after, derivatives 0
        out[1:, (ts <= 0.0) | (ts >= dur)] = 0.0
        out[0, ts <= 0.0] = 0.0
        out[0, ts >= dur] = a
    return out


def rms(a) -> float:
    """Root mean square of an array."""
    a = np.asarray(a, dtype=float)
    return float(np.sqrt(np.mean(a * a)))


def run_two_fmu(
    plant_fmu,
    controller_fmu,
    stop_time: float,
    step: float = 1e-3,
    trajectory: TrajectorySpec = ("sine", 0.5, 1.0),
    plant_start: Mapping[str, object] | None = None,
    controller_start: Mapping[str, object] | None = None,
    record_gains: bool = True,
    scheme: str = "gauss-seidel",
    measured: bool = True,
) -> dict:
    """Co-simulate plant and controller FMUs (FMI 2.0 or 3.0 CS) from t = 0 to ``stop_time``.

    Parameters
    ----------
    plant_fmu, controller_fmu : path of the ``.fmu`` files (FMI 2.0 or 3.0 Co-Simulation; the
        variable names below are FMI 2.0 names, mapped onto FMI 3.0 arrays where needed).
    stop_time : end time in s; the loop runs N = round(stop_time / step) steps.
    step : communication step = controller sample period, in s.
    trajectory : ``("sine", amp, freq)``, ``("regulation",)`` or ``("smoothstep", amp, rise)``.
    plant_start, controller_start : start values by variable name (parameters such as
        ``"x0[1]"``, ``"k"``, ``"fuzzyModel"``, ``"adaptive"``), set before initialization.
    record_gains : also record the controller's gains ``K[j,i]`` and ``Lg[j]``.
    scheme : ``"gauss-seidel"`` (default, the controller's timing contract: the torque computed
        at t_k drives the plant over [t_k, t_k+1]) or ``"jacobi"`` (both FMUs step in parallel
        from the previous outputs, as libcosim's fixed-step algorithm does: the plant gets the
        torque of the sample at t_{k-1}, i.e. one step late, and u = 0 over the first step).
    measured : feed the controller the plant's measured outputs ``y[1..4]`` (its sensor model;
        equal to ``x[1..4]`` with the default exact sensors) when the plant has them, else its
        state ``x[1..4]``.

    Returns
    -------
    dict of numpy arrays of length N + 1: ``time`` (t_k = k*step), ``x1`` .. ``x4`` (plant
    outputs at t_k), ``qd`` (qd(t_k)), ``u``, ``e1``, ``V``, ``xm1`` .. ``xm4`` (controller
    outputs of the sample at t_{k-1}; initial outputs at row 0) and, with ``record_gains``, one
    entry per name in ``GAIN_NAMES`` (only those the controller FMU has). Raises
    ``fmpy.fmi1.FMICallException`` if an FMU call fails (e.g. the controller diverges).
    """
    if not (step > 0.0 and math.isfinite(step)):
        raise ValueError("step must be a positive finite number")
    n = int(round(stop_time / step))
    if n < 1 or abs(n * step - stop_time) > 1e-9 * max(1.0, stop_time):
        raise ValueError(f"stop_time {stop_time} is not a positive multiple of step {step}")
    if scheme not in ("gauss-seidel", "jacobi"):
        raise ValueError(f"scheme must be 'gauss-seidel' or 'jacobi', not {scheme!r}")
    jacobi = scheme == "jacobi"
    spec = normalize_trajectory(trajectory)
    times = np.arange(n + 1) * step
    qd_all = trajectory_derivs(spec, times)

    plant = open_slave(plant_fmu, "plant")
    ctrl = open_slave(controller_fmu, "controller")
    try:
        has_y = measured and all(plant.has(nm) for nm in PLANT_MEASURED)
        gain_names = [g for g in GAIN_NAMES if ctrl.has(g)] if record_gains else []
        scalar_names = [s for s in CONTROLLER_SCALARS if ctrl.has(s)]
        out_names = scalar_names + gain_names
        # bound readers and writers, resolved once (FMI 3.0: whole arrays, gathered here)
        p_get_x = plant.real_getter(PLANT_STATE)
        p_get_y = plant.real_getter(PLANT_MEASURED) if has_y else p_get_x
        p_set_u = plant.real_setter(["u"])
        c_set_in = ctrl.real_setter(CONTROLLER_INPUTS)
        c_get_u = ctrl.real_getter(["u"])
        c_get_out = ctrl.real_getter(out_names)

        for f in (plant, ctrl):
            f.instantiate(0.0, float(stop_time))

        plant.set_values(plant_start or {})
        plant.enter_initialization()
        plant.exit_initialization()
        x = p_get_x()
        y = p_get_y()

        ctrl.set_values(controller_start or {})
        ctrl.enter_initialization()
        c_set_in(list(y) + qd_all[:, 0].tolist())
        ctrl.exit_initialization()

        xs = np.empty((n + 1, 4))
        cs = np.empty((n + 1, len(out_names)))
        xs[0] = x
        cs[0] = c_get_out()
        c_step, p_step = ctrl.do_step, plant.do_step
        qd_rows = qd_all.T.tolist()
        u_prev = c_get_u()  # initial output (0) for the Jacobi scheme's first step
        for k in range(n):
            t = float(times[k])
            c_set_in(list(y) + qd_rows[k])
            c_step(t, step)
            u_now = c_get_u()
            p_set_u(u_prev if jacobi else u_now)
            u_prev = u_now
            p_step(t, step)
            x = p_get_x()
            y = p_get_y() if has_y else x
            xs[k + 1] = x
            cs[k + 1] = c_get_out()
    finally:
        ctrl.close()
        plant.close()

    result = {"time": times, "qd": qd_all[0].copy()}
    for i in range(4):
        result[f"x{i + 1}"] = xs[:, i].copy()
    for j, nm in enumerate(out_names):
        key = nm.replace("[", "").replace("]", "") if nm.startswith("xm") else nm
        result[key] = cs[:, j].copy()
    return result


def run_one_fmu(
    fmu,
    stop_time: float,
    step: float = 1e-3,
    start: Mapping[str, object] | None = None,
    output: Sequence[str] | None = None,
    steps: str = "constant",
) -> dict:
    """Step one FMU (FMI 2.0 or 3.0 CS, e.g. the closed loop FlexibleJointMrac) from t = 0 to
    ``stop_time`` at the communication points t_k = k*step.

    ``steps="constant"``: doStep(t_k, step), the same ``step`` every time, as fmucontainer steps
    what it embeds. ``steps="grid"``: doStep(t_k, t_{k+1} - t_k), as ``fmpy.simulate_fmu`` does;
    with step = 1e-3 the difference t_{k+1} - t_k is not 1e-3 in the last bits for most k, and
    the closed loop's internal clock follows the step it is given, so the two rules give runs
    that differ by round-off (amplified by the adaptive loop).

    ``start``: start values by FMI 2.0 name. ``output``: Real/Float64 variables to record by
    FMI 2.0 name (default: every output). Returns a dict of numpy arrays of length N + 1:
    ``time`` and one column per output name; row 0 after initialization."""
    if steps not in ("constant", "grid"):
        raise ValueError(f"steps must be 'constant' or 'grid', not {steps!r}")
    n = int(round(stop_time / step))
    if n < 1 or abs(n * step - stop_time) > 1e-9 * max(1.0, stop_time):
        raise ValueError(f"stop_time {stop_time} is not a positive multiple of step {step}")
    f = open_slave(fmu, "fmu")
    try:
        if output is None:
            output = [nm for nm, e in f.names.items()
                      if e.variable.causality == "output" and e.variable.type in ("Real", "Float64")]
        get = f.real_getter(output)
        f.instantiate(0.0, float(stop_time))
        f.set_values(start or {})
        f.enter_initialization()
        f.exit_initialization()
        rows = np.empty((n + 1, len(output)))
        rows[0] = get()
        do_step, grid = f.do_step, steps == "grid"
        for k in range(n):
            t = k * step
            do_step(t, (k + 1) * step - t if grid else step)
            rows[k + 1] = get()
    finally:
        f.close()
    result = {"time": np.arange(n + 1) * step}
    for j, nm in enumerate(output):
        result[nm] = rows[:, j].copy()
    return result
