//! Perception: what the camera sees from where the robot stands (field of view,
//! occlusion, range), with detection noise.

use super::*;

/// Height above a feeder's surface at which its fill level is seen [m].
const FILL_HEIGHT: Real = 0.05;
impl Perception for SimRobot {
    fn observe(&mut self, region: Option<&Region>, probes: &[Point]) -> Result<Observation> {
        self.look(region, probes, true, None)
    }

    fn detect(&mut self, region: Option<&Region>) -> Result<Vec<Detection>> {
        self.look(region, &[], false, None).map(|o| o.detections)
    }
}

impl SimRobot {
    /// One look of the camera turned towards `target` (a point in the believed frame;
    /// none: the work surface in front of the robot), over no region: every detection
    /// in view. What a ROS 2 robot's detector publishes once its head has been pointed.
    pub fn look_towards(&mut self, target: Option<&Point>) -> Result<Observation> {
        let aim = target.map(|t| self.err() * t);
        self.look(None, &[], false, aim)
    }

    /// The depth image a camera at `view` (believed frame, looking along +x; a pinhole
    /// with the view's fields of view) takes of the fixtures: `width` × `height`
    /// z-depths [m], row by row from the top left, in the optical convention (x right,
    /// y down, z forward); NaN where no fixture is within `view.max_range`. Items are
    /// not drawn: in this simulator they hide nothing.
    pub fn depth_image(&self, view: &SensorView, width: usize, height: usize) -> Vec<f32> {
        let pose = self.err() * view.pose;
        let fx = width as Real / 2.0 / (view.horizontal_fov / 2.0).tan();
        let fy = height as Real / 2.0 / (view.vertical_fov / 2.0).tan();
        let origin = Point::from(pose.translation.vector);
        let mut out = Vec::with_capacity(width * height);
        for v in 0..height {
            for u in 0..width {
                let x = (u as Real + 0.5 - width as Real / 2.0) / fx;
                let y = (v as Real + 0.5 - height as Real / 2.0) / fy;
                // Forward 1, so a ray's time of impact is the hit's z-depth.
                let dir = pose.rotation * Vector::new(1.0, -x, -y);
                let ray = parry3d_f64::query::Ray::new(origin, dir);
                let depth = self
                    .fixtures
                    .iter()
                    .filter_map(|o| o.shape.cast_ray(&o.pose, &ray, view.max_range, true))
                    .fold(Real::INFINITY, Real::min);
                out.push(if depth.is_finite() {
                    depth as f32
                } else {
                    f32::NAN
                });
            }
        }
        out
    }
}

impl SimRobot {
    /// One look: detections, the view, the probes' visibility, and the coverage of
    /// `region` only when `coverage` (else 1: sampling it costs a ray cast per sample
    /// and fixture). The camera turns towards the region, else towards `aim` (true
    /// frame), else at the work surface in front.
    pub(super) fn look(
        &mut self,
        region: Option<&Region>,
        probes: &[Point],
        coverage: bool,
        aim: Option<Point>,
    ) -> Result<Observation> {
        check_probes(probes)?;
        self.advance(0.0);
        let s = self.profile.sensor.clone();
        let err = self.err();
        let camera: Point = self.base_true * Point::new(s.mount[0], s.mount[1], s.mount[2]);
        let region_true = region.map(|r| Region {
            center: err * r.center,
            size: r.size,
        });
        // The camera pans and tilts towards the region, or at the work surface in front.
        let toward = match (&region_true, aim) {
            (Some(r), _) => Point::from(r.center.translation.vector),
            (None, Some(p)) => p,
            (None, None) => self.base_true * Point::from(DEFAULT_LOOK_AT),
        };
        let aim = (toward - camera).try_normalize(1e-9).ok_or_else(|| {
            PrimitiveError::InvalidArgument("the camera cannot look at itself".into())
        })?;
        let yaw = aim.y.atan2(aim.x);
        let pitch = aim.z.asin();
        let view_true = SensorView {
            pose: Isometry::from_parts(
                camera.coords.into(),
                Rotation::from_euler_angles(0.0, -pitch, yaw),
            ),
            horizontal_fov: s.hfov_deg.to_radians(),
            vertical_fov: s.vfov_deg.to_radians(),
            min_range: s.min_range,
            max_range: s.max_range,
        };
        // Fixtures block the line of sight (shelf boards, back panels, machine bodies);
        // items do not, in this simulator.
        // The fixed obstacles (rebuilt when a fixture moves), not the items.
        let solids = &self.fixtures;
        let occluded = |p: &Point| -> bool {
            let to = p - camera;
            let d = to.norm();
            if d <= OCCLUSION_MARGIN {
                return false;
            }
            let ray = parry3d_f64::query::Ray::new(camera, to / d);
            solids.iter().any(|o| {
                o.shape
                    .cast_ray(&o.pose, &ray, d - OCCLUSION_MARGIN, true)
                    .is_some()
            })
        };
        let visible = |p: &Point| -> Option<Real> {
            (view_true.in_view(p) && !occluded(p)).then(|| (p - camera).norm())
        };
        let coverage = region_true.as_ref().filter(|_| coverage).map_or(1.0, |r| {
            let samples = coverage_samples(r);
            samples.iter().filter(|p| visible(p).is_some()).count() as Real / samples.len() as Real
        });
        // Probes are asked in the robot's belief frame, like the region.
        let probe_visibility: Vec<Visibility> = probes
            .iter()
            .map(|p| {
                let t = err * p;
                if region_true.as_ref().is_some_and(|r| !r.contains(&t))
                    || !view_true.in_view_by(&t, PROBE_MARGIN)
                {
                    Visibility::OutOfView
                } else if occluded(&t) {
                    Visibility::Occluded
                } else {
                    Visibility::Visible
                }
            })
            .collect();
        let mut seen: Vec<(Real, String, Option<String>, Isometry, Vector)> = Vec::new();
        let mut missed = Vec::new();
        let held = self.held.map(|(i, _)| i);
        for (i, it) in self.world.items.iter().enumerate() {
            let p = Point::from(it.pose.translation.vector);
            if !it.present
                || Some(i) == held
                || region_true.as_ref().is_some_and(|r| !r.contains(&p))
            {
                continue;
            }
            let Some(d) = visible(&p) else { continue };
            if let Some((f, rng)) = &mut self.faults
                && rng.random::<Real>() < f.missed_detection
            {
                missed.push(it.id.clone());
                continue;
            }
            match s.kind {
                crate::profile::SensorKind::Tabletop => {
                    let on_surface = self.world.resting_on(i).is_some()
                        || self.carried.iter().any(|(j, _)| *j == i);
                    if on_surface {
                        seen.push((d, it.kind.clone(), Some(it.model.clone()), it.pose, it.size));
                    }
                }
                crate::profile::SensorKind::Qr => {
                    if let Some(code) = &it.code {
                        seen.push((d, it.kind.clone(), Some(code.clone()), it.pose, it.size));
                    }
                }
            }
        }
        if !missed.is_empty() {
            self.events.push(Event::Disturbance {
                t: r(self.clock),
                what: format!("fault: {} not detected", missed.join(", ")),
            });
        }
        if s.kind == crate::profile::SensorKind::Qr {
            for f in &self.world.fixtures {
                let Some(code) = &f.marker else { continue };
                // The marker sits on the front edge of the surface.
                let marker = f.surface() * Isometry::translation(0.0, -f.size.y / 2.0, 0.0);
                let p = Point::from(marker.translation.vector);
                if region_true.as_ref().is_some_and(|r| !r.contains(&p)) {
                    continue;
                }
                if let Some(d) = visible(&p) {
                    seen.push((
                        d,
                        "marker".into(),
                        Some(code.clone()),
                        marker,
                        Vector::new(0.05, 0.0, 0.05),
                    ));
                }
            }
        }
        // A machine's status light, above its button: either camera sees whether it is
        // lit.
        for f in &self.world.fixtures {
            let Some(b) = &f.button else { continue };
            let lamp = f.pose * Isometry::translation(b.top.x, b.top.y, b.top.z + LAMP_HEIGHT);
            let p = Point::from(lamp.translation.vector);
            if region_true.as_ref().is_some_and(|r| !r.contains(&p)) {
                continue;
            }
            if let Some(d) = visible(&p) {
                let state = if f.activated { "running" } else { "idle" };
                seen.push((
                    d,
                    "status-light".into(),
                    Some(format!("{}:{state}", f.id)),
                    lamp,
                    Vector::new(0.04, 0.04, 0.04),
                ));
            }
        }
        // A feeder's fill level, seen into its opening: either camera sees whether
        // anything was poured in.
        for f in self.world.fixtures.iter().filter(|f| f.kind == "feeder") {
            let opening = f.surface() * Isometry::translation(0.0, 0.0, FILL_HEIGHT);
            let p = Point::from(opening.translation.vector);
            if region_true.as_ref().is_some_and(|r| !r.contains(&p)) {
                continue;
            }
            if let Some(d) = visible(&p) {
                let state = if f.full {
                    contract::ACCEPTS_FULL
                } else {
                    contract::ACCEPTS_EMPTY
                };
                seen.push((
                    d,
                    "fill-level".into(),
                    Some(format!("{}:{state}", f.id)),
                    opening,
                    Vector::new(f.size.x, f.size.y, 0.02),
                ));
            }
        }
        seen.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut out = Vec::with_capacity(seen.len());
        for (d, kind, label, pose, size) in seen {
            let (sx, sy, sz, syaw) = match s.kind {
                crate::profile::SensorKind::Tabletop => {
                    let depth = s.depth_sigma_k * d * d;
                    (
                        depth.max(s.lateral_sigma),
                        s.lateral_sigma,
                        s.lateral_sigma,
                        0.02,
                    )
                }
                crate::profile::SensorKind::Qr => {
                    let q = s.qr_sigma * d * d;
                    (q, q, q, 0.01)
                }
            };
            // Depth noise lies along the viewing ray; the rest across it.
            let ray = (Point::from(pose.translation.vector) - camera).normalize();
            let side = ray
                .cross(&Vector::z())
                .try_normalize(1e-9)
                .unwrap_or(Vector::y());
            let up = side.cross(&ray);
            let offset = ray * self.noise(sx) + side * self.noise(sy) + up * self.noise(sz);
            let turn = Rotation::from_axis_angle(&Vector::z_axis(), self.noise(syaw));
            let measured = Isometry::from_parts(
                (pose.translation.vector + offset).into(),
                turn * pose.rotation,
            );
            out.push(Detection {
                kind,
                label,
                pose: err.inverse() * measured,
                size,
            });
        }
        self.advance(s.duration);
        self.events.push(Event::Detect {
            t: r(self.clock),
            seen: out
                .iter()
                .map(|d| d.label.clone().unwrap_or_else(|| d.kind.clone()))
                .collect(),
        });
        let inverse = err.inverse();
        Ok(Observation {
            detections: out,
            coverage,
            view: SensorView {
                pose: inverse * view_true.pose,
                ..view_true
            },
            probes: probe_visibility,
        })
    }
}
