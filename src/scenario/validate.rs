//! [`Scenario::validate`]: every row of [`KEYS`] (one key's range each),
//! then the checks that relate keys to each other. Each error names the
//! key, the value, the allowed range and the reason.

use super::choices::{ActuatorCount, BodyKind, WaveformKind, EVERY_RING};
use super::keys::KEYS;
use super::ranges::Range;
use super::{RouteSection, Scenario};
use crate::cam::Waveform;
use crate::error::Result;
use crate::model::MAX_VOLUME_RINGS;
use crate::route::SectionSpec;
use crate::toml_keys::invalid;

/// A range that depends on other keys: `allowed range [lo, hi]; why`.
fn check_range(key: &str, v: f64, range: Range, why: &str) -> Result<()> {
    if range.contains(v) {
        Ok(())
    } else {
        Err(invalid(
            key,
            v,
            format!("allowed range {}; {why}", range.real()),
        ))
    }
}

/// The `[geometry]` keys only one kind of body has, and that kind.
const BODY_KEYS: &[(&str, BodyKind)] = &[
    ("rest_radius", BodyKind::BraidedCylinder),
    ("length", BodyKind::BraidedCylinder),
    ("strands_per_family", BodyKind::BraidedCylinder),
    ("cells", BodyKind::PlanarChain),
    ("d", BodyKind::PlanarChain),
];

fn kind_name(kind: BodyKind) -> &'static str {
    match kind {
        BodyKind::BraidedCylinder => "braided_cylinder",
        BodyKind::PlanarChain => "planar_chain",
    }
}

impl Scenario {
    /// Refuses a `[geometry]` key of the other kind of body in a scenario
    /// as written (`table`: the file with its overrides): `geometry.d` on a
    /// braided cylinder would be accepted, recorded and never used (its
    /// range is checked only for the kind that uses it). Without a valid
    /// `geometry.kind` there is nothing to check (deserializing says why).
    pub fn check_body_keys(table: &toml::Table) -> Result<()> {
        let Some(geometry) = table.get("geometry").and_then(|g| g.as_table()) else {
            return Ok(());
        };
        let kind = match geometry.get("kind").and_then(|k| k.as_str()) {
            Some("braided_cylinder") => BodyKind::BraidedCylinder,
            Some("planar_chain") => BodyKind::PlanarChain,
            _ => return Ok(()),
        };
        let own: Vec<String> = BODY_KEYS
            .iter()
            .filter(|(_, k)| *k == kind)
            .map(|(key, _)| format!("geometry.{key}"))
            .collect();
        for (key, belongs) in BODY_KEYS.iter().filter(|(_, k)| *k != kind) {
            if let Some(value) = geometry.get(*key) {
                return Err(invalid(
                    &format!("geometry.{key}"),
                    value,
                    format!(
                        "allowed only for geometry.kind = \"{}\": geometry.{key} belongs to \
                         the other kind of body; this one is a {} (sized by {}), so remove it \
                         or set geometry.kind = \"{}\"",
                        kind_name(*belongs),
                        kind_name(kind),
                        own.join(", "),
                        kind_name(*belongs)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Checks every value: each row of [`KEYS`] (a numeric key's range,
    /// where the row applies), then the relations between keys (body
    /// length and ring spacing, friction pairs, the pipe and the volume
    /// against the body, frame and substep, wave speed or frequency).
    pub fn validate(&self) -> Result<()> {
        for entry in KEYS {
            entry.check(self)?;
        }
        self.check_geometry()?;
        self.check_actuation()?;
        self.check_ground()?;
        self.check_pipe_and_volume()?;
        self.check_route()?;
        self.check_solver()?;
        self.check_control()?;
        self.check_colouring()
    }

    /// The built robot against the colouring rule (last: every key is in
    /// range by now): no two constraints of one colour share a node
    /// ([`crate::model::Model::check_colouring`]), since the constraints
    /// of a colour are projected at once on a GPU and would race. The keys
    /// above already refuse what a scenario can say that would break it
    /// (a ring given twice in `actuation.actuator_rings`); this names the
    /// key of anything that still does. Builds the robot (about a
    /// millisecond for the prototype).
    fn check_colouring(&self) -> Result<()> {
        let model = crate::builder::build_batch(&[self.robot_spec()?]);
        let Err(conflict) = model.check_colouring() else {
            return Ok(());
        };
        Err(self.colour_conflict(&model, &conflict))
    }

    /// `conflict` of `model` (this scenario's robot) as an error naming
    /// the key that placed the constraints, its value and why.
    pub fn colour_conflict(
        &self,
        model: &crate::model::Model,
        conflict: &crate::model::ColourConflict,
    ) -> crate::Error {
        let robot = &model.robots[conflict.robot];
        let ring = robot
            .rings
            .iter()
            .position(|ring| ring.contains(&conflict.node))
            .map_or(String::new(), |i| format!(" (on ring {i})"));
        let [first, second] = conflict.constraints;
        let node = conflict.node - robot.robot_node_start;
        match conflict.set {
            "hoops" => {
                let (first, second) = (
                    first - robot.hoops.start as usize,
                    second - robot.hoops.start as usize,
                );
                let why = format!(
                    "hoops {first} and {second} share node {node}{ring}: the hoops are \
                     projected as one colour (at once on a GPU), so their paths must not \
                     overlap"
                );
                let a = &self.actuation;
                let sectors = self.control.as_ref().map_or(1, |c| c.sectors);
                if sectors > 1 {
                    invalid("control.sectors", sectors, why)
                } else if !a.actuator_rings.is_empty() {
                    invalid(
                        "actuation.actuator_rings",
                        format!("{:?}", a.actuator_rings),
                        why,
                    )
                } else {
                    let count = match a.actuators {
                        ActuatorCount::Count(n) => n.to_string(),
                        ActuatorCount::EveryRing => format!("\"{EVERY_RING}\""),
                    };
                    invalid("actuation.actuators", count, why)
                }
            }
            "volume" => invalid(
                "volume.chambers",
                self.volume.as_ref().map_or(0, |v| v.chambers),
                format!(
                    "chambers {} and {} of one parity share node {node}{ring}: even and \
                     odd chambers are projected as two colours, so two chambers of one \
                     parity must not share a ring",
                    first - robot.chambers.start as usize,
                    second - robot.chambers.start as usize
                ),
            ),
            set => invalid(
                "geometry.kind",
                kind_name(self.geometry.kind),
                format!(
                    "the builder coloured {set} constraints {first} and {second} into colour \
                     {} although both move node {node}{ring} (a bug of the colouring in \
                     src/model.rs: constraints of one colour are projected at once on a GPU)",
                    conflict.colour
                ),
            ),
        }
    }

    /// `[control]` against the rest: the sector count against the hoops'
    /// paths, the control period against the frame, the servo against an
    /// actuator lag.
    fn check_control(&self) -> Result<()> {
        let Some(c) = &self.control else {
            return Ok(());
        };
        let path = match self.geometry.kind {
            // a ring of the braided cylinder has one crossing per strand of a family
            BodyKind::BraidedCylinder => self.geometry.strands_per_family,
            BodyKind::PlanarChain => 2,
        };
        if !matches!(c.sectors, 1 | 2 | 4) || path % c.sectors != 0 {
            let allowed: Vec<String> = [1usize, 2, 4]
                .iter()
                .filter(|&&n| {
                    path % n == 0 && (n == 1 || self.geometry.kind == BodyKind::BraidedCylinder)
                })
                .map(|n| n.to_string())
                .collect();
            return Err(invalid(
                "control.sectors",
                c.sectors,
                format!(
                    "allowed {}; the sectors must divide the {path} nodes of each hoop's \
                     path (1 = whole hoops, 2 = left/right, 4 = quadrants)",
                    allowed.join(", ")
                ),
            ));
        }
        if c.sectors > 1 && self.geometry.kind == BodyKind::PlanarChain {
            return Err(invalid(
                "control.sectors",
                c.sectors,
                "allowed 1 for a planar_chain; its actuators are single cables across a cell",
            ));
        }
        self.check_cables(c)?;
        if c.min_stroke_time > 0.0 && self.actuation.response_time > 0.0 {
            return Err(invalid(
                "control.min_stroke_time",
                c.min_stroke_time,
                format!(
                    "allowed range [0, 0] with actuation.response_time = {} s; an actuator \
                     is either a rate-limited servo or a first-order (SMA) lag, not both",
                    self.actuation.response_time
                ),
            ));
        }
        if let Some(period) = c.period {
            let frame = self.solver.frame_dt;
            let frames = period / frame;
            if !(period.is_finite() && frames >= 1.0 - 1e-9 && period <= 100.0)
                || (frames - frames.round()).abs() > 1e-6
            {
                return Err(invalid(
                    "control.period",
                    period,
                    format!(
                        "allowed range [{frame}, 100], a whole number of frames of \
                         solver.frame_dt = {frame} s; the controller runs between frames"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// `control.cables` against the body: a braided cylinder's rings, two
    /// distinct ends, a known side, a path that fits a hoop's
    /// (`MAX_HOOP_PATH` crossings).
    fn check_cables(&self, c: &super::sections::ControlConfig) -> Result<()> {
        let shown = |k: &super::sections::CableConfig| {
            format!(
                "{{ from_ring = {}, to_ring = {}, side = {:?} }}",
                k.from_ring, k.to_ring, k.side
            )
        };
        if self.geometry.kind == BodyKind::PlanarChain {
            if let Some(first) = c.cables.first() {
                return Err(invalid(
                    "control.cables",
                    shown(first),
                    "allowed only for a braided_cylinder (leave it empty); a planar chain \
                     has no sides to run a cable along",
                ));
            }
            return Ok(());
        }
        let rings = self.ring_count();
        let longest = crate::layout::MAX_HOOP_PATH as usize;
        for (i, k) in c.cables.iter().enumerate() {
            for ring in [k.from_ring, k.to_ring] {
                if ring >= rings {
                    return Err(invalid(
                        "control.cables",
                        shown(k),
                        format!(
                            "cable {i}: ring {ring} is out of range: allowed rings 0..={} \
                             (tail = 0); this body has {rings} rings (from geometry.length, \
                             alpha_deg and strands_per_family)",
                            rings - 1
                        ),
                    ));
                }
            }
            if k.from_ring == k.to_ring {
                return Err(invalid(
                    "control.cables",
                    shown(k),
                    format!(
                        "cable {i}: from_ring = to_ring = {}: allowed two distinct rings in \
                         0..={}; a cable runs from one ring to another along the body",
                        k.from_ring,
                        rings - 1
                    ),
                ));
            }
            if crate::controller::CableSide::from_name(&k.side).is_none() {
                return Err(invalid(
                    "control.cables",
                    shown(k),
                    format!(
                        "cable {i}: side {:?} is unknown: allowed {}",
                        k.side,
                        crate::controller::CableSide::NAMES.join(", ")
                    ),
                ));
            }
            if k.from_ring.abs_diff(k.to_ring) + 1 > longest {
                return Err(invalid(
                    "control.cables",
                    shown(k),
                    format!(
                        "cable {i}: spans {} rings: allowed at most {longest} (a cable's \
                         path, one crossing per ring, holds at most MAX_HOOP_PATH = \
                         {longest} nodes)",
                        k.from_ring.abs_diff(k.to_ring) + 1
                    ),
                ));
            }
        }
        Ok(())
    }

    fn check_geometry(&self) -> Result<()> {
        let g = &self.geometry;
        if g.kind == BodyKind::BraidedCylinder {
            let dz = self.cylinder().ring_spacing();
            if g.length / dz < 2.0 {
                return Err(invalid(
                    "geometry.length",
                    g.length,
                    format!(
                        "allowed range [{:.4}, 100]; must be at least two ring spacings \
                         ({:.4} m) long",
                        2.0 * dz,
                        2.0 * dz
                    ),
                ));
            }
        }
        let m = &self.material;
        if m.ring_spring_stiffness > 0.0 && g.kind == BodyKind::PlanarChain {
            return Err(invalid(
                "material.ring_spring_stiffness",
                m.ring_spring_stiffness,
                "allowed range [0, 0] for a planar_chain; allowed only for a braided_cylinder \
                 (a planar chain has no rings)",
            ));
        }
        Ok(())
    }

    fn check_actuation(&self) -> Result<()> {
        let a = &self.actuation;
        match (a.wave_speed, a.frequency) {
            (Some(_), Some(f)) => {
                return Err(invalid(
                    "actuation.frequency",
                    f,
                    "allowed only without wave_speed; give either wave_speed or frequency, \
                     not both (each sets the wave)",
                ))
            }
            (None, None) => {
                return Err(invalid(
                    "actuation.wave_speed",
                    "(missing)",
                    "allowed range (0, 100]; give wave_speed (m/s) or frequency (Hz), the \
                     wave needs one",
                ))
            }
            _ => {}
        }
        self.check_actuator_layout()?;
        if a.waveform == WaveformKind::Table {
            Waveform::table(a.waveform_table.clone()).map_err(|e| {
                invalid(
                    "actuation.waveform_table",
                    format!("{:?}", a.waveform_table),
                    e.to_string(),
                )
            })?;
        }
        Ok(())
    }

    /// The actuators against the body: a count the rings can hold, rings
    /// that exist and differ, failed actuators that exist. (The builder
    /// would otherwise drop or merge them silently.)
    fn check_actuator_layout(&self) -> Result<()> {
        let a = &self.actuation;
        let rings = self.ring_count();
        let chain = self.geometry.kind == BodyKind::PlanarChain;
        let hoops = if chain {
            if let ActuatorCount::Count(n) = a.actuators {
                if n != rings {
                    return Err(invalid(
                        "actuation.actuators",
                        n,
                        format!(
                            "allowed range {rings}..={rings} for this planar chain, or \
                             \"{EVERY_RING}\"; a planar chain has one actuator across each of its \
                             geometry.cells = {rings} cells"
                        ),
                    ));
                }
            }
            if !a.actuator_rings.is_empty() {
                return Err(invalid(
                    "actuation.actuator_rings",
                    format!("{:?}", a.actuator_rings),
                    format!(
                        "allowed only for a braided_cylinder (leave it empty); a planar chain \
                         has one actuator across each of its geometry.cells = {rings} cells"
                    ),
                ));
            }
            rings
        } else if !a.actuator_rings.is_empty() {
            let mut seen = vec![false; rings];
            for &ring in &a.actuator_rings {
                if ring >= rings {
                    return Err(invalid(
                        "actuation.actuator_rings",
                        format!("{:?}", a.actuator_rings),
                        format!(
                            "ring {ring} is out of range: allowed rings 0..={} (tail = 0); this \
                             body has {rings} rings (from geometry.length, alpha_deg and \
                             strands_per_family)",
                            rings - 1
                        ),
                    ));
                }
                if std::mem::replace(&mut seen[ring], true) {
                    return Err(invalid(
                        "actuation.actuator_rings",
                        format!("{:?}", a.actuator_rings),
                        format!(
                            "ring {ring} is given twice: allowed distinct rings 0..={} (tail = \
                             0); two hoops on one ring would share its path (on a GPU they \
                             would race on its nodes)",
                            rings - 1
                        ),
                    ));
                }
            }
            a.actuator_rings.len()
        } else {
            match a.actuators {
                ActuatorCount::Count(n) => {
                    if n > rings - 1 {
                        return Err(invalid(
                            "actuation.actuators",
                            n,
                            format!(
                                "allowed range 1..={} for this body, or \"{EVERY_RING}\"; it \
                                 has {rings} rings (from geometry.length, alpha_deg and \
                                 strands_per_family), and evenly spread actuators take one bay \
                                 between rings each (\"{EVERY_RING}\" puts one on every ring)",
                                rings - 1
                            ),
                        ));
                    }
                    n
                }
                ActuatorCount::EveryRing => rings,
            }
        };
        if let Some(&k) = a.failed_actuators.iter().find(|&&k| k >= hoops) {
            return Err(invalid(
                "actuation.failed_actuators",
                format!("{:?}", a.failed_actuators),
                format!(
                    "actuator {k} is out of range: allowed actuators 0..={} (0-based, tail to \
                     head); this robot has {hoops} actuators",
                    hoops - 1
                ),
            ));
        }
        Ok(())
    }

    fn check_ground(&self) -> Result<()> {
        let gr = &self.ground;
        let pairs = [
            ("", Some(gr.mu_static), Some(gr.mu_kinetic)),
            ("_backward", gr.mu_static_backward, gr.mu_kinetic_backward),
            ("_lateral", gr.mu_static_lateral, gr.mu_kinetic_lateral),
        ];
        for (dir, st, ki) in pairs {
            let st_key = format!("ground.mu_static{dir}");
            let ki_key = format!("ground.mu_kinetic{dir}");
            let st = st.unwrap_or(gr.mu_static);
            let ki = ki.unwrap_or(gr.mu_kinetic);
            if ki > st {
                let st_name = st_key.trim_start_matches("ground.");
                return Err(invalid(
                    &ki_key,
                    ki,
                    format!(
                        "allowed range [0, {st}]; must not exceed {st_name} = {st} (kinetic \
                         friction is at most static friction)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// A pipe route: its profile, its sections (no kink, bends wider than
    /// the pipe, helix turns apart) and the robot on its first straight.
    fn check_route(&self) -> Result<()> {
        let Some(p) = self.pipe.as_ref().filter(|p| p.is_route()) else {
            return Ok(());
        };
        let profiles = [
            p.end_radius.is_some(),
            p.throat_radius.is_some(),
            p.radius_table.is_some(),
        ];
        if profiles.iter().filter(|&&b| b).count() > 1 {
            return Err(invalid(
                "pipe.radius_table",
                "(several)",
                "give at most one radius profile: a taper (pipe.end_radius), an hourglass \
                 (pipe.throat_radius) or pipe.radius_table",
            ));
        }
        let length = Range::above(0.0, 1000.0);
        let place = Range::closed(-100.0, 1000.0);
        let radius = Range::above(0.0, 10.0);
        let needs = |key: &str, v: Option<f64>, with: &str| {
            v.ok_or_else(|| invalid(key, "(unset)", format!("required with {with}")))
        };
        if p.end_radius.is_some() || p.taper_start.is_some() || p.taper_length.is_some() {
            let end = needs("pipe.end_radius", p.end_radius, "pipe.taper_start")?;
            let start = needs("pipe.taper_start", p.taper_start, "pipe.end_radius")?;
            let l = needs("pipe.taper_length", p.taper_length, "pipe.end_radius")?;
            check_range("pipe.taper_start", start, place, "an arclength in m")?;
            check_range("pipe.taper_length", l, length, "a length in m")?;
            check_range("pipe.end_radius", end, radius, "a radius in m")?;
        }
        if p.throat_radius.is_some() || p.waist_centre.is_some() || p.waist_length.is_some() {
            let throat = needs("pipe.throat_radius", p.throat_radius, "pipe.waist_centre")?;
            let centre = needs("pipe.waist_centre", p.waist_centre, "pipe.throat_radius")?;
            let l = needs("pipe.waist_length", p.waist_length, "pipe.throat_radius")?;
            check_range("pipe.waist_centre", centre, place, "an arclength in m")?;
            check_range("pipe.waist_length", l, length, "a length in m")?;
            check_range(
                "pipe.throat_radius",
                throat,
                Range::above(0.0, p.radius),
                "the waist is narrower than pipe.radius",
            )?;
        }
        if let Some(table) = &p.radius_table {
            if table.is_empty() {
                return Err(invalid(
                    "pipe.radius_table",
                    "[]",
                    "give one [s, radius] pair at least",
                ));
            }
            for (k, &[s, r]) in table.iter().enumerate() {
                check_range("pipe.radius_table", r, radius, "each radius in m")?;
                check_range("pipe.radius_table", s, place, "each arclength in m")?;
                if k > 0 && s <= table[k - 1][0] {
                    return Err(invalid(
                        "pipe.radius_table",
                        format!("[{s}, {r}]"),
                        format!(
                            "the table's s must increase strictly: entry {k} (s = {s} m) follows s = {} m",
                            table[k - 1][0]
                        ),
                    ));
                }
            }
        }
        let profile = self.pipe_profile().expect("a pipe");
        let specs = self.route_sections();
        let mut s0 = 0.0;
        for (i, (sec, spec)) in p.route.iter().zip(&specs).enumerate() {
            let key = |leaf: &str| format!("pipe.route[{i}].{leaf}");
            let before =
                crate::route::Route::build(glam::DVec3::ZERO, &specs[..i], profile.clone());
            let (_, tangent) = before.at(before.length);
            let span = match *spec {
                SectionSpec::Straight { length: l } => {
                    check_range(&key("length"), l, length, "a length in m")?;
                    if let RouteSection::Straight {
                        direction: Some(d), ..
                    } = sec
                    {
                        let d = glam::DVec3::from_array(*d);
                        let shown = format!("[{}, {}, {}]", d.x, d.y, d.z);
                        if d.length() == 0.0 || !d.is_finite() {
                            return Err(invalid(&key("direction"), shown, "a nonzero direction"));
                        }
                        let turn = d.normalize().dot(tangent).clamp(-1.0, 1.0).acos();
                        if turn > 1e-6 {
                            return Err(invalid(
                                &key("direction"),
                                shown,
                                format!(
                                    "a kink (tangent discontinuity): the route's tangent at s = {s0} m is \
                                     [{:.6}, {:.6}, {:.6}] and this straight turns {:.4} deg from it; \
                                     join them with an arc",
                                    tangent.x,
                                    tangent.y,
                                    tangent.z,
                                    turn.to_degrees()
                                ),
                            ));
                        }
                    }
                    l
                }
                SectionSpec::Arc {
                    radius: rb,
                    angle,
                    azimuth,
                } => {
                    if rb.is_nan() {
                        return Err(invalid(
                            &key("bend_radius"),
                            "(unset)",
                            "an arc needs a bend radius: here or as pipe.bend_radius",
                        ));
                    }
                    if angle.is_nan() {
                        return Err(invalid(
                            &key("angle_deg"),
                            "(unset)",
                            "an arc needs a bend angle: here or as pipe.bend_angle_deg",
                        ));
                    }
                    check_range(
                        &key("angle_deg"),
                        angle.to_degrees(),
                        Range::above(0.0, 360.0),
                        "a bend angle in degrees",
                    )?;
                    check_range(
                        &key("azimuth_deg"),
                        azimuth.to_degrees(),
                        Range::closed(-360.0, 360.0),
                        "an azimuth in degrees",
                    )?;
                    let wall = profile.max_over(s0, s0 + rb * angle);
                    check_range(
                        &key("bend_radius"),
                        rb,
                        Range::above(wall, 100.0),
                        &format!(
                            "the bend radius must exceed the pipe's radius over the bend ({wall} m): \
                             a bend no wider than the pipe folds its inner wall"
                        ),
                    )?;
                    rb * angle
                }
                SectionSpec::Helix {
                    radius: a,
                    pitch,
                    turns,
                    azimuth,
                } => {
                    check_range(
                        &key("radius"),
                        a,
                        Range::above(0.0, 100.0),
                        "a helix radius in m",
                    )?;
                    check_range(
                        &key("pitch"),
                        pitch,
                        Range::above(0.0, 100.0),
                        "a pitch in m",
                    )?;
                    check_range(
                        &key("turns"),
                        turns,
                        Range::above(0.0, 100.0),
                        "a number of turns",
                    )?;
                    check_range(
                        &key("azimuth_deg"),
                        azimuth.to_degrees(),
                        Range::closed(-360.0, 360.0),
                        "an azimuth in degrees",
                    )?;
                    let c = pitch / std::f64::consts::TAU;
                    let k = (a * a + c * c).sqrt();
                    let l = k * std::f64::consts::TAU * turns;
                    let wall = profile.max_over(s0, s0 + l);
                    let curvature_radius = k * k / a;
                    if curvature_radius <= wall {
                        return Err(invalid(
                            &key("radius"),
                            a,
                            format!(
                                "the helix's curvature radius (a^2 + c^2) / a = {curvature_radius} m \
                                 must exceed the pipe's radius over it ({wall} m): a tighter turn \
                                 folds its inner wall"
                            ),
                        ));
                    }
                    let apart = 2.0 * wall * a / k;
                    check_range(
                        &key("pitch"),
                        pitch,
                        Range::above(apart, 100.0),
                        "the helix's turns must not overlap: the pitch must exceed the pipe's \
                         width along the helix axis, 2 R a / sqrt(a^2 + c^2)",
                    )?;
                    l
                }
            };
            s0 += span;
        }
        // the robot at its start
        let start = p.start.unwrap_or(0.0);
        let body = self.body_length();
        let outer = self.geometry.rest_radius + self.material.strand_radius;
        let narrowest = profile.min_over(start, start + body);
        if narrowest < outer * (1.0 - 1e-9) {
            return Err(invalid(
                "pipe.start",
                start,
                format!(
                    "the robot does not fit the pipe at its start: its outer radius (rest radius + \
                     strand radius = {outer} m) exceeds the pipe's radius ({narrowest} m) over its \
                     body, s in [{start}, {}] m",
                    start + body
                ),
            ));
        }
        let first_straight = match specs.first() {
            Some(SectionSpec::Straight { length }) => *length,
            _ => 0.0,
        };
        if start + body > first_straight + 1e-9 {
            return Err(invalid(
                "pipe.start",
                start,
                format!(
                    "the robot is built straight: at rest (tail at s = {start} m, head at s = {} m) \
                     it must lie on the route's first straight run (s up to {first_straight} m)",
                    start + body
                ),
            ));
        }
        Ok(())
    }

    fn check_pipe_and_volume(&self) -> Result<()> {
        let g = &self.geometry;
        if let Some(pipe) = &self.pipe {
            if g.kind == BodyKind::PlanarChain {
                return Err(invalid(
                    "pipe.radius",
                    pipe.radius,
                    "allowed only with a braided_cylinder; a pipe needs a braided_cylinder \
                     (the planar chain has no circumference)",
                ));
            }
            let outer = g.rest_radius + self.material.strand_radius;
            if outer > pipe.radius * (1.0 + 1e-9) {
                return Err(invalid(
                    "pipe.radius",
                    pipe.radius,
                    format!(
                        "allowed range [{outer}, 10]: the robot (rest radius + strand radius \
                         = {outer} m) must fit inside the pipe at rest"
                    ),
                ));
            }
        }
        if let Some(v) = &self.volume {
            if g.kind == BodyKind::PlanarChain {
                return Err(invalid(
                    "volume.chambers",
                    v.chambers,
                    "allowed only with a braided_cylinder; a volume needs a braided_cylinder \
                     (the planar chain encloses none)",
                ));
            }
            let rings = self.ring_count();
            if v.chambers < 1 || v.chambers > rings - 1 {
                return Err(invalid(
                    "volume.chambers",
                    v.chambers,
                    format!(
                        "allowed range 1..={} (one ring spacing at least per chamber)",
                        rings - 1
                    ),
                ));
            }
            if rings > MAX_VOLUME_RINGS as usize {
                return Err(invalid(
                    "volume.chambers",
                    v.chambers,
                    format!(
                        "allowed for at most {MAX_VOLUME_RINGS} rings; a hydrostatic body may \
                         have at most {MAX_VOLUME_RINGS} rings; this one has {rings}"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Frames a run of `solver.duration` simulates (as
    /// [`crate::sim::Simulation::try_run_for`] rounds it), and the fewest
    /// that cover `solver.warmup_cycles` warm-up cycles and one steady
    /// cycle of the wave (as [`crate::metrics::summarise`] counts whole
    /// cycles), with the wave period and the frame interval in s.
    fn run_frames(&self) -> Result<(u64, u64, f64, f64)> {
        let period = self.wave(self.body_length())?.period();
        let frame_dt = self.substeps_per_frame() as f64 * self.substep();
        let cycles = self.solver.warmup_cycles as f64 + 1.0;
        let covers = |frames: u64| frames as f64 * frame_dt / period + 1e-9 >= cycles;
        let mut needed = (cycles * period / frame_dt).ceil().max(1.0) as u64;
        while needed > 1 && covers(needed - 1) {
            needed -= 1;
        }
        while !covers(needed) {
            needed += 1;
        }
        let frames = (self.solver.duration / frame_dt).round() as u64;
        Ok((frames, needed, period, frame_dt))
    }

    /// The shortest `solver.duration` whose run has one steady cycle
    /// after the warm-up, s (a whole number of frames).
    pub fn min_run_duration(&self) -> Result<f64> {
        let (_, needed, _, frame_dt) = self.run_frames()?;
        Ok(needed as f64 * frame_dt)
    }

    /// Checks that `solver.duration` covers the warm-up cycles and one
    /// steady cycle, as `run` and `sweep` need to report a speed (a shorter
    /// run would report zeros as results). Not part of [`Scenario::validate`]:
    /// other uses of a scenario (a rendered clip, a test) may be shorter.
    pub fn check_run_duration(&self) -> Result<()> {
        let (frames, needed, period, frame_dt) = self.run_frames()?;
        if frames >= needed {
            return Ok(());
        }
        let w = self.solver.warmup_cycles;
        let min = needed as f64 * frame_dt;
        Err(invalid(
            "solver.duration",
            self.solver.duration,
            format!(
                "allowed range [{}, 100000] s for this scenario; the metrics skip \
                 solver.warmup_cycles = {w} warm-up cycle{} and need one steady cycle after \
                 them: {} cycle{} of {} s (the wave period), {needed} frames of {} s",
                short(min),
                if w == 1 { "" } else { "s" },
                w + 1,
                if w == 0 { "" } else { "s" },
                short(period),
                short(frame_dt),
            ),
        ))
    }

    fn check_solver(&self) -> Result<()> {
        let s = &self.solver;
        // ("auto" divides the frame into whole substeps by construction)
        let Some(substep) = s.substep.seconds() else {
            return Ok(());
        };
        check_range(
            "solver.frame_dt",
            s.frame_dt,
            Range::closed(substep, 10.0),
            "s, at least one substep",
        )?;
        let ratio = s.frame_dt / substep;
        if (ratio - ratio.round()).abs() > 1e-6 * ratio {
            return Err(invalid(
                "solver.frame_dt",
                s.frame_dt,
                format!(
                    "allowed: a whole number of substeps (substep = {substep}); each frame ends \
                     on a substep"
                ),
            ));
        }
        Ok(())
    }
}

/// `x` with at most 6 decimals, trailing zeros dropped (`4.04`, `2.018128`).
fn short(x: f64) -> String {
    let text = format!("{x:.6}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}
