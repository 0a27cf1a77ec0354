#!/usr/bin/env python3
"""Benchmarks of twip's Python interface, each against its baseline, measured in one run:

  a. call overhead: twip.simulate of a 0.1 s open-loop run timed from Python against the run's
     own time inside the library (Result.wall_time);
  b. array dynamics on 1,000,000 states: twip.time_derivatives and one twip.rk4 step against the
     same equations in numpy (numpy_twip.py), both on one core;
  c. the vector environment: 1,024 robots at 100 Hz control with RK4 at 1 ms, twip.VectorEnv on
     one thread and on every core, against the same environment in numpy (NumpyBalanceEnv);
  d. a Python controller in the closed loop: the cost per controller tick of calling Python
     instead of the built-in LQR.

Prints the machine and a Markdown table; --json FILE also writes every number. Times are medians
of repeats (their minimum is in the JSON): on a shared machine the spread is large. Usage, from
the source tree with the package built into build/python:

  PYTHONPATH=build/python python3 bench/python/bench_python.py [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shlex
import statistics
import sys
import time
from pathlib import Path

import numpy as np

import twip

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy_twip  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]

ENV_SCENARIO = {
    "robot": {"preset": "ghaffari2015"},
    "simulation": {"duration": 10, "output_step": 0.01, "integrator": "rk4", "step": 1e-3},
    "controller": {"type": "lqr", "rate": 100, "torque_limit": 2.0},
    "initial": {"gamma": 0.05},
    "events": {"pitch_limit": "pi/2"},
}


def stats(wall: list[float], cpu: list[float] | None = None) -> dict:
    """Median and minimum of wall times [s]; with cpu, the median process CPU time [s] too: the
    time the work took on the cores it got, less sensitive to other jobs than wall time."""
    out = {"median": statistics.median(wall), "min": min(wall), "repeats": len(wall)}
    if cpu is not None:
        out["cpu_median"] = statistics.median(cpu)
    return out


def measure(f, repeats: int, warmup: int = 1) -> dict:
    """stats of `repeats` calls of f after `warmup` untimed ones (lazy initialisation)."""
    for _ in range(warmup):
        f()
    wall, cpu = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        f()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return stats(wall, cpu)


# --- a. call overhead ----------------------------------------------------------------------------

def bench_call_overhead(repeats: int = 300) -> dict:
    sc = twip.Scenario.default(set={"simulation.duration": 0.1})
    for _ in range(5):
        twip.simulate(sc)
    outside, inside = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = twip.simulate(sc)
        outside.append(time.perf_counter() - t0)
        inside.append(r.wall_time)
    # Paired: each call's own difference, so that a slow moment of the machine cancels.
    overhead = [o - i for o, i in zip(outside, inside)]
    return {"scenario": "Scenario.default, simulation.duration = 0.1 (open loop, dopri5)",
            "python": stats(outside), "library": stats(inside), "overhead": stats(overhead)}


# --- b. array dynamics ---------------------------------------------------------------------------

def random_states(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    x = rng.uniform(-1.0, 1.0, (n, 9))
    x[:, 3] = rng.uniform(-1.2, 1.2, n)
    u = rng.uniform(-2.0, 2.0, (n, 2))
    return x, u


def bench_arrays(n: int = 1_000_000) -> dict:
    p = twip.preset("ghaffari2015")
    x, u = random_states(n)
    out = {"n": n, "preset": "ghaffari2015"}
    cases = {
        "time_derivatives": (lambda: twip.time_derivatives(p, x, u),
                             lambda: numpy_twip.time_derivatives(p, x, u)),
        "rk4_step": (lambda: twip.rk4(p, x, u, h=1e-3, steps=1),
                     lambda: numpy_twip.rk4(p, x, u, h=1e-3, steps=1)),
    }
    for name, (f_twip, f_numpy) in cases.items():
        t_twip = measure(f_twip, 15)
        t_numpy = measure(f_numpy, 5)
        out[name] = {"twip": t_twip, "numpy": t_numpy,
                     "twip_states_per_s": n / t_twip["median"],
                     "numpy_states_per_s": n / t_numpy["median"],
                     "twip_states_per_cpu_s": n / t_twip["cpu_median"],
                     "numpy_states_per_cpu_s": n / t_numpy["cpu_median"],
                     "ratio": t_numpy["median"] / t_twip["median"]}
    # What any fresh (N, 9) result costs: at this size new memory comes from the kernel, page by
    # page, and that is a large part of both sides' time.
    copy = measure(lambda: x.copy(), 9)
    out["fresh_copy"] = {"time": copy, "states_per_s": n / copy["median"]}
    return out


# --- c. vector environment -----------------------------------------------------------------------

def lqr_policy():
    """The built-in LQR of ENV_SCENARIO as a policy on the true state: keeps the robots up
    during the measurement and costs the same for both environments (it is not timed)."""
    r = twip.simulate(ENV_SCENARIO, set={"simulation.duration": 0.02})
    gain = np.asarray(r.summary["closed_loop"]["gain"])  # (2, 6) on xi, theta, gamma, u, ...
    half_r = 0.5 * twip.preset("ghaffari2015").r_w

    def policy(obs: np.ndarray) -> np.ndarray:
        z = np.column_stack([half_r * (obs[:, 4] + obs[:, 5]), obs[:, 2], obs[:, 3], obs[:, 6],
                             obs[:, 7], obs[:, 8]])
        return -z @ gain.T

    return policy


def time_steps(env, policy, steps: int, warmup: int = 5) -> dict:
    """stats of env.step alone, fed by the policy, after a reset and warm-up steps. No episode
    ends within them (the resets are measured on their own)."""
    obs, _ = env.reset(seed=0)
    for _ in range(warmup):
        obs = env.step(policy(obs))[0]
    wall, cpu = [], []
    for _ in range(steps):
        a = policy(obs)
        c0, t0 = time.process_time(), time.perf_counter()
        obs, _, terminated, truncated, _ = env.step(a)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        if terminated.any() or truncated.any():
            raise RuntimeError("an episode ended during the measurement")
    return stats(wall, cpu)


def bench_env(n: int = 1024, twip_steps: int = 600, numpy_steps: int = 100) -> dict:
    policy = lqr_policy()
    cores = os.cpu_count() or 1
    out = {"num_envs": n, "rate_hz": 100, "plant": "RK4 at 1 ms (10 steps per tick)",
           "cores": cores}
    for label, threads in (("twip_1_thread", 1), ("twip_all_cores", 0)):
        env = twip.VectorEnv(ENV_SCENARIO, n, threads=threads, seed=0)
        t = time_steps(env, policy, twip_steps)
        workers = 1 if threads == 1 else cores
        out[label] = {"threads": threads, "step": t, "env_steps_per_s": n / t["median"],
                      "env_steps_per_s_per_core": n / t["median"] / workers,
                      "env_steps_per_cpu_s": n / t["cpu_median"]}
        if threads == 1:
            out["twip_reset"] = measure(lambda: env.reset(seed=1), 5)
    env = numpy_twip.NumpyBalanceEnv(twip.preset("ghaffari2015"), n, rate=100, h=1e-3,
                                     torque_limit=2.0, duration=10.0, initial_gamma=0.05)
    t = time_steps(env, policy, numpy_steps, warmup=2)
    out["numpy"] = {"step": t, "env_steps_per_s": n / t["median"],
                    "env_steps_per_cpu_s": n / t["cpu_median"]}
    out["ratio_per_core"] = (out["twip_1_thread"]["env_steps_per_s_per_core"]
                             / out["numpy"]["env_steps_per_s"])
    return out


# --- d. Python controller ------------------------------------------------------------------------

def closed_loop_scenario() -> twip.Scenario:
    """examples/balance_lqr.toml without sensors (the controller sees the true state) and
    without the pitch limit, so that a controller that lets the robot fall still runs the full
    10 s: every variant below integrates the same number of steps and ticks."""
    d = twip.Scenario.load(ROOT / "examples" / "balance_lqr.toml").to_dict()
    d.pop("sensors", None)
    d["estimator"] = {"type": "true_state"}
    d["events"].pop("pitch_limit", None)
    d["scenario"]["name"] = "balance-lqr-true-state"
    return twip.Scenario.from_dict(d)


def python_lqr(gain, r_w: float):
    """The built-in LinearFeedbackController in Python (u = -K (z - z_ref), summed in the same
    order), so that its run is the built-in run bit for bit."""
    k1, k2 = ([float(v) for v in row] for row in gain)
    half_r = 0.5 * r_w

    def compute(t, x, ref):
        _, _, theta, gamma, phi1, phi2, u, theta_dot, gamma_dot = x.tolist()
        z = (half_r * (phi1 + phi2) - ref.xi, theta - ref.theta, gamma - ref.gamma, u - ref.u,
             theta_dot - ref.theta_dot, gamma_dot - ref.gamma_dot)
        u1 = u2 = 0.0
        for a, b, zj in zip(k1, k2, z):
            u1 += a * zj
            u2 += b * zj
        return -u1, -u2

    return compute


def bench_controller(repeats: int = 15) -> dict:
    sc = closed_loop_scenario()
    builtin = twip.simulate(sc)
    ticks = builtin.summary["closed_loop"]["ticks"]
    lqr = python_lqr(builtin.summary["closed_loop"]["gain"], sc.robot.r_w)
    controllers = {"builtin": None, "python_zero": lambda t, x, ref: (0.0, 0.0),
                   "python_lqr": lqr}
    out = {"scenario": "examples/balance_lqr.toml, no sensors, no pitch limit", "ticks": ticks,
           "rate_hz": builtin.summary["closed_loop"]["controller"]["rate"]}
    runs = {}
    for name, ctl in controllers.items():
        runs[name] = twip.simulate(sc, controller=ctl)
        out[name] = measure(lambda ctl=ctl: twip.simulate(sc, controller=ctl), repeats)
        if runs[name].summary["closed_loop"]["ticks"] != ticks:
            raise RuntimeError(f"{name}: a different number of ticks, not comparable")
    for name in ("python_zero", "python_lqr"):
        out[name]["per_tick_overhead"] = (
            (out[name]["median"] - out["builtin"]["median"]) / ticks)
    out["python_lqr_identical"] = bool(np.array_equal(runs["python_lqr"].states,
                                                      runs["builtin"].states))
    return out


# --- report --------------------------------------------------------------------------------------

def machine() -> dict:
    cpu = platform.processor() or platform.machine()
    flags: set[str] = set()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "model name":
                cpu = value.strip()
            elif key.strip() == "flags" and not flags:
                flags = set(value.split())
    except OSError:
        pass
    # The module does not report the lane kernels it picked; sim/batch.cpp takes TWIP_LANE_ISA
    # if set and supported, else the widest of avx512f / avx2 the CPU has.
    isa = os.environ.get("TWIP_LANE_ISA") or (
        "avx512" if "avx512f" in flags else "avx2" if "avx2" in flags else "generic")
    return {"cpu": cpu, "cores": os.cpu_count(), "lane_isa_inferred": isa,
            "load_average": os.getloadavg(), "python": platform.python_version(),
            "numpy": np.__version__, "twip": twip.__version__,
            "twip_module": str(Path(twip.__file__).resolve().parent)}


def markdown(res: dict) -> str:
    a, b, c, d = res["call_overhead"], res["arrays"], res["env"], res["controller"]
    us, ms = 1e6, 1e3

    def rate(wall: float, cpu: float) -> str:
        """Millions per second of wall time and, in brackets, per CPU second."""
        return f"{wall / 1e6:.3g} M/s ({cpu / 1e6:.3g})"

    def met(ok: bool) -> str:
        return "yes" if ok else "**no**"

    rows = [
        ("a. simulate 0.1 s open loop: from Python / inside (wall_time) / difference",
         f"{a['python']['median'] * us:.1f} µs", f"{a['library']['median'] * us:.1f} µs",
         f"{a['overhead']['median'] * us:.1f} µs", "", ""),
    ]
    for key, label in (("time_derivatives", "time_derivatives"), ("rk4_step", "rk4, one step")):
        r = b[key]
        target, ok = ("≥ 30x", met(r["ratio"] >= 30)) if key == "time_derivatives" else ("", "")
        rows.append((f"b. {label}, {b['n']:,} states, 1 core: states/s",
                     rate(r["twip_states_per_s"], r["twip_states_per_cpu_s"]),
                     rate(r["numpy_states_per_s"], r["numpy_states_per_cpu_s"]),
                     f"{r['ratio']:.1f}x", target, ok))
    rows.append((f"b. for scale: a fresh copy of the ({b['n']:,}, 9) states (numpy)",
                 f"{b['fresh_copy']['states_per_s'] / 1e6:.3g} M/s", "", "", "", ""))
    one, allc, ref = c["twip_1_thread"], c["twip_all_cores"], c["numpy"]
    rows.append((f"c. env steps/s, {c['num_envs']} robots, threads=1 vs numpy",
                 rate(one["env_steps_per_s"], one["env_steps_per_cpu_s"]),
                 rate(ref["env_steps_per_s"], ref["env_steps_per_cpu_s"]),
                 f"{c['ratio_per_core']:.1f}x", "≥ 2 M/s per core, ≥ 10x",
                 met(one["env_steps_per_s"] >= 2e6 and c["ratio_per_core"] >= 10)))
    rows.append((f"c. env steps/s, threads=0 ({c['cores']} cores): total (per CPU s)",
                 rate(allc["env_steps_per_s"], allc["env_steps_per_cpu_s"]), "",
                 f"{allc['env_steps_per_s_per_core'] / 1e6:.3g} M/s per core", "", ""))
    rows.append((f"c. VectorEnv.reset of {c['num_envs']} robots (once per 1000-tick episode)",
                 f"{c['twip_reset']['median'] * ms:.1f} ms", "", "", "", ""))
    rows.append((f"d. closed loop, {d['ticks']} ticks at {d['rate_hz']:g} Hz: built-in LQR run",
                 f"{d['builtin']['median'] * ms:.2f} ms", "", "", "", ""))
    for key, label in (("python_zero", "Python `lambda t, x, ref: (0.0, 0.0)`"),
                       ("python_lqr", "Python LQR, same gains"
                        + (" (identical run)" if d["python_lqr_identical"] else ""))):
        r = d[key]
        rows.append((f"d. {label}: run / overhead per tick",
                     f"{r['median'] * ms:.2f} ms", f"{d['builtin']['median'] * ms:.2f} ms",
                     f"{r['per_tick_overhead'] * us:.2f} µs/tick", "< 5 µs",
                     met(r["per_tick_overhead"] < 5e-6)))
    head = ("| measurement | twip | baseline | ratio / difference | target | met |\n"
            "|---|---|---|---|---|---|\n")
    return head + "\n".join("| " + " | ".join(row) + " |" for row in rows)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", metavar="FILE", help="also write every number to FILE")
    args = ap.parse_args()

    res = {"machine": machine()}
    t0 = time.perf_counter()
    for key, bench in (("call_overhead", bench_call_overhead), ("arrays", bench_arrays),
                       ("env", bench_env), ("controller", bench_controller)):
        print(f"running {key} ...", file=sys.stderr, flush=True)
        res[key] = bench()
    res["machine"]["load_average_after"] = os.getloadavg()
    res["seconds"] = time.perf_counter() - t0
    pythonpath = os.path.relpath(Path(res["machine"]["twip_module"]).parent)
    res["command"] = (f"PYTHONPATH={shlex.quote(pythonpath)} {sys.executable} "
                      + " ".join(shlex.quote(a) for a in sys.argv))

    m = res["machine"]
    print(f"machine: {m['cpu']}, {m['cores']} cores, twip lanes {m['lane_isa_inferred']} "
          f"(inferred), load average {m['load_average'][0]:.2f} before / "
          f"{m['load_average_after'][0]:.2f} after")
    print(f"python {m['python']}, numpy {m['numpy']}, twip {m['twip']} from {m['twip_module']}")
    print(f"reproduce: {res['command']}")
    print(f"(medians; whole run {res['seconds']:.0f} s)\n")
    print(markdown(res))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
