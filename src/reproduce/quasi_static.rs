//! Quasi-static axial strain of a simulated braided mesh (the points of
//! Fig. 12): a free mesh (no gravity, no ground, no return springs) with a
//! hoop on every ring is contracted slowly to `c / d` and held; its axial
//! strain is the change of the arc length through the ring centroids,
//! `eps = L' / L - 1` (insensitive to the slow rigid drift a free body may
//! pick up), compared with eq. (8) of the same cell.

use super::{Options, Result};
use crate::analytic::strain;
use crate::builder::{
    build_batch, default_params, ActuatorLayout, Body, BraidedCylinder, Material, RobotSpec,
};
use crate::cam::{TravellingWave, WaveDirection, Waveform};
use crate::sim::Device;
use crate::sim::Simulation;
use glam::{DVec3, Vec3};
use serde::Serialize;

/// Size and pace of the measurement.
#[derive(Debug, Clone, Copy)]
pub struct QuasiStaticSetup {
    /// Rest radius of the mesh, m.
    pub rest_radius: f64,
    /// Body length, m.
    pub length: f64,
    /// Strands per helix family.
    pub strands_per_family: usize,
    /// Time over which the contraction ramps from 0 to `c / d`, s (then it
    /// is held as long again).
    pub ramp: f64,
    /// Substep, s.
    pub substep: f64,
}

/// One measured point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StrainPoint {
    /// Initial vertex angle, degrees.
    pub alpha_deg: f64,
    /// Contraction per cell, c / d.
    pub c_ratio: f64,
    /// Measured axial strain.
    pub simulated: f64,
    /// Eq. (8).
    pub analytic: f64,
}

/// A free mesh (no gravity, no ground, no return springs, the prototype's
/// strands) with a hoop on every ring, contracted to `c_ratio` over
/// `setup.ramp` and then held: the linear ramp of `w` from 0 to 1 over half
/// the period, every ring at one phase (a wavelength much longer than the
/// body).
pub fn free_mesh_spec(alpha_deg: f64, c_ratio: f64, setup: &QuasiStaticSetup) -> Result<RobotSpec> {
    let wave = TravellingWave::from_frequency(
        Waveform::table(vec![0.0, 0.25, 0.5, 0.75, 1.0, 1.0, 1.0, 1.0])?,
        1e-6,
        setup.length,
        1.0 / (2.0 * setup.ramp),
        WaveDirection::HeadToTail,
    )?;
    let mut params = default_params(wave, c_ratio);
    params.gravity = [0.0; 3];
    params.ground = false;
    Ok(RobotSpec {
        body: Body::Cylinder(BraidedCylinder {
            rest_radius: setup.rest_radius,
            length: setup.length,
            strands_per_family: setup.strands_per_family,
            alpha: alpha_deg.to_radians(),
            segments_per_bar: 2,
        }),
        material: Material {
            strand_radius: 0.003,
            linear_density: 0.04,
            youngs_modulus: 2e9,
            bend_stiffness_scale: 0.3,
            spring_stiffness: 0.0,
            spring_preload: 0.0,
            ring_spring_stiffness: 0.0,
            hoop_mass: 0.0,
            head_mass: 0.0,
            tail_mass: 0.0,
        },
        actuators: ActuatorLayout::EveryRing,
        failed_actuators: vec![],
        volume: None,
        hoop_stiffness: 0.0,
        params,
        // an explicit quasi-static setup: the stages as they are
        auto_strand_passes: false,
    })
}

/// Contracts one free mesh per angle in `alphas_deg` to `c_ratio` (one
/// batch) and measures its axial strain.
pub fn measure_strain(
    alphas_deg: &[f64],
    c_ratio: f64,
    setup: &QuasiStaticSetup,
    backend: &Device,
    options: &Options,
) -> Result<Vec<StrainPoint>> {
    let specs = alphas_deg
        .iter()
        .map(|&alpha_deg| free_mesh_spec(alpha_deg, c_ratio, setup))
        .collect::<Result<Vec<_>>>()?;
    let frame = 0.01;
    let substeps = crate::substep::substeps_per_frame(frame, setup.substep);
    let mut sim = backend.simulation(build_batch(&specs), setup.substep, substeps)?;
    sim.threads = options.threads;
    let rest: Vec<f64> = (0..specs.len()).map(|r| centroid_length(&sim, r)).collect();
    crate::progress::run_for(&mut sim, setup.ramp, |_| ())?;
    sim.sync_state()?;
    Ok(alphas_deg
        .iter()
        .enumerate()
        .map(|(r, &alpha_deg)| {
            let d = sim.model.robots[r].cell.d;
            StrainPoint {
                alpha_deg,
                c_ratio,
                simulated: centroid_length(&sim, r) / rest[r] - 1.0,
                analytic: strain(c_ratio * d, d, alpha_deg.to_radians()).unwrap_or(f64::NAN),
            }
        })
        .collect())
}

/// Arc length through the ring centroids of robot `r`, m.
pub fn centroid_length(sim: &Simulation, r: usize) -> f64 {
    let robot = &sim.model.robots[r];
    let centre = |ring: &[u32]| {
        ring.iter()
            .map(|&i| Vec3::from_array(sim.state.position[i as usize]).as_dvec3())
            .sum::<DVec3>()
            / ring.len() as f64
    };
    robot
        .rings
        .windows(2)
        .map(|w| (centre(&w[1]) - centre(&w[0])).length())
        .sum()
}
