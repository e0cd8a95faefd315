"""Find the critical hunting speed of the Manchester coach and look at its bifurcation diagram.

    python examples/critical_speed.py            # about 2 minutes on 2 cores

1. the linear critical speed of both models (ODE: eigenvalues; Exudyn: decay rates), with
   linear Kalker creep and with the saturating Shen-Hedrick-Elkins law (its tangent about
   the centred state: see docs/hunting.md, section 1),
2. the nonlinear critical speed (limit-cycle principle: bisection, every trial starting
   from the limit cycle of the nearest speed that hunts), Exudyn model,
3. the ramp-down (start on a limit cycle, lower the speed until it dies), ODE model,
4. a bifurcation diagram (speed swept up and down with continuation, ODE model, 5 m/s steps)
   and phase planes just below and above the nonlinear critical speed,
written to examples_out/ (root_locus.png, bifurcation.png, phase_planes.png).
"""

from pathlib import Path

import numpy as np

import rail_exudyn as rx
from rail_exudyn.hunting import (bifurcation_diagram, nonlinear_critical_speed,
                                 phase_plane_runs, plot_bifurcation, plot_phase_planes,
                                 ramp_down_critical_speed)
from rail_exudyn.stability import linear_critical_speed, plot_root_locus

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "examples_out"


def main():
    OUT.mkdir(exist_ok=True)
    car = rx.load_vehicle(ROOT / "vehicles" / "manchester_coach.toml")
    ode = linear_critical_speed(car, 10.0, 150.0, model="ode")
    print(f"linear critical speed, ODE model:    {ode.speed:6.2f} m/s ({ode.frequency_hz:.2f} Hz)")
    exu = linear_critical_speed(car, 0.9 * ode.speed, 1.1 * ode.speed, model="exudyn",
                                step=0.1 * ode.speed)
    print(f"linear critical speed, Exudyn model: {exu.speed:6.2f} m/s ({exu.frequency_hz:.2f} Hz)")
    plot_root_locus(car, np.linspace(20.0, 110.0, 46), OUT / "root_locus.png")

    saturating = rx.load_vehicle(ROOT / "vehicles" / "manchester_coach.toml",
                                 overrides={"contact.creep_law": "shen_hedrick_elkins"})
    tangent = linear_critical_speed(saturating, 10.0, 150.0, model="ode")
    print(f"  with Shen-Hedrick-Elkins (its tangent), ODE model: {tangent.speed:6.2f} m/s")

    nonlinear = nonlinear_critical_speed(
        saturating, 40.0, 100.0, model="exudyn",
        progress=lambda v, verdict, a: print(f"  {v:7.3f} m/s: {verdict} ({1e3 * a:.2f} mm)"))
    print(f"nonlinear critical speed, Exudyn model: {nonlinear.speed:6.2f} m/s "
          f"(bracket {nonlinear.bracket[0]:.2f}-{nonlinear.bracket[1]:.2f}, "
          f"{nonlinear.wall_time_s:.0f} s)")

    ramp = ramp_down_critical_speed(saturating, 80.0, 50.0, step=2.0, fine_step=0.5,
                                    model="ode")
    print(f"ramp-down, ODE model: the limit cycle dies at {ramp.speed:6.2f} m/s "
          f"({ramp.message})")

    diagram = bifurcation_diagram(saturating, 50.0, 100.0, 5.0, model="ode", t_per_speed=8.0)
    plot_bifurcation(diagram, OUT / "bifurcation.png", title="Manchester coach",
                     every_wheelset=True)
    print(f"bifurcation diagram: the down sweep keeps hunting down to "
          f"{diagram.ramp_down_speed} m/s; written {OUT / 'bifurcation.png'}")

    speeds = [round(nonlinear.speed - 3.0), round(nonlinear.speed + 3.0)]
    runs = phase_plane_runs(saturating, speeds, model="ode", t_end=8.0,
                            initial={"wheelset1.y": 0.012})
    plot_phase_planes(runs, OUT / "phase_planes.png", bodies=("wheelset1", "bogie1"),
                      title="Manchester coach")
    print(f"phase planes at {speeds} m/s from a 12 mm offset: written "
          f"{OUT / 'phase_planes.png'}")


if __name__ == "__main__":
    main()
