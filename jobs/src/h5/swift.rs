//! SWIFT planetary snapshot layout (SI internal units) plus restart data.
//!
//! Layout: `Header` attributes (BoxSize, NumPart_ThisFile, NumPart_Total,
//! NumPart_Total_HighWord, MassTable, Time, Redshift, Scale-factor,
//! Dimension, NumFilesPerSnapshot, Flag_Entropy_ICs), `Units`, `PartType0/`
//! Coordinates, Velocities, Masses, SmoothingLengths, Densities,
//! InternalEnergies, Pressures, MaterialIDs, ParticleIDs (each with SWIFT
//! unit attributes), and `Restart/` holding everything the integrator needs
//! to continue bit-identically: the config as JSON and the current and
//! previous derivatives as datasets. Coordinates are shifted by BoxSize/2 as
//! SWIFT does for isolated runs; the shift is stored and undone on reading.

use super::*;
use model::sph::hydro::Derivs;
use model::sph::integrate::{Previous, SimConfig, SimState};
use model::sph::Particles;

const NTYPES: usize = 7;

/// [`write_snapshot`] with the box sized to hold every particle: 2.2 × the largest
/// coordinate magnitude (m), so the particles sit inside SWIFT's [0, BoxSize) after the shift.
pub fn write_state(
    path: &Path,
    cfg: &SimConfig,
    s: &SimState,
    analysis_json: Option<&str>,
) -> Result<()> {
    let r = s
        .particles
        .pos
        .iter()
        .map(|x| x.iter().fold(0.0f64, |m, v| m.max(v.abs())))
        .fold(0.0, f64::max);
    write_snapshot(path, cfg, s, 2.2 * r, analysis_json)
}

/// Write one snapshot file with restart data. `box_size` (m) sets BoxSize and
/// the coordinate shift; `analysis_json` is stored as an attribute if given.
pub fn write_snapshot(
    path: &Path,
    cfg: &SimConfig,
    s: &SimState,
    box_size: f64,
    analysis_json: Option<&str>,
) -> Result<()> {
    let u = UnitSystem::SI;
    let f = create(path)?;
    let p = &s.particles;
    let n = p.len();
    let h = group(&f, "Header")?;
    attr_slice(&h, "BoxSize", &[box_size; 3])?;
    let mut np = [0u64; NTYPES];
    np[0] = n as u64;
    attr_slice(&h, "NumPart_ThisFile", &np)?;
    attr_slice(&h, "NumPart_Total", &np)?;
    attr_slice(&h, "NumPart_Total_HighWord", &[0u64; NTYPES])?;
    attr_slice(&h, "MassTable", &[0.0f64; NTYPES])?;
    attr_f64(&h, "Time", s.t)?;
    attr_f64(&h, "Redshift", 0.0)?;
    attr_f64(&h, "Scale-factor", 1.0)?;
    attr_slice(&h, "Dimension", &[3i32])?;
    attr_slice(&h, "NumFilesPerSnapshot", &[1i32])?;
    attr_slice(&h, "Flag_Entropy_ICs", &[0i32])?;
    attr_str(&h, "Code", "popsynth SPH")?;
    if let Some(a) = analysis_json {
        attr_str(&h, "Analysis", a)?;
    }
    write_unit_group(&f, &u)?;

    let g = group(&f, "PartType0")?;
    let shift = 0.5 * box_size;
    let coords: Vec<[f64; 3]> = p
        .pos
        .iter()
        .map(|x| [x[0] + shift, x[1] + shift, x[2] + shift])
        .collect();
    write_vec3(
        &g,
        "Coordinates",
        &coords,
        Dim::LENGTH,
        &u,
        "Co-moving position of the particles",
    )?;
    write_vec3(
        &g,
        "Velocities",
        &p.vel,
        Dim::VELOCITY,
        &u,
        "Peculiar velocities of the particles",
    )?;
    write_f64(
        &g,
        "Masses",
        &p.mass,
        &[n],
        Dim::MASS,
        &u,
        "Masses of the particles",
    )?;
    write_f64(
        &g,
        "SmoothingLengths",
        &p.h,
        &[n],
        Dim::LENGTH,
        &u,
        "Smoothing lengths h (kernel support 2h)",
    )?;
    write_f64(
        &g,
        "Densities",
        &p.rho,
        &[n],
        Dim::DENSITY,
        &u,
        "Densities of the particles",
    )?;
    write_f64(
        &g,
        "InternalEnergies",
        &p.u,
        &[n],
        Dim::SPECIFIC_ENERGY,
        &u,
        "Specific internal energies",
    )?;
    write_f64(
        &g,
        "Pressures",
        &s.derivs.p,
        &[n],
        Dim::PRESSURE,
        &u,
        "Pressures of the particles",
    )?;
    write_int(
        &g,
        "MaterialIDs",
        &p.mat,
        &u,
        "SWIFT planetary material ids",
    )?;
    write_int(&g, "ParticleIDs", &p.id, &u, "Unique particle ids")?;
    write_f64(
        &g,
        "Potentials",
        &s.derivs.pot,
        &[n],
        Dim::SPECIFIC_ENERGY,
        &u,
        "Gravitational potentials",
    )?;

    let r = group(&f, "Restart")?;
    let cfg_json = serde_json::to_string(cfg).map_err(|e| H5Error::Format(e.to_string()))?;
    attr_str(&r, "Config", &cfg_json)?;
    attr_f64(&r, "CoordinateShift", shift)?;
    attr_slice(&r, "StepEvaluations", &[s.step, s.evaluations])?;
    let d = &s.derivs;
    attr_f64(&r, "Dt", d.dt)?;
    attr_slice(&r, "DtParts", &d.dt_parts)?;
    write_vec3(
        &r,
        "Positions",
        &p.pos,
        Dim::LENGTH,
        &u,
        "Unshifted positions (exact restart)",
    )?;
    write_vec3(
        &r,
        "Accelerations",
        &d.acc,
        Dim::ACCELERATION,
        &u,
        "dv/dt at Time",
    )?;
    let dudt = Dim {
        l: 2.0,
        m: 0.0,
        t: -3.0,
        temp: 0.0,
    };
    write_f64(
        &r,
        "InternalEnergyRates",
        &d.du,
        &[n],
        dudt,
        &u,
        "du/dt at Time",
    )?;
    let drdt = Dim {
        l: -3.0,
        m: 1.0,
        t: -1.0,
        temp: 0.0,
    };
    write_f64(
        &r,
        "DensityRates",
        &d.drho,
        &[n],
        drdt,
        &u,
        "drho/dt at Time",
    )?;
    write_f64(
        &r,
        "DerivDensities",
        &d.rho,
        &[n],
        Dim::DENSITY,
        &u,
        "density at the last evaluation",
    )?;
    write_f64(
        &r,
        "SoundSpeeds",
        &d.c,
        &[n],
        Dim::VELOCITY,
        &u,
        "sound speeds",
    )?;
    let inv_t = Dim {
        l: 0.0,
        m: 0.0,
        t: -1.0,
        temp: 0.0,
    };
    write_f64(&r, "VelocityDivergences", &d.divv, &[n], inv_t, &u, "div v")?;
    write_int(&r, "NeighbourCounts", &d.nneigh, &u, "neighbours within 2h")?;
    let pv = &s.prev;
    let pg = group(&r, "Previous")?;
    attr_f64(&pg, "Dt", pv.dt)?;
    write_vec3(
        &pg,
        "Accelerations",
        &pv.acc,
        Dim::ACCELERATION,
        &u,
        "previous dv/dt",
    )?;
    write_vec3(&pg, "Velocities", &pv.vel, Dim::VELOCITY, &u, "previous v")?;
    write_f64(
        &pg,
        "InternalEnergyRates",
        &pv.du,
        &[pv.du.len()],
        dudt,
        &u,
        "previous du/dt",
    )?;
    write_f64(
        &pg,
        "DensityRates",
        &pv.drho,
        &[pv.drho.len()],
        drdt,
        &u,
        "previous drho/dt",
    )?;
    f.flush().ctx("flush")?;
    Ok(())
}

/// Read a snapshot written by [`write_snapshot`] back into config and state.
pub fn read_snapshot(path: &Path) -> Result<(SimConfig, SimState)> {
    let f = open(path)?;
    let h = f.group("Header").ctx("Header")?;
    let g = f.group("PartType0").ctx("PartType0")?;
    let r = f.group("Restart").ctx("Restart")?;
    let cfg: SimConfig = serde_json::from_str(&read_attr_str(&r, "Config")?)
        .map_err(|e| H5Error::Format(format!("Restart/Config: {e}")))?;
    let se: Vec<u64> = read_attr_slice(&r, "StepEvaluations")?;
    if se.len() != 2 {
        return Err(H5Error::Format("Restart/StepEvaluations".into()));
    }
    let particles = Particles {
        pos: read_vec3(&r, "Positions")?,
        vel: read_vec3(&g, "Velocities")?,
        mass: read(&g, "Masses")?,
        h: read(&g, "SmoothingLengths")?,
        rho: read(&g, "Densities")?,
        u: read(&g, "InternalEnergies")?,
        mat: read(&g, "MaterialIDs")?,
        id: read(&g, "ParticleIDs")?,
    };
    let dp: Vec<f64> = read_attr_slice(&r, "DtParts")?;
    let derivs = Derivs {
        acc: read_vec3(&r, "Accelerations")?,
        du: read(&r, "InternalEnergyRates")?,
        drho: read(&r, "DensityRates")?,
        rho: read(&r, "DerivDensities")?,
        p: read(&g, "Pressures")?,
        c: read(&r, "SoundSpeeds")?,
        divv: read(&r, "VelocityDivergences")?,
        pot: read(&g, "Potentials")?,
        nneigh: read(&r, "NeighbourCounts")?,
        dt: read_attr_f64(&r, "Dt")?,
        dt_parts: [dp[0], dp[1], dp[2]],
    };
    let pg = r.group("Previous").ctx("Restart/Previous")?;
    let prev = Previous {
        acc: read_vec3(&pg, "Accelerations")?,
        vel: read_vec3(&pg, "Velocities")?,
        du: read(&pg, "InternalEnergyRates")?,
        drho: read(&pg, "DensityRates")?,
        dt: read_attr_f64(&pg, "Dt")?,
    };
    let t = read_attr_f64(&h, "Time")?;
    let state = SimState {
        t,
        step: se[0],
        evaluations: se[1],
        particles,
        derivs,
        prev,
    };
    Ok((cfg, state))
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::sph::eos::MaterialSpec;
    use model::sph::hydro::{Gravity, HydroConfig, StepLimits};
    use model::sph::integrate::{Integrator, Sim};

    fn cloud() -> Particles {
        let mut p = Particles::default();
        let n = 10;
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let x = [
                        i as f64 / n as f64 - 0.5,
                        j as f64 / n as f64 - 0.5,
                        k as f64 / n as f64 - 0.5,
                    ];
                    if x[0] * x[0] + x[1] * x[1] + x[2] * x[2] < 0.25 {
                        p.push(x, [0.0; 3], 1e-3, 0.1, 1.0, 0.05, 0, p.len() as u64);
                    }
                }
            }
        }
        p
    }

    /// Acceptance: restart from an HDF5 save point is bit-identical.
    #[test]
    fn hdf5_restart_is_bit_identical() {
        let dir = std::env::temp_dir().join(format!("popsynth-swift-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("snap_0001.h5");
        for integ in [Integrator::Leapfrog, Integrator::PredictorCorrector] {
            let cfg = SimConfig {
                hydro: HydroConfig {
                    gravity: Gravity::Tree { theta: 0.7 },
                    softening: Some(0.05),
                    ..HydroConfig::default()
                },
                limits: StepLimits::default(),
                integrator: integ,
                materials: vec![MaterialSpec::IdealGas { gamma: 5.0 / 3.0 }],
                dt_max: 1.0,
            };
            let mut a = Sim::new(cfg, cloud(), 0.0).unwrap();
            a.run_until(0.1, |_| {});
            write_snapshot(&path, &a.cfg, &a.state, 10.0, Some("{}")).unwrap();
            a.run_until(0.3, |_| {});
            let (cfg2, st) = read_snapshot(&path).unwrap();
            let mut b = Sim::resume(cfg2, st).unwrap();
            b.run_until(0.3, |_| {});
            assert_eq!(a.state, b.state, "{integ:?}");
            // SWIFT layout is readable as such.
            let f = open(&path).unwrap();
            let n: Vec<u64> =
                read_attr_slice(&f.group("Header").unwrap(), "NumPart_ThisFile").unwrap();
            assert_eq!(n[0] as usize, a.state.particles.len());
            let c = read_vec3(&f.group("PartType0").unwrap(), "Coordinates").unwrap();
            assert!(c.iter().all(|x| x.iter().all(|&v| v > 0.0 && v < 10.0)));
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
