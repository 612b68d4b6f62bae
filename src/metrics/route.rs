//! Progress along a pipe route (docs/physics.md, "Pipe routes"): the
//! arclength of the tail, centre of mass and head per frame
//! ([`super::RouteSample`]), the speed along the route over the steady
//! cycles, the time to traverse each section, "stuck" and the peak wall
//! force.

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
    /// Length over the centre of mass' time through it, m/s.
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
    /// Largest normal force of the wall on one node, N.
    pub peak_wall_force_n: f64,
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
                com_speed_m_per_s: match (com_in, com_out) {
                    (Some(a), Some(b)) if b > a => Some((sec.s_end - sec.s_start) / (b - a)),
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
    }
}
