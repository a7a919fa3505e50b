#!/usr/bin/env python3
"""Compare popsynth's 1-D hydrostatic profile of a differentiated Earth with WoMa's.

Usage:
    popsynth bench sph --profile --out bench-out      # writes sph_profile_fe_granite_*.csv
    python3 -m pip install woma                         # GPL: used here as an oracle only
    python3 bench/scripts/woma_profile_compare.py \
        [--csv bench-out/sph_profile_fe_granite_cold_curve.csv]   # or ..._constant_u.csv

The body: M = 1 M_E (popsynth's M_EARTH_KG), core mass fraction 0.3, Tillotson iron core and
Tillotson granite mantle (WoMa "Til_iron", "Til_granite": the same parameter sets as popsynth's
ids 100 and 101), surface pressure ~0.

Thermal state, as far as WoMa allows: WoMa's Tillotson has u(rho, T) = u_cold(rho) + C_V T
(C_V = 449 / 790 J/kg/K) with a T(rho) relation per layer; we use isothermal ("power=0") at
1500 K. popsynth has two thermal models (`ThermalModel`): `cold_curve`, u = u_cold(rho) + c_p T
(c_p = 1000 J/kg/K, thesis eq. 6.75) -- WoMa's model up to the heat capacity, the like-for-like
comparison -- and `constant_u`, u = c_p T in each layer (the thesis' setup), which has no
compression energy and gives a much smaller, denser planet. The script also evaluates WoMa's
Tillotson P(u, rho) on our own (rho, u) shells, an EOS check independent of the thermal model.

WoMa is GPL: this script only calls it and compares numbers; nothing from it is linked into or
copied into popsynth. Output: a table on stdout and `woma_profile_compare.csv` next to the input
(r, rho and P of both on a common radius grid).
"""

import argparse
import csv
import json
import os
import sys

import numpy as np


def read_ours(path):
    cols = {k: [] for k in ("r_m", "m_kg", "rho_kg_m3", "p_pa", "u_j_kg", "mat_id")}
    with open(path) as f:
        for row in csv.DictReader(f):
            for k in cols:
                cols[k].append(float(row[k]))
    return {k: np.array(v) for k, v in cols.items()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--csv", default="bench-out/sph_profile_fe_granite_cold_curve.csv")
    ap.add_argument("--p-surface", type=float, default=1e5,
                    help="WoMa surface pressure (Pa); popsynth integrates to p = 0")
    ap.add_argument("--num-prof", type=int, default=10000)
    ap.add_argument("--r-min", type=float, default=0.97, help="WoMa radius bracket / our R")
    ap.add_argument("--r-max", type=float, default=1.03, help="WoMa radius bracket / our R")
    args = ap.parse_args()

    try:
        import woma
    except ImportError:
        sys.exit("woma not installed: python3 -m pip install woma")

    ours = read_ours(args.csv)
    with open(os.path.splitext(args.csv)[0] + ".json") as f:
        side = json.load(f)
    spec = side["spec"]
    if spec["t_core"] != spec["t_mantle"]:
        sys.exit("WoMa's isothermal layers share one temperature: export t_core == t_mantle")
    args.t = spec["t_mantle"]
    args.core_fraction = spec["core_fraction"]
    R_ours = side["radius_m"]
    R1_ours = side["r_core_m"]
    core = ours["mat_id"] == 100  # the profile runs from r = 0 to the surface (p = 0)
    M = spec["mass"]
    planet = woma.Planet(
        A1_mat_layer=["Til_iron", "Til_granite"],
        A1_T_rho_type=["power=0", "power=0"],
        P_s=args.p_surface,
        T_s=args.t,
        A1_M_layer=[args.core_fraction * M, (1.0 - args.core_fraction) * M],
        num_prof=args.num_prof,
    )
    planet.gen_prof_L2_find_R_R1_given_M1_M2(
        R_min=args.r_min * R_ours, R_max=args.r_max * R_ours, verbosity=0
    )
    r_w = planet.A1_r[::-1] if planet.A1_r[0] > planet.A1_r[-1] else planet.A1_r
    flip = planet.A1_r[0] > planet.A1_r[-1]
    rho_w = planet.A1_rho[::-1] if flip else planet.A1_rho
    P_w = planet.A1_P[::-1] if flip else planet.A1_P
    u_w = planet.A1_u[::-1] if flip else planet.A1_u
    R_w = planet.R
    R1_w = planet.A1_R_layer[0]

    # Common grid in r/R of each body's own layer structure would hide the radius difference;
    # compare at the same physical radius, away from the layer boundary and the surface where
    # a small radius shift makes relative differences of steep quantities meaningless.
    r = np.linspace(0.0, min(R_ours, R_w), 2001)[1:-1]
    rho_o = np.interp(r, ours["r_m"], ours["rho_kg_m3"])
    p_o = np.interp(r, ours["r_m"], ours["p_pa"])
    rho_wi = np.interp(r, r_w, rho_w)
    p_wi = np.interp(r, r_w, P_w)
    u_o = np.interp(r, ours["r_m"], ours["u_j_kg"])
    u_wi = np.interp(r, r_w, u_w)
    dr_cmb = 0.02 * max(R1_ours, R1_w)
    away = (np.abs(r - R1_ours) > dr_cmb) & (np.abs(r - R1_w) > dr_cmb) & (r < 0.95 * R_ours)
    d_rho = np.abs(rho_o / rho_wi - 1.0)
    d_p = np.abs(p_o / p_wi - 1.0)
    p_c = max(ours["p_pa"][0], P_w[0])
    out = os.path.join(os.path.dirname(os.path.abspath(args.csv)), "woma_profile_compare.csv")
    with open(out, "w") as f:
        f.write("r_m,rho_popsynth,rho_woma,p_popsynth,p_woma,u_popsynth,u_woma\n")
        for k in range(len(r)):
            f.write(f"{r[k]:.6e},{rho_o[k]:.6e},{rho_wi[k]:.6e},{p_o[k]:.6e},{p_wi[k]:.6e},"
                    f"{u_o[k]:.6e},{u_wi[k]:.6e}\n")

    print(f"woma {getattr(woma, '__version__', '?')}, Earth mass {M:.6e} kg, core fraction "
          f"{args.core_fraction}, T = {args.t} K")
    print(f"radius      popsynth {R_ours/1e3:9.2f} km   woma {R_w/1e3:9.2f} km   "
          f"rel diff {R_ours/R_w-1:+.3e}")
    print(f"core radius popsynth {R1_ours/1e3:9.2f} km   woma {R1_w/1e3:9.2f} km   "
          f"rel diff {R1_ours/R1_w-1:+.3e}")
    print(f"centre      rho {ours['rho_kg_m3'][0]:.1f} vs {rho_w[0]:.1f} "
          f"({ours['rho_kg_m3'][0]/rho_w[0]-1:+.3e}); "
          f"P {ours['p_pa'][0]/1e9:.2f} vs {P_w[0]/1e9:.2f} GPa ({ours['p_pa'][0]/P_w[0]-1:+.3e})")
    print(f"max |rho/rho_woma - 1| (r < 0.95 R, 2 % off the CMB): {d_rho[away].max():.3e}; "
          f"all r: {d_rho.max():.3e}")
    print(f"max |P/P_woma - 1|     (r < 0.95 R, 2 % off the CMB): {d_p[away].max():.3e}; "
          f"max |dP|/P_c all r: {np.abs(p_o - p_wi).max()/p_c:.3e}")
    print(f"u: popsynth core {ours['u_j_kg'][core][0]:.3e}, mantle {ours['u_j_kg'][~core][0]:.3e}"
          f" J/kg; woma centre {u_w[0]:.3e}, surface {u_w[-1]:.3e} J/kg")
    # EOS oracle on our own states: WoMa's Tillotson P(u, rho) at every shell of our profile
    # (same parameter sets, independent implementation). Isolates the EOS from the thermal model.
    from woma.eos import eos as woma_eos
    from woma.misc import glob_vars as gv
    wid = {100: gv.id_Til_iron, 101: gv.id_Til_granite}
    inner = ours["p_pa"] > 1e-3 * ours["p_pa"][0]
    p_eos = np.array([
        woma_eos.P_u_rho(u, rho, wid[int(m)])
        for u, rho, m in zip(ours["u_j_kg"][inner], ours["rho_kg_m3"][inner], ours["mat_id"][inner])
    ])
    d_eos = np.abs(p_eos / ours["p_pa"][inner] - 1.0)
    print(f"EOS check: max |P_woma(u, rho)/P_popsynth - 1| over our shells with P > 1e-3 P_c: "
          f"{d_eos.max():.3e}")
    print(f"table: {out}")


if __name__ == "__main__":
    main()
