//! Cameras: the five views of `braidworm render --camera`, framing of a
//! bounding box, the shadow-casting light, and the tiling of `--grid`.
//!
//! World coordinates are metres in f64 (a robot crawls far from the origin
//! over a long run); matrices for the GPU are built relative to a reference
//! point (a whole number of metres near the target, [`reference_point`]), so
//! f32 keeps sub-micrometre spacing and the ground grid still lines up with
//! the world's metres.
//!
//! Axes are the simulation's: +x the robot's head (forward), +z up, the
//! ground at z = 0. Every view is a right-handed perspective camera with a
//! vertical field of view; `iso` uses the isometric directions (azimuth
//! 45 deg, elevation 35.26 deg) in perspective.

use glam::{DMat4, DVec3, Mat4};

/// Which view `braidworm render --camera` draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CameraKind {
    /// From the robot's right (-y) looking along +y, 8 deg above the
    /// horizon; +x to the right. Fixed: it frames the region the robot
    /// will crawl over.
    Side,
    /// Isometric directions from the front right, above. Fixed.
    #[default]
    Iso,
    /// Straight down, +x to the right. Fixed.
    Top,
    /// A three-quarter view (azimuth 30 deg behind the side view, 20 deg
    /// up) whose target follows the centre of mass, so the robot stays centred.
    Follow,
    /// For a robot in a pipe route: the `follow` view turned with the
    /// route. The view keeps the `follow` camera's angles and distance,
    /// taken in the route's local frame at the centre of mass' arclength
    /// (forward: the chord of the centreline over a body length around it;
    /// left: world up x forward; up), and looks at the centreline point
    /// there, so the robot and the bend it is in stay in view from beside
    /// and behind. A robot in no route is followed as by `follow`
    /// (`braidworm render` refuses it for a scenario without a route).
    FollowRoute,
}

impl CameraKind {
    /// Every kind with its command-line name.
    pub const ALL: [(&'static str, CameraKind); 5] = [
        ("side", CameraKind::Side),
        ("iso", CameraKind::Iso),
        ("top", CameraKind::Top),
        ("follow", CameraKind::Follow),
        ("follow-route", CameraKind::FollowRoute),
    ];

    /// Whether the view moves with the robot (`follow`, `follow-route`)
    /// rather than framing the region it crawls over.
    pub fn follows(self) -> bool {
        matches!(self, CameraKind::Follow | CameraKind::FollowRoute)
    }

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            CameraKind::Side => "side",
            CameraKind::Iso => "iso",
            CameraKind::Top => "top",
            CameraKind::Follow => "follow",
            CameraKind::FollowRoute => "follow-route",
        }
    }

    /// Unit vector from the camera toward its target, and the up hint.
    pub fn orientation(self) -> (DVec3, DVec3) {
        let from_angles = |azimuth_deg: f64, elevation_deg: f64| {
            // Azimuth measured from -y toward -x: the camera sits at
            // (-sin az cos el, -cos az cos el, sin el) from the target.
            let (az, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
            let eye_dir = DVec3::new(-az.sin() * el.cos(), -az.cos() * el.cos(), el.sin());
            -eye_dir
        };
        match self {
            CameraKind::Side => (from_angles(0.0, 8.0), DVec3::Z),
            CameraKind::Iso => (from_angles(-45.0, 35.264_389_682_754_654), DVec3::Z),
            CameraKind::Top => (DVec3::new(0.0, 0.0, -1.0), DVec3::Y),
            CameraKind::Follow | CameraKind::FollowRoute => (from_angles(30.0, 20.0), DVec3::Z),
        }
    }
}

impl std::str::FromStr for CameraKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        CameraKind::ALL
            .iter()
            .find(|(name, _)| *name == s)
            .map(|(_, kind)| *kind)
            .ok_or_else(|| "expected one of side, iso, top, follow, follow-route".to_string())
    }
}

/// A perspective camera in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Position, m.
    pub eye: DVec3,
    /// The point looked at, m.
    pub target: DVec3,
    /// Up hint (not parallel to the view direction).
    pub up: DVec3,
    /// Vertical field of view, rad.
    pub fov_y: f64,
    /// Near clipping distance, m.
    pub near: f64,
    /// Far clipping distance, m.
    pub far: f64,
}

/// The reference point of a frame near `target`: whole metres, so the
/// ground grid (whose spacings divide 1 m) keeps its world positions.
pub fn reference_point(target: DVec3) -> DVec3 {
    target.floor()
}

impl Camera {
    /// Unit view direction.
    pub fn forward(&self) -> DVec3 {
        (self.target - self.eye).normalize_or(DVec3::Y)
    }

    /// World to clip space for an image of `aspect` (width / height), with
    /// world coordinates relative to `reference` (depth 0..1, as wgpu wants).
    pub fn view_proj(&self, aspect: f64, reference: DVec3) -> Mat4 {
        let view = DMat4::look_at_rh(self.eye - reference, self.target - reference, self.up);
        let proj = DMat4::perspective_rh(self.fov_y, aspect.max(1e-6), self.near, self.far);
        (proj * view).as_mat4()
    }

    /// The camera looking along `forward` (with `up`) at the centre of the
    /// box `[min, max]` from the nearest distance at which the whole box
    /// lies inside the image of `aspect`, each side given `margin` (1.2 =
    /// 20 % room) of its extent.
    pub fn framing(
        min: DVec3,
        max: DVec3,
        forward: DVec3,
        up: DVec3,
        fov_y: f64,
        aspect: f64,
        margin: f64,
    ) -> Camera {
        let forward = forward.normalize_or(DVec3::Y);
        let right = forward.cross(up).normalize_or(DVec3::X);
        let true_up = right.cross(forward);
        let centre = 0.5 * (min + max);
        let tan_y = (0.5 * fov_y).tan().max(1e-6);
        let tan_x = tan_y * aspect.max(1e-6);
        let mut distance = 0.0f64;
        let mut nearest = f64::INFINITY;
        for corner in 0..8 {
            let c = DVec3::new(
                if corner & 1 == 0 { min.x } else { max.x },
                if corner & 2 == 0 { min.y } else { max.y },
                if corner & 4 == 0 { min.z } else { max.z },
            );
            let rel = c - centre;
            let (x, y, z) = (rel.dot(right), rel.dot(true_up), rel.dot(forward));
            // depth of the corner = distance + z; it must see |x| and |y|.
            let needed = (x.abs() * margin / tan_x).max(y.abs() * margin / tan_y) - z;
            distance = distance.max(needed);
            nearest = nearest.min(z);
        }
        let size = (max - min).length().max(1e-3);
        let distance = distance.max(0.5 * size).max(1e-3);
        let eye = centre - forward * distance;
        Camera {
            eye,
            target: centre,
            up,
            fov_y,
            near: ((distance + nearest) * 0.5).clamp(1e-4, 0.05 * distance.max(1e-3) + 1e-4),
            far: distance + 60.0 * size,
        }
    }

    /// The same camera moved so that it looks at `target` from the same offset.
    pub fn looking_at(&self, target: DVec3) -> Camera {
        let offset = self.eye - self.target;
        Camera {
            eye: target + offset,
            target,
            ..*self
        }
    }
}

/// Chooses each frame's camera for one robot.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraRig {
    /// The view.
    pub kind: CameraKind,
    /// The framing camera (for `follow`, at the start; it is moved along).
    pub base: Camera,
    /// For `follow`: the height of the target, m (the centre of the robot at
    /// rest, so the view does not bob with the body).
    pub follow_height: f64,
    /// For `follow-route`: the route followed ([`CameraRig::with_route`]).
    pub route: Option<RouteFollow>,
}

/// What `follow-route` follows: a robot's pipe route and where it lies.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteFollow {
    /// The route (build frame).
    pub route: std::sync::Arc<crate::route::Route>,
    /// Where the build frame lies in the world, m (`State::frame_origin`).
    pub frame_origin: DVec3,
    /// Length of centreline whose chord gives the view's forward, m (the
    /// body length: the view turns as the body does, not ahead of it).
    pub window: f64,
}

impl RouteFollow {
    /// The route's local frame where the centre of mass `com` (world, m)
    /// is: the centreline point there (world) and the unit forward, left
    /// and up of the view (forward along the chord of the centreline over
    /// `window` around the centre of mass' arclength, left = world up x
    /// forward, up = forward x left; a vertical forward takes +y as left).
    pub fn frame(&self, com: DVec3) -> (DVec3, [DVec3; 3]) {
        let s = self.route.nearest(com - self.frame_origin).s;
        let (point, tangent) = self.route.at(s);
        let half = 0.5 * self.window.max(0.0);
        let forward = (self.route.at(s + half).0 - self.route.at(s - half).0).normalize_or(tangent);
        let left = DVec3::Z.cross(forward);
        let left = if left.length() > 0.1 {
            left.normalize()
        } else {
            DVec3::Y
        };
        let up = forward.cross(left).normalize_or(DVec3::Z);
        (self.frame_origin + point, [forward, left, up])
    }
}

impl CameraRig {
    /// A rig for a robot whose box at rest (world, m) is `[min, max]` and
    /// that is expected to crawl `travel` m along +x (negative: backward)
    /// during the render: fixed views frame the box swept over that
    /// travel, `follow` frames the box itself.
    pub fn new(
        kind: CameraKind,
        fov_y: f64,
        aspect: f64,
        min: DVec3,
        max: DVec3,
        travel: f64,
    ) -> CameraRig {
        let (forward, up) = kind.orientation();
        let (mut lo, mut hi) = (min, max);
        if !kind.follows() && travel.is_finite() {
            lo.x = lo.x.min(min.x + travel);
            hi.x = hi.x.max(max.x + travel);
        }
        // Include the ground under the robot so the grid shows.
        lo.z = lo.z.min(0.0);
        let margin = if kind == CameraKind::Top { 1.1 } else { 1.15 };
        let base = Camera::framing(lo, hi, forward, up, fov_y, aspect, margin);
        CameraRig {
            kind,
            base,
            follow_height: 0.5 * (min.z + max.z),
            route: None,
        }
    }

    /// The rig following `route` (for `follow-route`; other kinds ignore it).
    pub fn with_route(mut self, route: RouteFollow) -> CameraRig {
        self.route = Some(route);
        self
    }

    /// The camera when the robot's centre of mass is at `com` (world, m).
    pub fn camera(&self, com: DVec3) -> Camera {
        match self.kind {
            CameraKind::Follow => {
                self.base
                    .looking_at(DVec3::new(com.x, com.y, self.follow_height))
            }
            CameraKind::FollowRoute => match &self.route {
                Some(follow) => {
                    // the follow view's offset, its world axes (x, y, z)
                    // taken as the route's (forward, left, up)
                    let (target, [forward, left, up]) = follow.frame(com);
                    let offset = self.base.eye - self.base.target;
                    let turned = offset.x * forward + offset.y * left + offset.z * up;
                    Camera {
                        eye: target + turned,
                        target,
                        up,
                        ..self.base
                    }
                }
                None => self
                    .base
                    .looking_at(DVec3::new(com.x, com.y, self.follow_height)),
            },
            _ => self.base,
        }
    }
}

/// The orthographic light that casts shadows onto and within the box
/// `[min, max]` (world, m), from direction `toward_light` (unit). Returns
/// world-relative-to-`reference` to clip space and the world size of a
/// shadow-map texel for `resolution` texels.
pub fn light_view_proj(
    min: DVec3,
    max: DVec3,
    toward_light: DVec3,
    reference: DVec3,
    resolution: u32,
) -> (Mat4, f64) {
    let centre = 0.5 * (min + max) - reference;
    let radius = 0.5 * (max - min).length().max(1e-3);
    let dir = toward_light.normalize_or(DVec3::Z);
    let up = if dir.z.abs() > 0.99 {
        DVec3::Y
    } else {
        DVec3::Z
    };
    let eye = centre + dir * (2.0 * radius);
    let view = DMat4::look_at_rh(eye, centre, up);
    let proj = DMat4::orthographic_rh(-radius, radius, -radius, radius, 0.0, 4.0 * radius);
    (
        (proj * view).as_mat4(),
        2.0 * radius / resolution.max(1) as f64,
    )
}

/// A rectangle of the image, pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Viewport {
    /// Left edge.
    pub x: u32,
    /// Top edge.
    pub y: u32,
    /// Width (> 0).
    pub width: u32,
    /// Height (> 0).
    pub height: u32,
}

impl Viewport {
    /// Width / height.
    pub fn aspect(&self) -> f64 {
        self.width as f64 / self.height.max(1) as f64
    }
}

/// Splits a `width` x `height` image into `count` equal tiles, choosing the
/// number of columns whose tiles best fit robots of extent `robot_aspect`
/// (width / height as the camera sees them). Tiles run left to right, top
/// to bottom.
pub fn tiles(width: u32, height: u32, count: usize, robot_aspect: f64) -> Vec<Viewport> {
    let count = count.max(1);
    let mut best = (1usize, f64::NEG_INFINITY);
    for cols in 1..=count {
        let rows = count.div_ceil(cols);
        let (tw, th) = (width as f64 / cols as f64, height as f64 / rows as f64);
        // scale at which a robot box of aspect robot_aspect fills the tile
        let scale = (tw / robot_aspect.max(1e-6)).min(th);
        if scale > best.1 + 1e-9 {
            best = (cols, scale);
        }
    }
    let cols = best.0 as u32;
    let rows = count.div_ceil(best.0) as u32;
    let (tw, th) = ((width / cols).max(1), (height / rows).max(1));
    (0..count as u32)
        .map(|i| Viewport {
            x: (i % cols) * tw,
            y: (i / cols) * th,
            width: tw,
            height: th,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn project(camera: &Camera, aspect: f64, p: DVec3) -> glam::Vec3 {
        let m = camera.view_proj(aspect, DVec3::ZERO);
        let c = m * p.as_vec3().extend(1.0);
        c.truncate() / c.w
    }

    #[test]
    fn framing_keeps_every_corner_inside_the_image() {
        let (min, max) = (DVec3::new(-0.3, -0.13, 0.0), DVec3::new(0.3, 0.13, 0.26));
        for (_, kind) in CameraKind::ALL {
            let (f, up) = kind.orientation();
            for aspect in [16.0 / 9.0, 1.0, 0.5] {
                let cam = Camera::framing(min, max, f, up, 40f64.to_radians(), aspect, 1.1);
                let mut widest: f32 = 0.0;
                for corner in 0..8 {
                    let c = DVec3::new(
                        if corner & 1 == 0 { min.x } else { max.x },
                        if corner & 2 == 0 { min.y } else { max.y },
                        if corner & 4 == 0 { min.z } else { max.z },
                    );
                    let p = project(&cam, aspect, c);
                    assert!(
                        p.x.abs() <= 1.0 && p.y.abs() <= 1.0,
                        "{kind:?} {aspect}: {p}"
                    );
                    assert!(p.z > 0.0 && p.z < 1.0, "{kind:?}: depth {p}");
                    widest = widest.max(p.x.abs()).max(p.y.abs());
                }
                // tight: some corner touches the margin
                assert!(widest > 0.85, "{kind:?} {aspect}: loose framing {widest}");
            }
        }
    }

    #[test]
    fn side_view_has_forward_to_the_right_and_up_up() {
        let (f, up) = CameraKind::Side.orientation();
        let cam = Camera::framing(DVec3::splat(-0.1), DVec3::splat(0.1), f, up, 0.7, 1.5, 1.2);
        let right = project(&cam, 1.5, DVec3::new(0.1, 0.0, 0.0));
        let top = project(&cam, 1.5, DVec3::new(0.0, 0.0, 0.1));
        assert!(right.x > 0.2 && right.y.abs() < 0.1, "{right}");
        assert!(top.y > 0.2, "{top}");
        let (f, up) = CameraKind::Top.orientation();
        let cam = Camera::framing(DVec3::splat(-0.1), DVec3::splat(0.1), f, up, 0.7, 1.5, 1.2);
        assert!(project(&cam, 1.5, DVec3::new(0.1, 0.0, 0.0)).x > 0.2);
        assert!(project(&cam, 1.5, DVec3::new(0.0, 0.1, 0.0)).y > 0.2);
    }

    #[test]
    fn follow_moves_with_the_centre_of_mass_and_fixed_views_do_not() {
        let (min, max) = (DVec3::new(-0.3, -0.1, 0.0), DVec3::new(0.3, 0.1, 0.2));
        let follow = CameraRig::new(CameraKind::Follow, 0.7, 1.7, min, max, 0.5);
        let c = follow.camera(DVec3::new(2.0, 0.0, 0.05));
        assert!((c.target - DVec3::new(2.0, 0.0, 0.1)).length() < 1e-12);
        let side = CameraRig::new(CameraKind::Side, 0.7, 1.7, min, max, 0.5);
        assert_eq!(side.camera(DVec3::new(2.0, 0.0, 0.0)), side.base);
        // the fixed view frames the travel: its target is ahead of the start
        assert!(side.base.target.x > 0.2);
    }

    #[test]
    fn follow_route_turns_the_follow_view_with_the_route() {
        use crate::route::{Profile, Route, SectionSpec};
        let route = std::sync::Arc::new(Route::build(
            DVec3::ZERO,
            &[
                SectionSpec::Straight { length: 1.0 },
                SectionSpec::Arc {
                    radius: 0.5,
                    angle: std::f64::consts::FRAC_PI_2,
                    azimuth: 0.0,
                },
                SectionSpec::Straight { length: 2.0 },
            ],
            Profile::Constant(0.15),
        ));
        let frame_origin = DVec3::new(10.0, 0.0, 0.15);
        let (min, max) = (DVec3::new(9.6, -0.15, 0.0), DVec3::new(10.2, 0.15, 0.3));
        let follow = CameraRig::new(CameraKind::Follow, 0.7, 1.7, min, max, 0.0);
        let rig = CameraRig::new(CameraKind::FollowRoute, 0.7, 1.7, min, max, 0.0).with_route(
            RouteFollow {
                route: route.clone(),
                frame_origin,
                window: 0.6,
            },
        );
        // on the first straight: the follow view, aimed at the centreline
        let com = frame_origin + DVec3::new(0.3, 0.01, -0.02);
        let (a, b) = (rig.camera(com), follow.camera(com));
        assert!((a.target - (frame_origin + DVec3::new(0.3, 0.0, 0.0))).length() < 1e-12);
        let (oa, ob) = (a.eye - a.target, b.eye - b.target);
        assert!((oa - ob).length() < 1e-9 * ob.length(), "{oa} vs {ob}");
        // past the bend, heading +y: the offset turned 90 deg about z
        let com = frame_origin + DVec3::new(1.5, 1.5, 0.0);
        let c = rig.camera(com);
        let turned = c.eye - c.target;
        let expected = DVec3::new(-ob.y, ob.x, ob.z);
        assert!(
            (turned - expected).length() < 1e-9,
            "{turned} vs {expected}"
        );
        // no route: as follow
        let plain = CameraRig::new(CameraKind::FollowRoute, 0.7, 1.7, min, max, 0.0);
        assert_eq!(plain.camera(com), follow.camera(com));
    }

    #[test]
    fn light_covers_its_box() {
        let (min, max) = (DVec3::new(9.7, -0.1, 0.0), DVec3::new(10.3, 0.1, 0.2));
        let reference = reference_point(DVec3::new(10.0, 0.0, 0.1));
        let (m, texel) = light_view_proj(min, max, DVec3::new(-0.3, -0.4, 1.0), reference, 1024);
        assert!(texel > 0.0 && texel < 1e-3);
        for corner in 0..8 {
            let c = DVec3::new(
                if corner & 1 == 0 { min.x } else { max.x },
                if corner & 2 == 0 { min.y } else { max.y },
                if corner & 4 == 0 { min.z } else { max.z },
            ) - reference;
            let p = m * c.as_vec3().extend(1.0);
            assert!(p.x.abs() <= 1.0 && p.y.abs() <= 1.0 && p.z > 0.0 && p.z < 1.0);
        }
    }

    #[test]
    fn tiles_fill_the_image_without_overlap() {
        let t = tiles(1280, 720, 3, 4.0);
        assert_eq!(t.len(), 3);
        // long robots stack in rows
        assert!(
            t.iter().all(|v| v.width == 1280 && v.height == 240),
            "{t:?}"
        );
        let t = tiles(1280, 720, 4, 1.0);
        assert!(t.iter().all(|v| v.width == 640 && v.height == 360), "{t:?}");
        assert_eq!(
            tiles(100, 100, 1, 3.0),
            vec![Viewport {
                x: 0,
                y: 0,
                width: 100,
                height: 100
            }]
        );
    }

    #[test]
    fn camera_names_parse_and_unknown_ones_say_what_is_expected() {
        for (name, kind) in CameraKind::ALL {
            assert_eq!(name.parse::<CameraKind>(), Ok(kind));
            assert_eq!(kind.name(), name);
        }
        let e = "fisheye".parse::<CameraKind>().unwrap_err();
        assert!(e.contains("side") && e.contains("follow"));
    }
}
