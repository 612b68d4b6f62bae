//! Fig. 12: eq. (8) against the initial angle, with the quasi-static strain
//! of simulated free meshes as points. The points are kept for claim 9.

use super::Context;
use crate::reproduce::quasi_static::{measure_strain, QuasiStaticSetup};
use crate::reproduce::{figures, Result};

/// Angles of Fig. 12's simulated points, degrees.
pub const FIG12_ALPHAS: &[f64] = &[30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0];
/// Fixed contraction of Fig. 12 (the prototype's c_max), c / d.
pub const FIG12_C_RATIO: f64 = 0.15;
/// File name of Fig. 12 in the report folder.
pub const FIG12: &str = "fig12_strain_vs_alpha.png";

/// Measures the strain of a free mesh at each of [`FIG12_ALPHAS`] and draws
/// Fig. 12.
pub fn run(ctx: &mut Context) -> Result<()> {
    let setup = if ctx.quick() {
        QuasiStaticSetup {
            rest_radius: 0.125,
            length: 0.3,
            strands_per_family: 12,
            ramp: 2.0,
            substep: 1.25e-4,
        }
    } else {
        QuasiStaticSetup {
            rest_radius: 0.125,
            length: 0.6,
            strands_per_family: 16,
            ramp: 4.0,
            substep: 6.25e-5,
        }
    };
    ctx.strain_points = measure_strain(
        FIG12_ALPHAS,
        FIG12_C_RATIO,
        &setup,
        &ctx.backend,
        &ctx.options,
    )?;
    ctx.notes.push(format!(
        "Fig. 12 points: free meshes of {} strands per family, {} m long, R = {} m, contracted to c/d = {} over {} s (substep {} s), no gravity, ground or springs",
        setup.strands_per_family, setup.length, setup.rest_radius, FIG12_C_RATIO, setup.ramp, setup.substep
    ));
    figures::fig12(&ctx.path(FIG12), &ctx.strain_points, FIG12_C_RATIO)?;
    ctx.figure(FIG12);
    Ok(())
}
