//! Fig. 13: position and velocity of one point of the segmented 2-D robot
//! against eq. (12), with the continuous mesh's point beside it. The
//! segmented robot's run is kept for claim 6.

use super::Context;
use crate::metrics::trajectory::{smoothed_velocity, VELOCITY_WINDOW};
use crate::reproduce::batch::duration_for;
use crate::reproduce::{figures, Result};
use crate::scenario::{Scenario, CONTINUOUS_TOML, SEGMENTED_2D_TOML};

/// File name of Fig. 13 in the report folder.
pub const FIG13: &str = "fig13_point_kinematics.png";

/// Runs the segmented 2-D robot and the continuous mesh, fits eq. (12) to
/// the segmented robot's tracked point and draws Fig. 13.
pub fn run(ctx: &mut Context) -> Result<()> {
    let segmented = Scenario::from_toml_with_overrides(
        SEGMENTED_2D_TOML,
        "segmented_2d.toml",
        &[("solver.warmup_cycles".into(), "1".into())],
    )?;
    let continuous = if ctx.quick() {
        ctx.prototype(&[
            ("actuation.actuators", "every_ring".to_string()),
            ("material.hoop_mass", "0.005".to_string()),
        ])?
    } else {
        Scenario::from_toml_with_overrides(
            CONTINUOUS_TOML,
            "continuous.toml",
            &[("solver.warmup_cycles".into(), "1".into())],
        )?
    };
    let duration = duration_for(std::slice::from_ref(&segmented), 1 + ctx.steady_cycles())?;
    let outcomes = ctx.run_for(&[segmented, continuous], duration)?;
    let seg = outcomes[0].point_fit()?;
    // the continuous mesh's point over the same time span
    let cont = &outcomes[1];
    let (t0, _) = outcomes[0].steady_window();
    let t1 = t0 + seg.time.last().copied().unwrap_or(0.0);
    let cont_window: Vec<_> = cont
        .samples
        .iter()
        .filter(|s| s.time >= t0 - 1e-9 && s.time <= t1 + 1e-9)
        .collect();
    let cx0 = cont_window.first().map_or(0.0, |s| s.tracked_position[0]);
    let cont_pos: Vec<(f64, f64)> = cont_window
        .iter()
        .map(|s| (s.time - t0, s.tracked_position[0] - cx0))
        .collect();
    let cont_times: Vec<f64> = cont_pos.iter().map(|p| p.0).collect();
    let cont_x: Vec<f64> = cont_pos.iter().map(|p| p.1).collect();
    let cont_vel: Vec<(f64, f64)> = cont_times
        .iter()
        .copied()
        .zip(smoothed_velocity(&cont_times, &cont_x, VELOCITY_WINDOW))
        .collect();
    figures::fig13(&ctx.path(FIG13), &seg, &cont_pos, &cont_vel)?;
    ctx.figure(FIG13);
    ctx.notes.push(format!(
        "Fig. 13: the tracked point (a bottom vertex at mid length) of segmented_2d.toml over its steady cycles (fitted Q = {:.4}), and of the continuous mesh ({}) over the same times",
        seg.q,
        if ctx.quick() { "the shrunk prototype with every ring actuated" } else { "continuous.toml" }
    ));
    ctx.segmented_run = Some(outcomes[0].clone());
    Ok(())
}
