"""Benchmark: nonlinear sac20 runs (ON and LQR, LuGre on all 40 connections) against OpenSeesPy's friction run.

Run on demand (not a test)::

    python benchmarks/bench_nonlinear.py [--records DIR] [--repeat 5] [--reference-src OLD/src]

The vfcc runs are the paper's passive-on and semi-active cases (:func:`vfcc.control.cases.paper_case`
``"sac20", "on" | "lqr"``: LuGre friction at Table 2's F_cp on all 40 nodes, rubber bumpers, clipped
LQR of eq. 36) under 60 s of CHY093-N × 1.64 at dt = 5 ms (a seeded synthetic record when the records
folder is absent). Timed in the same run, interleaved:

- ``loop``: the compiled stepping loop alone (one thread), today's and the frozen pre-issue-12 kernel
  (``legacy_kernels.py``) on the same inputs — their results are compared too;
- ``loop`` of another checkout (``--reference-src OLD/src``): the same loops of that code in a fresh
  process per round on the same inputs, its rounds interleaved with this tree's (reference / this);
- ``simulate``: the whole public call (exact discretisation, stepping, xarray Dataset with the device
  variables; with and without the energy histories);
- OpenSeesPy, what an engineer would use instead for the ON case: the same structure with every
  connection a zeroLength of Elastic(k_c, c_c0) ∥ ElasticPP(σ0 = F_cp / 1 mm, ε_y = 1 mm) (rigid-plastic
  friction with LuGre's pre-sliding stiffness), Newmark average acceleration, Newton. Its peak drift and
  peak absolute floor acceleration are compared with vfcc's ON run (goal: within 2 %; the bumpers are
  left out of the OpenSees model, so the vfcc run is checked to have no bumper contact).

Writes ``results/bench_nonlinear.json``.
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from _record import DEFAULT_RECORDS, Record, ground_motion, run_in_checkout
from bench_linear import build_opensees_model
from legacy_kernels import legacy_simulate_devices
from vfcc.control.cases import CaseSetup, paper_case
from vfcc.devices.lugre import P_SIGMA0
from vfcc.simulate import Excitation, discretize, simulate
from vfcc.simulate._nonlinear import simulate_devices_compiled

DT, DURATION, SCALE = 0.005, 60.0, 1.64  # Table 1 scale factor of EQ5 for the 20-story building

#: The reference checkout's loops, run by ``python -c`` with its src/ first on the path: argv = ground motion
#: (.npy), dt, repeats; prints {case: [cpu seconds of each repeat]} after one warm-up run per case.
_REFERENCE_LOOPS = """
import json, sys, time
import numpy as np
from vfcc.control.cases import paper_case
from vfcc.simulate import discretize
from vfcc.simulate._nonlinear import simulate_devices_compiled
ag, dt, repeats = np.load(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
out = {}
for case in ("on", "lqr"):
    s = paper_case("sac20", case)
    n = s.model.n
    inputs = np.zeros((1, ag.size, 1 + 3 * n))
    inputs[0, :, 0] = ag
    active = np.zeros(inputs.shape[2], dtype=bool)
    active[0] = True
    disc = discretize(s.model.state_space(), dt, active_inputs=active, include_devices=True)
    loop = (s.model, disc, inputs, np.zeros((1, 6 * n)), s.devices, s.controller)
    simulate_devices_compiled(*loop, threads=1)
    out[case] = []
    for _ in range(repeats):
        t0 = time.thread_time()
        simulate_devices_compiled(*loop, threads=1)
        out[case].append(time.thread_time() - t0)
print(json.dumps(out))
"""


def reference_loops(src: Path, ag: np.ndarray, repeats: int) -> dict[str, list[float]]:
    """CPU seconds of the sac20 ON and LQR loops of the checkout ``src`` (fresh process, ``repeats`` each)."""
    return run_in_checkout(src, _REFERENCE_LOOPS, ag, DT, repeats)


def opensees_friction(setup: CaseSetup, ag: np.ndarray, dt: float) -> tuple[dict[str, float], float]:
    """Peak drift ratio and absolute floor acceleration of the OpenSees ON model, and the analysis time [s]."""
    import openseespy.opensees as ops

    model = setup.model
    n = model.n
    lugre, has, _, _ = setup.devices.tables()
    tags = build_opensees_model(model, connection_damping=False)
    for j, tag in enumerate(tags["cladding"]):  # replace each connection by Elastic ∥ ElasticPP
        ops.remove("element", 5000 + j)
        k_c, c_c = float(model.connection.stiffness[j]), float(model.connection.damping[j])
        elastic = 7000 + j
        if c_c > 0:
            ops.uniaxialMaterial("Elastic", elastic, k_c, c_c)
        else:
            ops.uniaxialMaterial("Elastic", elastic, k_c)
        mat = elastic
        if has[j]:
            sigma0 = float(lugre[j, P_SIGMA0])
            f_cp = float(setup.devices.capacities[j])
            ops.uniaxialMaterial("ElasticPP", 8000 + j, sigma0, f_cp / sigma0)
            ops.uniaxialMaterial("Parallel", 9000 + j, elastic, 8000 + j)
            mat = 9000 + j
        floor = j // 2 if j % 2 == 0 else j // 2 + 1
        ops.element("zeroLength", 5000 + j, floor, tag, "-mat", mat, "-dir", 1)
    ops.timeSeries("Path", 1, "-dt", dt, "-values", *ag.tolist())
    ops.pattern("UniformExcitation", 1, 1, "-accel", 1)
    ops.constraints("Plain")
    ops.numberer("RCM")
    ops.system("BandGeneral")
    ops.test("NormDispIncr", 1e-10, 50)
    ops.algorithm("Newton")
    ops.integrator("Newmark", 0.5, 0.25)
    ops.analysis("Transient")
    floors = list(range(1, n + 1))
    with tempfile.TemporaryDirectory() as tmp:
        disp, acc = os.path.join(tmp, "disp.txt"), os.path.join(tmp, "acc.txt")
        ops.recorder("Node", "-file", disp, "-precision", 12, "-node", *floors, "-dof", 1, "disp")
        ops.recorder("Node", "-file", acc, "-precision", 12, "-timeSeries", 1, "-node", *floors, "-dof", 1, "accel")
        t0 = time.perf_counter()
        status = ops.analyze(ag.size - 1, dt)
        elapsed = time.perf_counter() - t0
        ops.wipe()
        if status != 0:
            raise RuntimeError("OpenSees friction analysis failed")
        x = np.loadtxt(disp)
        a = np.loadtxt(acc)
    below = np.hstack([np.zeros((x.shape[0], 1)), x[:, :-1]])
    drift = (x - below) / model.building.story_heights
    return {"drift": float(np.abs(drift).max()), "accel": float(np.abs(a).max())}, elapsed


def main() -> None:
    formatter = argparse.RawDescriptionHelpFormatter
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=formatter)
    parser.add_argument("--records", type=Path, default=DEFAULT_RECORDS)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--reference-src", type=Path, default=None, help="src/ of the code to compare the loop with")
    args = parser.parse_args()

    ag, label = ground_motion(args.records if args.records.exists() else None, DT, DURATION)
    ag = SCALE * ag
    exc = Excitation(dt=DT, ground_acceleration=ag, name="bench")
    record = Record("bench_nonlinear", "sac20 ON/LQR 60 s at 5 ms: vfcc loop (new, pre-issue) and simulate vs OpenSees")
    record.result("record", f"{label} x {SCALE}")
    record.result("reference src", None if args.reference_src is None else str(args.reference_src))
    setups = {case: paper_case("sac20", case) for case in ("on", "lqr")}
    model = setups["on"].model
    print(f"model: sac20 + cladding ({model.n_dof} DOF, {2 * model.n_dof} states), 40 LuGre connections")
    print(f"record: {label} x {SCALE}; steps: {ag.size - 1} at dt = {DT} s")

    inputs = np.zeros((1, ag.size, 1 + 3 * model.n))
    inputs[0, :, 0] = ag
    active = np.zeros(inputs.shape[2], dtype=bool)
    active[0] = True
    x0 = np.zeros((1, 6 * model.n))
    loops = {}
    for case, s in setups.items():
        disc = discretize(s.model.state_space(), DT, active_inputs=active, include_devices=True)
        loops[case] = (s.model, disc, inputs, x0, s.devices, s.controller)
        ds = simulate(s.model, exc, devices=s.devices, controller=s.controller)  # compile, warm the caches
        new = simulate_devices_compiled(*loops[case], threads=1)
        old = legacy_simulate_devices(*loops[case])
        peak = float(np.abs(old[0]).max())
        record.result(f"{case}: max |new - pre-issue| state / peak", float(np.abs(new[0] - old[0]).max()) / peak)
        p = {
            "drift": float(np.abs(ds.drift_ratio).max()),
            "accel": float(np.abs(ds.floor_acceleration).max()),
            "bumper_contact": bool(float(ds.bumper_indentation.max()) > 0.0),
        }
        record.result(f"vfcc {case} peaks", p)
        print(f"vfcc {case:3s}: peak drift {100 * p['drift']:.4f} %, peak floor acc. {p['accel']:.4f} m/s2")

    opensees = True
    for _ in range(args.repeat):  # interleaved: a change of machine load affects every program alike
        for case, s in setups.items():
            a = loops[case]
            t0 = time.thread_time()
            simulate_devices_compiled(*a, threads=1)
            record.time(f"{case} loop new (cpu)", time.thread_time() - t0)
            t0 = time.thread_time()
            legacy_simulate_devices(*a)
            record.time(f"{case} loop pre-issue (cpu)", time.thread_time() - t0)
            t0 = time.perf_counter()
            simulate_devices_compiled(*a, threads=1)
            record.time(f"{case} loop new", time.perf_counter() - t0)
            t0 = time.perf_counter()
            legacy_simulate_devices(*a)
            record.time(f"{case} loop pre-issue", time.perf_counter() - t0)
            for energy in (True, False):
                t0 = time.perf_counter()
                simulate(s.model, exc, devices=s.devices, controller=s.controller, energy=energy)
                record.time(f"{case} simulate{'' if energy else ' energy=False'}", time.perf_counter() - t0)
        if args.reference_src is not None:
            for case, times in reference_loops(args.reference_src, ag, 3).items():
                for t in times:
                    record.time(f"{case} loop reference (cpu)", t)
        if opensees:
            try:
                peaks, t = opensees_friction(setups["on"], ag, DT)
            except (ImportError, RuntimeError) as exc_info:
                print(f"OpenSeesPy unavailable ({exc_info}); install libblas3 liblapack3 and openseespy")
                opensees = False
            else:
                record.time("opensees friction on", t)
                record.result("opensees on peaks", peaks)

    for case in setups:
        t_new, t_old = record.best(f"{case} loop new"), record.best(f"{case} loop pre-issue")
        c_new, c_old = record.best(f"{case} loop new (cpu)"), record.best(f"{case} loop pre-issue (cpu)")
        t_sim, t_sim_ne = record.best(f"{case} simulate"), record.best(f"{case} simulate energy=False")
        record.ratio(f"{case} loop pre-issue / new (wall)", t_old / t_new)
        record.ratio(f"{case} loop pre-issue / new (cpu)", c_old / c_new)
        if args.reference_src is not None:
            c_ref = record.best(f"{case} loop reference (cpu)")
            record.ratio(f"{case} loop reference / new (cpu)", c_ref / c_new)
            print(f"vfcc {case:3s}: loop cpu {1e3 * c_new:7.1f} ms, reference {1e3 * c_ref:7.1f} ms "
                  f"({c_ref / c_new:4.2f}x)")
        print(
            f"vfcc {case:3s}: loop {1e3 * t_new:7.1f} ms (pre-issue {1e3 * t_old:7.1f} ms, {t_old / t_new:4.2f}x; "
            f"cpu {c_old / c_new:4.2f}x); simulate {1e3 * t_sim:7.1f} ms, energy=False {1e3 * t_sim_ne:7.1f} ms"
        )
    if opensees:
        t_ops = record.best("opensees friction on")
        print(f"OpenSeesPy ON friction (Newton): {1e3 * t_ops:8.1f} ms (analyze only)")
        for case in setups:
            # simulate with its default energy histories, without them (OpenSees computes none), the loop alone
            for label_, key in (("simulate", f"{case} simulate"),
                                ("simulate energy=False", f"{case} simulate energy=False"),
                                ("loop", f"{case} loop new")):  # fmt: skip
                ratio = t_ops / record.best(key)
                goal = ">= 35" if (case, label_) == ("lqr", "simulate") else ""
                record.ratio(f"opensees friction / vfcc {case} {label_}", ratio, goal)
                print(f"  OpenSees / vfcc {case} {label_:21s}: {ratio:6.1f}x")
        ops_peaks = record.data["results"]["opensees on peaks"]
        vfcc_peaks = record.data["results"]["vfcc on peaks"]
        for key in ("drift", "accel"):
            rel = abs(vfcc_peaks[key] - ops_peaks[key]) / ops_peaks[key]
            record.result(f"on peak {key}: |vfcc - opensees| / opensees", rel)
            record.result(f"on peak {key} within 2 %", rel <= 0.02)
            print(f"  ON peak {key}: vfcc {vfcc_peaks[key]:.5g}, OpenSees {ops_peaks[key]:.5g} ({100 * rel:.2f} %)")
        if vfcc_peaks["bumper_contact"]:
            print("  note: the vfcc ON run has bumper contact, which the OpenSees model leaves out")
    record.write()


if __name__ == "__main__":
    main()
