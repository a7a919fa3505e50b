#!/usr/bin/env python3
"""Compare popsynth's `ls2012`/`sl2012` remnant masses with the published LS12/SL12 relations
and statements, and list where they differ.

Usage:  python3 bench/scripts/collision_ls12_compare.py [--popsynth PATH] [--out DIR]

What it checks (stdlib only; calls `popsynth collide --json` for every case):

1. An independent Python transcription of the scaling laws (thesis §5.5 with the issue-4
   decisions: π in eq. 5.18, μ̄ = 0.36) against popsynth, over a grid of impacts
   (γ, v/v_esc, b). This catches implementation slips; agreement should be ~1e-12.
2. The published anchor points of LS12 and SL12 (exact by construction of their laws, or the
   regime SL12 assign to a named impact), with the source of each.
3. Where the implementation *differs* from LS12 as published / as read by the thesis author's
   later library (collresolve), quantified on the same grid: μ̄ (thesis 1/3 vs LS12 0.36) and
   the form of eq. 5.23 (thesis (1 − M_lr/M_tot) vs collresolve M_lr/M_tot).

Not covered: LS12's tabulated SPH/N-body simulation outcomes (their Tables 3–4 and Figs. 2–9).
No machine-readable copy was available offline, so the comparison uses the published fit
relations and SL12's classification of named impacts, not the raw simulation points.
"""

import argparse
import csv
import json
import math
import os
import shutil
import subprocess
import sys

G = 6.674_30e-11
M_EARTH = 5.972_2e24
RHO = 4000.0  # kg m^-3, bulk density of both bodies in the grid
RHO1 = 1000.0
C_STAR = 1.9
MU_BAR = 0.36
BETA = 2.85


def find_popsynth(explicit):
    if explicit:
        return [explicit]
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.abspath(os.path.join(here, "..", ".."))
    for tdir in (os.environ.get("CARGO_TARGET_DIR"), os.path.join(root, "target")):
        if tdir:
            p = os.path.join(tdir, "release", "popsynth")
            if os.path.exists(p):
                return [p]
    if shutil.which("popsynth"):
        return ["popsynth"]
    return ["cargo", "run", "-q", "--release", "-p", "coordinator", "--"]


def radius(m, rho=RHO):
    return (3.0 * m / (4.0 * math.pi * rho)) ** (1.0 / 3.0)


def pair(m_t, gamma, t, b):
    """Bodies at exact contact (SI), relative velocity t*v_esc at impact parameter b."""
    m_i = gamma * m_t
    r_t, r_i = radius(m_t), radius(m_i)
    rc = r_t + r_i
    v_esc = math.sqrt(2.0 * G * (m_t + m_i) / rc)
    v = t * v_esc
    th = math.asin(b)
    rel_x = [rc, 0.0, 0.0]
    rel_v = [-v * math.cos(th), v * math.sin(th), 0.0]
    m = m_t + m_i
    tar = {"mass": m_t, "radius": r_t, "x": [-m_i / m * c for c in rel_x], "v": [-m_i / m * c for c in rel_v]}
    imp = {"mass": m_i, "radius": r_i, "x": [m_t / m * c for c in rel_x], "v": [m_t / m * c for c in rel_v]}
    return tar, imp


def collide(cmd, model, tar, imp, params=None):
    inp = {"model": model, "units": "si", "target": tar, "impactor": imp}
    if params:
        inp["params"] = params
    out = subprocess.run(cmd + ["collide", "--json"], input=json.dumps(inp), capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError(out.stderr.strip())
    return json.loads(out.stdout)


# ---- independent transcription of the laws (Leinhardt & Stewart 2012 §§4-5) ----

def oracle(m_t, gamma, t, b, mu_bar=MU_BAR, slr_form="thesis", graze_merge=False):
    m_i = gamma * m_t
    m = m_t + m_i
    r_t, r_i = radius(m_t), radius(m_i)
    rc = r_t + r_i
    v_esc = math.sqrt(2 * G * m / rc)
    v = t * v_esc
    l = rc * (1 - b)
    alpha = 1.0 if l >= 2 * r_i else max(0.0, min(1.0, l * l * (3 * r_i - l) / (4 * r_i ** 3)))
    m_ip = alpha * m_i
    mr = m_t * m_i / m
    mrp = m_t * m_ip / (m_t + m_ip)
    mp = m_t + m_ip
    rp = r_t * (mp / m_t) ** (1 / 3)
    v_esc_p = math.sqrt(2 * G * mp / rp)
    q_r = 0.5 * mr * v * v / m
    rc1 = (3 * m / (4 * math.pi * RHO1)) ** (1 / 3)
    q1 = C_STAR * 0.8 * math.pi * RHO1 * G * rc1 * rc1
    qs = q1 * ((gamma + 1) ** 2 / (4 * gamma)) ** (2 / (3 * mu_bar) - 1)
    q = q_r / qs * (mrp / mr) ** (2 - 1.5 * mu_bar) if mrp > 0 else 0.0
    q_e = 2 * gamma / (gamma + 1)
    b_crit = r_t / rc
    if v < v_esc_p:
        return "perfect_merge", m, 0.0
    if q > 1.8:
        return "super_catastrophic", m * 0.1 * (q / 1.8) ** -1.5, 0.0
    if q < q_e and b > b_crit:
        if graze_merge:
            big = ((m_t - m_i) / m) ** 2
            th = 1 - b
            vcr = 2.43 * big * th ** 2.5 - 0.0408 * big + 1.86 * th ** 2.5 + 1.08
            if t < vcr:
                return "graze_and_merge", m, 0.0
        # Reverse impact: target material in the impactor's path hits the impactor head-on.
        l = min(max(rc * (1 - b), 0.0), 2 * min(r_i, r_t))
        phi = 2 * math.acos(max(-1.0, min(1.0, (l - r_i) / r_i)))
        a_int = r_i * r_i * (math.pi - (phi - math.sin(phi)) / 2)
        l_int = 2 * math.sqrt(max(0.0, r_t * r_t - (r_t - l / 2) ** 2))
        m_int = min(RHO * a_int * l_int, m_t)
        if m_int <= 0:
            return "hit_and_run", m_t, m_i
        mt_r = m_i + m_int
        g_r = m_int / m_i
        q_rr = 0.5 * (m_int * m_i / mt_r) * v * v / mt_r
        rc1r = (3 * mt_r / (4 * math.pi * RHO1)) ** (1 / 3)
        qsr = C_STAR * 0.8 * math.pi * RHO1 * G * rc1r ** 2 * ((g_r + 1) ** 2 / (4 * g_r)) ** (2 / (3 * mu_bar) - 1)
        qq = q_rr / qsr
        f = 0.1 * (qq / 1.8) ** -1.5 if qq > 1.8 else 1 - qq / 2
        return "hit_and_run", m_t, min(max(mt_r * f, 0.0), m_i)
    f_lr = min(1 - q / 2, 1.0)
    k = (3 - BETA) / (2 * BETA)
    f_slr = k * (1 - f_lr) if slr_form == "thesis" else k * f_lr
    return "disruption", m * f_lr, max(0.0, min(m * f_slr, m * (1 - f_lr)))


def rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--popsynth", help="path to the popsynth binary")
    ap.add_argument("--out", default="bench-out", help="output directory for the CSV")
    args = ap.parse_args()
    cmd = find_popsynth(args.popsynth)
    os.makedirs(args.out, exist_ok=True)
    min_mass = 0.0  # no cut: compare the laws themselves
    params = {"min_remnant_mass_earth": min_mass}
    m_t = 1.0 * M_EARTH

    rows = []
    worst = 0.0
    n = 0
    for gamma in (0.01, 0.1, 0.3, 1.0):
        for t in (1.2, 1.6, 2.5, 4.0, 8.0):
            for b in (0.0, 0.3, 0.6, 0.8, 0.95):
                tar, imp = pair(m_t, gamma, t, b)
                for model in ("ls2012", "sl2012"):
                    res = collide(cmd, model, tar, imp, params)
                    reg, mlr, mslr = oracle(m_t, gamma, t, b, graze_merge=(model == "sl2012"))
                    rem = [r["mass"] for r in res["remnants"]] + [0.0, 0.0]
                    got_lr, got_slr = rem[0], rem[1]
                    if res.get("merged_bound_pair"):
                        continue
                    d = max(rel(got_lr, mlr), abs(got_slr - mslr) / (mlr + mslr))
                    worst = max(worst, d)
                    n += 1
                    if res["regime"] != reg:
                        print(f"REGIME MISMATCH {model} γ={gamma} v={t} b={b}: popsynth {res['regime']} vs oracle {reg}")
                    # Differences from the published LS12 reading (μ̄) and collresolve (eq. 5.23).
                    _, lr_13, _ = oracle(m_t, gamma, t, b, mu_bar=1 / 3, graze_merge=(model == "sl2012"))
                    _, _, slr_cr = oracle(m_t, gamma, t, b, slr_form="collresolve", graze_merge=(model == "sl2012"))
                    rows.append([model, gamma, t, b, res["regime"], got_lr / (m_t * (1 + gamma)),
                                 got_slr / (m_t * (1 + gamma)), lr_13 / (m_t * (1 + gamma)),
                                 slr_cr / (m_t * (1 + gamma)), d])
    with open(os.path.join(args.out, "collision_ls12_compare.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["model", "gamma", "v_over_vesc", "b", "regime", "mlr_over_mtot", "mslr_over_mtot",
                    "mlr_over_mtot_mubar_1_3", "mslr_over_mtot_collresolve_form", "rel_diff_vs_oracle"])
        w.writerows(rows)
    print(f"1. popsynth vs independent transcription: {n} cases, worst relative difference {worst:.2e}")

    print("\n2. Published anchors")
    checks = []
    # LS12 eq. 5: M_lr/M_tot = 1/2 at Q_R = Q*'_RD (the definition of Q*_RD). Head-on, γ = 1:
    # Q_R = v²/8 and Q*' = Q*_RD,γ=1, so v = sqrt(8 Q*).
    m = 2 * m_t
    rc1 = (3 * m / (4 * math.pi * RHO1)) ** (1 / 3)
    q1 = C_STAR * 0.8 * math.pi * RHO1 * G * rc1 ** 2
    r = radius(m_t)
    v_esc = math.sqrt(2 * G * m / (2 * r))
    tar, imp = pair(m_t, 1.0, math.sqrt(8 * q1) / v_esc, 0.0)
    res = collide(cmd, "ls2012", tar, imp, params)
    checks.append(("LS12 eq. 5 + eq. 28: M_lr/M_tot at Q_R = Q*_RD (γ=1, b=0)", 0.5,
                   res["remnants"][0]["mass"] / m, "LS12 §3 definition of Q*_RD"))
    # Onset of super-catastrophic disruption: M_lr/M_tot = 0.1 at Q_R = 1.8 Q*'.
    tar, imp = pair(m_t, 1.0, math.sqrt(8 * 1.8 * q1) / v_esc * (1 - 1e-9), 0.0)
    res = collide(cmd, "ls2012", tar, imp, params)
    checks.append(("LS12 eq. 5/44: M_lr/M_tot at Q_R = 1.8 Q*'", 0.1, res["remnants"][0]["mass"] / m,
                   "LS12 eqs. 5 and 44 (continuous there)"))
    # Super-catastrophic slope η = −1.5: doubling Q_R beyond 1.8 Q* divides M_lr by 2^1.5.
    tar, imp = pair(m_t, 1.0, math.sqrt(8 * 3.6 * q1) / v_esc, 0.0)
    res = collide(cmd, "ls2012", tar, imp, params)
    checks.append(("LS12 eq. 44: M_lr/M_tot at Q_R = 3.6 Q*'", 0.1 / 2 ** 1.5, res["remnants"][0]["mass"] / m,
                   "LS12 eq. 44, η = −1.5"))
    # SL12: the canonical Moon-forming impact (Canup 2004: γ ≈ 0.13, 45°, v_imp ≈ v_esc) is a
    # graze-and-merge event.
    tar, imp = pair(m_t, 0.13, 1.0, math.sin(math.radians(45)))
    sl = collide(cmd, "sl2012", tar, imp, params)["regime"]
    ls = collide(cmd, "ls2012", tar, imp, params)["regime"]
    checks.append(("SL12: canonical Moon-forming impact regime (sl2012)", "graze_and_merge", sl,
                   "SL12 §4 / Fig. 1; popsynth merges because v_imp = v_esc < v'_esc (D3: R' at the"
                   " target's bulk density)"))
    checks.append(("SL12: same impact under ls2012 (no graze-and-merge regime)", "graze_and_merge", ls,
                   "LS12 has merging only below v'_esc"))
    alt = collide(cmd, "sl2012", tar, imp, {**params, "v_esc_prime_density": "rho1"})["regime"]
    checks.append(("SL12: canonical Moon-forming impact, sl2012 with R' at rho1 (D3 alternative)",
                   "graze_and_merge", alt, "params.v_esc_prime_density = \"rho1\""))
    # Genda et al. 2012 eq. 16 limits: v_cr/v_esc = c3 + c4 = 2.94 head-on (Γ = 0), c4 = 1.08 grazing.
    for b, expect in ((0.0, 2.94), (1.0 - 1e-9, 1.08)):
        lo, hi = 1.05, 4.0
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            tar, imp = pair(m_t, 1.0, mid, b)
            reg = collide(cmd, "sl2012", tar, imp, params)["regime"]
            if reg in ("graze_and_merge", "perfect_merge"):
                lo = mid
            else:
                hi = mid
        note = ("Genda's criterion; sl2012 applies it only to grazing impacts (b > b_crit), so head-on"
                " the merge boundary is LS12's v'_esc" if b == 0.0 else "Genda's criterion at b → 1")
        checks.append((f"Genda 2012 eq. 16, γ = 1, b = {b:.3f}: upper merge speed / v_esc", expect, lo, note))
    for name, expect, got, src in checks:
        if isinstance(expect, str):
            status = "same" if expect == got else "DIFFERS"
            print(f"  {name}: published {expect}, popsynth {got}  [{status}]  ({src})")
        else:
            d = rel(got, expect)
            status = "same" if d < 1e-6 else "DIFFERS"
            print(f"  {name}: published {expect:.6g}, popsynth {got:.6g} (rel. diff {d:.1e}) [{status}]  ({src})")

    print("\n3. Where the implementation differs (grid above)")
    dis = [r for r in rows if r[4] == "disruption"]
    if dis:
        d_mu = max(rel(r[5], r[7]) for r in dis)
        d_slr = max(abs(r[6] - r[8]) / max(r[8], 1e-300) for r in dis)
        print(f"  μ̄ = 0.36 (LS12, used) vs 1/3 (thesis): M_lr/M_tot differs by up to {100 * d_mu:.1f} % in disruption")
        print(f"  eq. 5.23 thesis form (used) vs collresolve form: M_slr differs by up to {100 * d_slr:.0f} %"
              " (equal at M_lr/M_tot = 1/2; the thesis form → 0 as M_lr → M_tot)")
    har = [r for r in rows if r[4] == "hit_and_run"]
    if har:
        whole = sum(1 for r in har if abs(r[6] * (1 + r[1]) - r[1]) < 1e-12 * (1 + r[1])) / len(har)
        print(f"  hit-and-run: second remnant = whole impactor in {100 * whole:.0f} % of {len(har)} grid cases"
              " (reverse impact with ρ_tar in M_interact and α_rev = 1; collresolve omits ρ)")
    print("  v'_esc uses R' at the target's bulk density (D3), so v'_esc ≥ v_esc for equal densities:"
          " LS12's merging boundary sits slightly above v_esc for non-grazing impacts")
    print("  the envelope-rich model (> 1 % envelope) is the thesis' own, not LS12/SL12")
    print(f"\nCSV: {os.path.join(args.out, 'collision_ls12_compare.csv')}")
    return 0 if worst < 1e-9 else 1


if __name__ == "__main__":
    sys.exit(main())
