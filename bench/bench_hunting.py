"""Wall time of the critical-speed searches, per model, against the issue's limits.

For the Manchester coach with Shen-Hedrick-Elkins creep (a subcritical vehicle) it times,
in this process and its two workers:

* the linear critical speed (ODE eigenvalues; Exudyn ERA identification of 6 s runs);
* the nonlinear critical speed by bisection from the nearest limit cycle (0.5 m/s bracket,
  10 s per speed, two speeds per round in two processes; limit 3 minutes for the full car);
* the ramp-down from 80 m/s (2 m/s steps, then 0.5 m/s; sequential);

and prints runs, simulated seconds, wall seconds and the real-time factor (simulated /
wall, summed over the runs), plus the Exudyn / ODE wall-time ratio. The full bifurcation
diagram (20 -> 100 m/s, 2 m/s steps, up and down) takes about 4.5 minutes and is left to
the command in docs/hunting.md §7.

    python bench/bench_hunting.py [--models ode,exudyn]
"""

import argparse
import time
from pathlib import Path

import rail_exudyn as rx
from rail_exudyn.hunting import nonlinear_critical_speed, ramp_down_critical_speed
from rail_exudyn.stability import linear_critical_speed

ROOT = Path(__file__).resolve().parent.parent
T_PER_SPEED = 10.0


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return out, time.perf_counter() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", default="ode,exudyn")
    args = ap.parse_args()
    car = rx.load_vehicle(ROOT / "vehicles" / "manchester_coach.toml",
                          overrides={"contact.creep_law": "shen_hedrick_elkins"})
    walls = {}
    print(f"{'model':7s} {'search':22s} {'speed':>8s} {'runs':>5s} {'sim s':>7s} "
          f"{'wall s':>7s} {'RTF':>6s}")
    for model in args.models.split(","):
        lin, w_lin = _timed(lambda: linear_critical_speed(
            car, 60.0, 90.0, model=model, step=None if model == "ode" else 5.0))
        print(f"{model:7s} {'linear':22s} {lin.speed:8.2f} {'':>5s} {'':>7s} {w_lin:7.1f}")
        bis, w_bis = _timed(lambda: nonlinear_critical_speed(car, 40.0, 100.0, model=model,
                                                             t_end=T_PER_SPEED))
        n = len(bis.speeds)
        print(f"{model:7s} {'bisection (2 procs)':22s} {bis.speed:8.2f} {n:5d} "
              f"{n * T_PER_SPEED:7.0f} {w_bis:7.1f} {n * T_PER_SPEED / w_bis:6.2f}")
        ramp, w_ramp = _timed(lambda: ramp_down_critical_speed(
            car, 80.0, 50.0, step=2.0, fine_step=0.5, model=model, t_per_speed=T_PER_SPEED))
        n = len(ramp.sweep.speeds)
        print(f"{model:7s} {'ramp-down (1 proc)':22s} {ramp.speed:8.2f} {n:5d} "
              f"{n * T_PER_SPEED:7.0f} {w_ramp:7.1f} {n * T_PER_SPEED / w_ramp:6.2f}")
        walls[model] = (w_lin, w_bis, w_ramp)
    if {"ode", "exudyn"} <= set(walls):
        ratios = [e / o for e, o in zip(walls["exudyn"], walls["ode"])]
        print("Exudyn / ODE wall time: linear {:.1f}x, bisection {:.1f}x, ramp {:.1f}x"
              .format(*ratios))
    print("limit (issue 4): one nonlinear critical speed of the full car in 180 s")


if __name__ == "__main__":
    main()
