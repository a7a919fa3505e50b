#!/usr/bin/env python3
"""REBOUND on popsynth's N-body benchmark cases, as an external oracle (GPL: run here as a
separate process, never linked). Same initial conditions (read from the popsynth scene),
same units (AU, M_sun, Gaussian year, G = 4 pi^2), same error measures:

* no disc forces: maximum sampled |dE/E0| over the run (1000 samples at step ends);
* disc forces (REBOUNDx modify_orbits_forces, heliocentric): |E_end - E_ref| / |E_ref|
  against REBOUND's own IAS15 run at epsilon = 1e-11.

Writes CSV: case,code,integrator,parameter,wall_seconds,error,steps.
Needs: python3 -m pip install rebound reboundx
"""
import argparse
import math
import time
import tomllib

import rebound

G = 4.0 * math.pi ** 2


def build(scene, integrator, param):
    sim = rebound.Simulation()
    sim.G = G
    star = scene["star"]
    sim.add(m=star["mass"], r=star.get("radius", 0.005))
    disc = False  # any disc force: REBOUNDx is needed
    for b in scene["body"]:
        if "x" in b:
            sim.add(m=b["mass"], r=b["radius"], x=b["x"][0], y=b["x"][1], z=b["x"][2],
                    vx=b["v"][0], vy=b["v"][1], vz=b["v"][2])
        else:
            d = math.pi / 180.0
            sim.add(m=b["mass"], r=b["radius"], a=b["a"], e=b.get("e", 0.0),
                    inc=b.get("inc", 0.0) * d, Omega=b.get("Omega", 0.0) * d,
                    omega=b.get("omega", 0.0) * d, M=b.get("M", 0.0) * d,
                    primary=sim.particles[0])
        disc = disc or any(k in b for k in ("tau_a", "tau_e", "tau_i"))
    sim.move_to_com()
    sim.integrator = "whfast" if integrator == "whfast-dh" else integrator
    if integrator == "ias15":
        sim.integrator.epsilon = param
    elif integrator == "whfast":
        sim.dt = param
    elif integrator == "whfast-dh":
        sim.integrator.coordinates = "democraticheliocentric"
        sim.dt = param
    elif integrator == "trace":
        sim.dt = param
    if any(b["radius"] > 0 for b in scene["body"]):
        sim.collision = "direct"
        sim.collision_resolve = "merge"
        sim.track_energy_offset = 1
    if disc:
        import reboundx
        rebx = reboundx.Extras(sim)
        mof = rebx.load_force("modify_orbits_forces")
        rebx.add_force(mof)
        mof.params["coordinates"] = reboundx.coordinates["PARTICLE"]
        sim.particles[0].params["primary"] = 1
        for p, b in zip(sim.particles[1:], scene["body"]):
            # REBOUNDx grows a, e, i as exp(t/tau): damping is a negative tau.
            if "tau_a" in b:
                p.params["tau_a"] = -b["tau_a"]
            if "tau_e" in b:
                p.params["tau_e"] = -b["tau_e"]
            if "tau_i" in b:
                p.params["tau_inc"] = -b["tau_i"]
        return sim, rebx
    return sim, None


def run(scene, integrator, param, t_end, samples=1000):
    # `extras` keeps REBOUNDx alive for the run.
    sim, extras = build(scene, integrator, param)
    e0 = sim.energy()
    worst = 0.0
    start = time.perf_counter()
    for k in range(1, samples + 1):
        sim.integrate(t_end * k / samples, exact_finish_time=0)
        worst = max(worst, abs((sim.energy() - e0) / e0))
    wall = time.perf_counter() - start
    return wall, worst, sim.energy(), sim.steps_done, extras is not None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", required=True)
    ap.add_argument("--case", required=True)
    ap.add_argument("--t-end", type=float, required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--p-inner", type=float, required=True,
                    help="yr; the fixed steps are fractions of it, as in popsynth's sweep")
    ap.add_argument("--repeat", type=int, default=3, help="best wall time of this many runs")
    ap.add_argument("--own-reference", action="store_true",
                    help="disc-force case: error against REBOUND's own IAS15 run at 1e-11")
    args = ap.parse_args()
    with open(args.scene, "rb") as f:
        scene = tomllib.load(f)
    p_inner = args.p_inner
    e_ref = None
    if args.own_reference:
        _, _, e_ref, _, _ = run(scene, "ias15", 1e-11, args.t_end, samples=1)
    configs = [("ias15", e) for e in (1e-5, 1e-7, 1e-9)]
    configs += [("whfast", f * p_inner) for f in (0.1, 0.05, 0.025, 0.0123)]
    configs += [("whfast-dh", f * p_inner) for f in (0.1, 0.05, 0.025, 0.0123)]
    configs += [("trace", f * p_inner) for f in (0.05, 0.0123, 0.003, 0.001)]
    rows = []
    for name, param in configs:
        results = [run(scene, name, param, args.t_end) for _ in range(args.repeat)]
        wall = min(r[0] for r in results)
        _, worst, e_end, steps, _ = results[0]
        err = worst if e_ref is None else abs((e_end - e_ref) / e_ref)
        label = f"epsilon={param:e}" if name == "ias15" else f"dt={param:e}"
        print(f"{args.case:>22} rebound {name:>9} {label:>18}  wall {wall:9.4f} s  error {err:9.3e}  steps {steps}", flush=True)
        rows.append(f"{args.case},rebound,{name},{label},{wall:e},{err:e},{steps}")
    with open(args.out, "w") as f:
        f.write("case,code,integrator,parameter,wall_seconds,error,steps\n")
        f.write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
