//! A robot's per-frame samples as named columns: `timeseries.csv` of
//! `braidworm run` (numbers rounded as [`decimals`] says: below those
//! digits the values are rounding noise) and the arrays of the Python
//! package's `Batch.timeseries()` (`python/src/lib.rs`), with the same names
//! (units in the names).

use super::FrameSample;
use crate::output::table::{rounded, Table};

/// Decimals of `timeseries.csv`'s columns: times, lengths (m), speeds
/// (m/s), fractions and strains to 1e-9 (a nanometre; the f32 positions
/// hold about 7 digits), work to 1e-12 J (a 1 cm robot's work per frame
/// is about 1e-9 J), tensions to 1e-6 N (f32's digits at 10 N).
pub fn decimals(column: &str) -> usize {
    if column == "actuator_work_j" {
        12
    } else if column.ends_with("_tension_n") || column.ends_with("wall_force_n") {
        6
    } else {
        9
    }
}

/// The columns of `samples` (one robot's frames), in `timeseries.csv`'s
/// order: time, centre of mass, tracked node position and velocity,
/// contact fraction, actuator work, largest strand strain, then each
/// hoop's peak tension in the frame (`hoop{k}_tension_n`); in a pipe route
/// the tail's, centre of mass's and head's arclength along it, the
/// frame's one-substep peak wall force on a node (`peak_wall_force_n`, not
/// converged) and its largest frame-mean wall force on a ring
/// (`peak_ring_wall_force_n`).
pub fn columns(samples: &[FrameSample]) -> Vec<(String, Vec<f64>)> {
    let hoops = samples.first().map_or(0, |s| s.hoop_peak_tension.len());
    type Get = fn(&FrameSample) -> f64;
    let fixed: [(&str, Get); 13] = [
        ("time_s", |s| s.time),
        ("com_x_m", |s| s.com[0]),
        ("com_y_m", |s| s.com[1]),
        ("com_z_m", |s| s.com[2]),
        ("tracked_x_m", |s| s.tracked_position[0]),
        ("tracked_y_m", |s| s.tracked_position[1]),
        ("tracked_z_m", |s| s.tracked_position[2]),
        ("tracked_vx_m_per_s", |s| s.tracked_velocity[0]),
        ("tracked_vy_m_per_s", |s| s.tracked_velocity[1]),
        ("tracked_vz_m_per_s", |s| s.tracked_velocity[2]),
        ("contact_fraction", |s| s.contact_fraction),
        ("actuator_work_j", |s| s.actuator_work),
        ("max_strand_strain", |s| s.max_strand_strain as f64),
    ];
    let mut out: Vec<(String, Vec<f64>)> = fixed
        .iter()
        .map(|(name, get)| (name.to_string(), samples.iter().map(get).collect()))
        .collect();
    for k in 0..hoops {
        out.push((
            format!("hoop{k}_tension_n"),
            samples
                .iter()
                .map(|s| s.hoop_peak_tension.get(k).map_or(f64::NAN, |&t| t as f64))
                .collect(),
        ));
    }
    // a robot in a pipe route: its progress along it
    if samples.first().is_some_and(|s| s.route.is_some()) {
        type Route = fn(&super::RouteSample) -> f64;
        let route: [(&str, Route); 5] = [
            ("tail_s_m", |r| r.tail_s),
            ("com_s_m", |r| r.com_s),
            ("head_s_m", |r| r.head_s),
            ("peak_wall_force_n", |r| r.peak_wall_force as f64),
            ("peak_ring_wall_force_n", |r| r.peak_ring_wall_force as f64),
        ];
        for (name, get) in route {
            out.push((
                name.to_string(),
                samples
                    .iter()
                    .map(|s| s.route.as_ref().map_or(f64::NAN, get))
                    .collect(),
            ));
        }
    }
    out
}

/// `timeseries.csv` of one robot's samples: [`columns`], each number
/// [`rounded`] to its column's [`decimals`], in the CSV dialect of
/// [`crate::output::table`].
pub fn timeseries_csv(samples: &[FrameSample]) -> String {
    let columns = columns(samples);
    let mut table =
        Table::new(columns.iter().map(|(name, _)| name)).expect("a time series has columns");
    let places: Vec<usize> = columns.iter().map(|(name, _)| decimals(name)).collect();
    for i in 0..samples.len() {
        table
            .row(
                columns
                    .iter()
                    .zip(&places)
                    .map(|((_, values), &d)| rounded(values[i], d)),
            )
            .expect("one value per column");
    }
    table.finish()
}
