"""fmu/FlexibleJointLoop.ssp (SSP 1.0, written by python/ssp.py from `cargo fmu`) under libcosim.

1. The SystemStructure.ssd validates against the SSP 1.0 schemas (the copies fmpy ships), names
   the two FMUs it carries, and those are byte-identical to fmu/TsFuzzyMrac.fmu and
   fmu/FlexibleJoint.fmu (the SSP is not stale).
2. libcosim (libcosimpy 0.0.6, its SSP loader, in a subprocess: it can segfault) runs the SSP
   for its default experiment (10 s, the 1 ms fixed step of the OSP annotation). Its fixed-step
   master is Jacobi (the controller's torque reaches the plant one step late), so x[1] must equal
   ``cosim.run_two_fmu(..., scheme="jacobi")`` to <= 1e-9 rad at every step; the difference to the
   Gauss-Seidel closed-loop FMU (FlexibleJointMrac, trajectory = 1) is that one-step torque delay,
   reported and bounded, and regulation still reaches |x1| <= 1e-3 rad after 5 s.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import numpy as np
import pytest

fmpy = pytest.importorskip("fmpy")

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "python"))
import cosim  # noqa: E402

STEP = 1e-3
T_END = 10.0
MATCH = 1e-9  # rad, libcosim vs the Jacobi master of cosim.py
JACOBI_VS_GS_MAX = 1e-2  # rad, bound on the one-step-delay difference (measured 3.3e-3)
REG_MAX = 1e-3  # rad, |x1| after 5 s
SUBPROCESS_TIMEOUT = 180  # s

RUN_SSP = textwrap.dedent('''
    import json, sys
    import numpy as np
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    cfg = json.loads(sys.argv[1])
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(cfg["ssp"])  # step from the SSP's OSP annotation
    p = ex.slave_index_from_instance_name("plant")
    c = ex.slave_index_from_instance_name("controller")
    pv = {v.name.decode(): v.reference for v in ex.slave_variables(p)}
    cv = {v.name.decode(): v.reference for v in ex.slave_variables(c)}
    n = cfg["steps"]
    ts = CosimObserver.create_time_series(buffer_size=n + 10)
    ex.add_observer(ts)
    assert ts.start_time_series(p, pv["x[1]"], CosimVariableType.REAL)
    assert ts.start_time_series(c, cv["u"], CosimVariableType.REAL)
    assert ex.simulate_until(target_time=cfg["end_ns"]), "simulate_until failed"
    t, sn, x1 = ts.time_series_real_samples(p, pv["x[1]"], from_step=0, sample_count=n + 1)
    _, sn_u, u = ts.time_series_real_samples(c, cv["u"], from_step=0, sample_count=n + 1)
    assert list(sn) == list(sn_u)
    np.savez(cfg["out"], time_ns=np.array(t), step=np.array(sn), x1=np.array(x1), u=np.array(u),
             end_ns=ex.status().current_time, slaves=ex.num_slaves())
''')


@pytest.fixture(scope="module")
def ssp(fmu_dir, require_fmu) -> Path:
    require_fmu("TsFuzzyMrac")  # skips if nothing has been built
    path = fmu_dir / "FlexibleJointLoop.ssp"
    assert path.is_file(), "fmu/FlexibleJointLoop.ssp is missing (`cargo fmu` writes it)"
    return path


def test_ssd_is_valid_ssp_1_0_and_carries_the_current_fmus(ssp, fmu_dir):
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(ssp), validate=True)  # raises on a schema violation
    assert ssd.version == "1.0" and ssd.name == "FlexibleJointLoop"
    comps = {c.name: c for c in ssd.system.elements}
    assert {n: c.source for n, c in comps.items()} == {
        "controller": "resources/TsFuzzyMrac.fmu", "plant": "resources/FlexibleJoint.fmu"}
    links = {(c.startElement, c.startConnector, c.endElement, c.endConnector)
             for c in ssd.system.connections}
    assert links == {("plant", f"x[{i}]", "controller", f"x[{i}]") for i in range(1, 5)} | {
        ("controller", "u", "plant", "u")}
    with zipfile.ZipFile(ssp) as z:
        for name in ("TsFuzzyMrac", "FlexibleJoint"):
            assert z.read(f"resources/{name}.fmu") == (fmu_dir / f"{name}.fmu").read_bytes(), (
                f"FlexibleJointLoop.ssp carries a stale {name}.fmu: rerun `cargo fmu`")


@pytest.fixture(scope="module")
def libcosim_ssp(ssp, tmp_path_factory) -> dict:
    pytest.importorskip("libcosimpy")
    d = tmp_path_factory.mktemp("ssp")
    script = d / "run_ssp.py"
    script.write_text(RUN_SSP)
    steps = round(T_END / STEP)
    cfg = dict(ssp=str(ssp), steps=steps, end_ns=steps * 1_000_000, out=str(d / "r.npz"))
    proc = subprocess.run([sys.executable, str(script), json.dumps(cfg)], capture_output=True,
                          text=True, timeout=SUBPROCESS_TIMEOUT, cwd=d)
    tail = (proc.stdout[-1500:] + "\n" + proc.stderr[-1500:]).strip()
    if proc.returncode < 0:
        pytest.fail(f"libcosim subprocess died with signal {-proc.returncode}:\n{tail}")
    assert proc.returncode == 0, f"libcosim SSP run failed (rc {proc.returncode}):\n{tail}"
    return dict(np.load(cfg["out"]))


def test_libcosim_runs_the_ssp_as_the_jacobi_loop(libcosim_ssp, require_fmu, record_property):
    r = libcosim_ssp
    n = round(T_END / STEP)
    assert int(r["slaves"]) == 2
    assert int(r["end_ns"]) == n * 1_000_000, "the SSP's 1 ms / 10 s default experiment"
    assert len(r["x1"]) == n and np.array_equal(r["time_ns"], np.arange(n) * 1_000_000)
    plant, ctrl, closed = (str(require_fmu(m)) for m in
                           ("FlexibleJoint", "TsFuzzyMrac", "FlexibleJointMrac"))
    jac = cosim.run_two_fmu(plant, ctrl, T_END, step=STEP, trajectory=("regulation",),
                            record_gains=False, scheme="jacobi")
    gs = fmpy.simulate_fmu(closed, stop_time=T_END, output_interval=STEP,
                           start_values={"trajectory": 1}, output=["x[1]"])
    x1 = r["x1"]
    d_jac = float(np.abs(x1 - jac["x1"][:n]).max())
    d_gs = float(np.abs(x1 - gs["x[1]"][:n]).max())
    late = float(np.abs(x1[r["time_ns"] >= 5_000_000_000]).max())
    for name, value in (("ssp_libcosim_vs_jacobi_max_dx1", d_jac),
                        ("ssp_libcosim_vs_closed_loop_max_dx1", d_gs),
                        ("ssp_libcosim_max_abs_x1_after_5s", late)):
        record_property(name, value)
        print(f"[ssp] {name} = {value:.3g}")
    assert d_jac <= MATCH, f"libcosim's SSP run differs from the Jacobi master by {d_jac:.3g} rad"
    assert 1e-9 < d_gs <= JACOBI_VS_GS_MAX, f"one-step-delay difference {d_gs:.3g} rad"
    assert late <= REG_MAX
