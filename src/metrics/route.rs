//! Progress along a pipe route (docs/physics.md, "Pipe routes"): the
//! arclength of the tail, centre of mass and head per frame
//! ([`super::RouteSample`]), the speed along the route over the steady
//! cycles, the time to traverse each section, "stuck" and the wall force:
//! the frame-mean force on a ring (converged) and the one-substep peak on
//! a node (not).

use super::FrameSample;
use crate::route::{Route, SectionKind};
use serde::Serialize;

/// Cycles over which a robot that advances less than [`STUCK_PROGRESS`]
/// body lengths along its route is stuck.
pub const STUCK_CYCLES: u32 = 3;

/// Progress (body lengths of the centre of mass along the route) below
/// which a robot is stuck over [`STUCK_CYCLES`] cycles.
pub const STUCK_PROGRESS: f64 = 0.01;

/// When and where a robot stopped making progress.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stuck {
    /// The first frame's time at which the last [`STUCK_CYCLES`] cycles
    /// moved the centre of mass less than [`STUCK_PROGRESS`] body lengths, s.
    pub time_s: f64,
    /// The centre of mass' arclength then, m.
    pub com_s_m: f64,
    /// The head's arclength then, m.
    pub head_s_m: f64,
    /// The section the head was in (index into `sections`), if any.
    pub head_section: Option<usize>,
}

/// One section's traverse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SectionTraverse {
    /// Straight, arc or helix.
    pub kind: SectionKind,
    /// Arclength of its start, m.
    pub s_start_m: f64,
    /// Arclength of its end, m.
    pub s_end_m: f64,
    /// When the head first reached its start, s.
    pub head_in_s: Option<f64>,
    /// When the tail first passed its end (the whole robot through), s.
    pub tail_out_s: Option<f64>,
    /// When the centre of mass reached its start and its end, s.
    pub com_in_s: Option<f64>,
    /// When the centre of mass passed its end, s.
    pub com_out_s: Option<f64>,
    /// Arclength the centre of mass covered in it (from its start, or from
    /// where it began inside) over the time it took, m/s.
    pub com_speed_m_per_s: Option<f64>,
}

/// Progress along the route over a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RouteSummary {
    /// Arclength of the last section's end, m.
    pub route_length_m: f64,
    /// Tail, centre of mass and head arclength at the end, m.
    pub final_tail_s_m: f64,
    /// Centre of mass' arclength at the end, m.
    pub final_com_s_m: f64,
    /// Head's arclength at the end, m.
    pub final_head_s_m: f64,
    /// Per section.
    pub sections: Vec<SectionTraverse>,
    /// Stuck, if it was.
    pub stuck: Option<Stuck>,
    /// Largest normal force of the wall on one node in one substep, N
    /// ([`super::RouteSample::peak_wall_force`]): a one-substep spike that
    /// grows as `1/h` when the substep shrinks, for diagnosis, not a
    /// converged force.
    pub peak_wall_force_n: f64,
    /// Largest frame-mean normal force of the wall on one ring over the
    /// run, N ([`super::RouteSample::peak_ring_wall_force`]): the wall's
    /// force filtered over a frame, which converges as the substep shrinks.
    pub peak_ring_wall_force_n: f64,
    /// The 99th percentile (nearest rank) over the run's frames of each
    /// frame's largest ring wall force, N: the peak without its few
    /// largest frames.
    pub p99_ring_wall_force_n: f64,
}

/// The largest and the 99th percentile (nearest rank) over the frames of
/// the frame's peak ring wall force, N (0 for no finite value).
pub fn ring_wall_force(samples: &[FrameSample]) -> (f64, f64) {
    let mut forces: Vec<f32> = samples
        .iter()
        .filter_map(|s| s.route.map(|r| r.peak_ring_wall_force))
        .filter(|f| f.is_finite())
        .collect();
    if forces.is_empty() {
        return (0.0, 0.0);
    }
    forces.sort_by(f32::total_cmp);
    let rank = ((0.99 * forces.len() as f64).ceil() as usize).clamp(1, forces.len());
    (forces[forces.len() - 1] as f64, forces[rank - 1] as f64)
}

/// The first time a series of `(time, value)` reaches `level`, linearly
/// interpolated between frames.
fn first_reach(
    samples: &[FrameSample],
    level: f64,
    pick: impl Fn(&FrameSample) -> f64,
) -> Option<f64> {
    let mut previous: Option<(f64, f64)> = None;
    for s in samples {
        let v = pick(s);
        if v >= level {
            return Some(match previous {
                Some((t0, v0)) if v > v0 => t0 + (s.time - t0) * (level - v0) / (v - v0),
                _ => s.time,
            });
        }
        previous = Some((s.time, v));
    }
    None
}

fn com_s(s: &FrameSample) -> f64 {
    s.route.map_or(f64::NAN, |r| r.com_s)
}

/// The centre of mass' arclength at `t`, linearly interpolated.
pub fn com_s_at(samples: &[FrameSample], t: f64) -> f64 {
    let i = samples.partition_point(|s| s.time < t);
    if i == 0 {
        return com_s(&samples[0]);
    }
    if i >= samples.len() {
        return com_s(&samples[samples.len() - 1]);
    }
    let (a, b) = (&samples[i - 1], &samples[i]);
    let f = (t - a.time) / (b.time - a.time);
    com_s(a) + f * (com_s(b) - com_s(a))
}

/// The end of the route's last feature: its last arc or helix, else the
/// end of the radius profile's change, else the route's end.
pub fn feature_end(route: &Route) -> f64 {
    if let Some(sec) = route
        .sections
        .iter()
        .rev()
        .find(|s| s.kind != SectionKind::Straight)
    {
        return sec.s_end;
    }
    match &route.profile {
        crate::route::Profile::Table(knots) => knots[knots.len() - 1].0,
        crate::route::Profile::Hourglass { centre, length, .. } => centre + 0.5 * length,
        crate::route::Profile::Constant(_) => route.length,
    }
}

/// The route summary of a robot's samples (`period` the wave's, s).
pub fn summarise_route(
    route: &Route,
    samples: &[FrameSample],
    period: f64,
    body_length: f64,
) -> RouteSummary {
    let last = samples.last().and_then(|s| s.route);
    let first_com = samples.first().map_or(f64::NAN, com_s);
    let sections = route
        .sections
        .iter()
        .map(|sec| {
            let com_in = first_reach(samples, sec.s_start, com_s);
            let com_out = first_reach(samples, sec.s_end, com_s);
            SectionTraverse {
                kind: sec.kind,
                s_start_m: sec.s_start,
                s_end_m: sec.s_end,
                head_in_s: first_reach(samples, sec.s_start, |s| {
                    s.route.map_or(f64::NAN, |r| r.head_s)
                }),
                tail_out_s: first_reach(samples, sec.s_end, |s| {
                    s.route.map_or(f64::NAN, |r| r.tail_s)
                }),
                com_in_s: com_in,
                com_out_s: com_out,
                // from where the centre of mass entered it (its start, or
                // where it was at first when it began inside)
                com_speed_m_per_s: match (com_in, com_out) {
                    (Some(a), Some(b)) if b > a => {
                        Some((sec.s_end - sec.s_start.max(first_com)) / (b - a))
                    }
                    _ => None,
                },
            }
        })
        .collect();
    let window = STUCK_CYCLES as f64 * period;
    let stuck = samples
        .iter()
        .filter(|s| s.time >= window + period)
        .find(|s| com_s(s) - com_s_at(samples, s.time - window) < STUCK_PROGRESS * body_length)
        .and_then(|s| {
            let r = s.route?;
            Some(Stuck {
                time_s: s.time,
                com_s_m: r.com_s,
                head_s_m: r.head_s,
                head_section: route.section_at(r.head_s),
            })
        });
    let (peak_ring, p99_ring) = ring_wall_force(samples);
    RouteSummary {
        route_length_m: route.length,
        final_tail_s_m: last.map_or(f64::NAN, |r| r.tail_s),
        final_com_s_m: last.map_or(f64::NAN, |r| r.com_s),
        final_head_s_m: last.map_or(f64::NAN, |r| r.head_s),
        sections,
        stuck,
        peak_wall_force_n: samples
            .iter()
            .filter_map(|s| s.route.map(|r| r.peak_wall_force as f64))
            .fold(0.0, f64::max),
        peak_ring_wall_force_n: peak_ring,
        p99_ring_wall_force_n: p99_ring,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::route::{Profile, SectionSpec};
    use glam::DVec3;

    fn sample(time: f64, com: f64) -> FrameSample {
        FrameSample {
            time,
            com: [0.0; 3],
            tracked_position: [0.0; 3],
            tracked_velocity: [0.0; 3],
            hoop_peak_tension: Vec::new(),
            hoop_mean_tension: Vec::new(),
            actuator_work: 0.0,
            contact_fraction: 0.0,
            max_strand_strain: 0.0,
            finite: true,
            route: Some(crate::metrics::RouteSample {
                tail_s: com - 0.3,
                com_s: com,
                head_s: com + 0.3,
                peak_wall_force: time as f32,
                peak_ring_wall_force: (time / 10.0) as f32,
            }),
        }
    }

    /// A robot whose centre of mass starts at s = 0.5 inside the first
    /// straight (1 m) and moves at 0.01 m/s until t = 100 s, then stops.
    #[test]
    fn section_speeds_traverse_and_stuck() {
        let route = Route::build(
            DVec3::ZERO,
            &[
                SectionSpec::Straight { length: 1.0 },
                SectionSpec::Arc {
                    radius: 1.0,
                    angle: 0.3,
                    azimuth: 0.0,
                },
            ],
            Profile::Constant(0.1),
        );
        let samples: Vec<FrameSample> = (0..=2000)
            .map(|i| {
                let t = i as f64 * 0.1;
                sample(t, 0.5 + 0.01 * t.min(100.0))
            })
            .collect();
        let s = summarise_route(&route, &samples, 2.0, 0.6);
        let first = &s.sections[0];
        assert_eq!(first.com_in_s, Some(0.0));
        let out = first.com_out_s.unwrap();
        assert!((out - 50.0).abs() < 1e-9, "{out}");
        assert!((first.com_speed_m_per_s.unwrap() - 0.01).abs() < 1e-12);
        assert!((first.tail_out_s.unwrap() - 80.0).abs() < 1e-9);
        // the arc (s 1.0 to 1.3): com through it from 50 s to 80 s
        let arc = &s.sections[1];
        assert!((arc.com_speed_m_per_s.unwrap() - 0.01).abs() < 1e-9);
        assert!((arc.head_in_s.unwrap() - 20.0).abs() < 1e-9);
        assert_eq!(arc.tail_out_s, None, "the tail stops at s = 1.2");
        // stuck: the last 3 cycles (6 s) gained less than 1 % of 0.6 m,
        // 0.01 (106 - t) < 0.006: from t = 105.4 s
        let stuck = s.stuck.expect("stuck");
        assert!((stuck.time_s - 105.4).abs() < 0.11, "{}", stuck.time_s);
        assert_eq!(
            stuck.head_section, None,
            "the head is past the route (s = 1.8)"
        );
        assert!((s.final_com_s_m - 1.5).abs() < 1e-12);
        assert_eq!(s.peak_wall_force_n, 200.0);
        // frames of 0.1 s to 200 s: the ring force t / 10, its peak 20 N and
        // its 99th percentile the 1981st of 2001 values (t = 198 s)
        assert_eq!(s.peak_ring_wall_force_n, 20.0);
        assert!((s.p99_ring_wall_force_n - 19.8).abs() < 1e-5);
        assert_eq!(feature_end(&route), 1.3);
    }
}
