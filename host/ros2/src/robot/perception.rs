//! Perception: the head points the camera (`PointHead`), then the first readings stamped
//! after the pointing — detections, depth image, calibration — and the camera's frame
//! on tf make the [`Observation`]. What a look covered is computed here, as the
//! simulator computes it, from the field of view (the calibration), the range (the
//! profile) and what the depth image shows in front of each point (occlusion).

use super::Ros2Robot;
use super::action::Ended;
use super::state::Readings;
use crate::convert::optical_in_body;
use crate::msgs::builtin::Time;
use crate::msgs::control_msgs::{PointHeadAction, PointHeadGoal};
use crate::msgs::geometry_msgs::{PointStamped, Vector3};
use crate::msgs::sensor_msgs::{CameraInfo, Image};
use crate::msgs::std_msgs::Header;
use skillhost_robot::{
    Base as _, DEFAULT_LOOK_AT, Detection, Isometry, OCCLUSION_MARGIN, Observation, PROBE_MARGIN,
    Perception, Point, PrimitiveError, Real, Region, Result, SensorView, Visibility, check_probes,
    coverage_samples,
};
use std::time::Instant;

/// What the depth image says about the points of one look.
struct Depth<'a> {
    /// The optical frame's pose in the map.
    optical: Isometry,
    info: &'a CameraInfo,
    image: &'a Image,
}

impl Depth<'_> {
    /// Whether something the depth image shows lies in front of `p` (by more than
    /// [`OCCLUSION_MARGIN`] along the line of sight). Of the four pixels nearest to where
    /// `p` falls, the farthest decides: an edge of a solid half across a pixel does not
    /// hide what lies beside it.
    fn occluded(&self, p: &Point) -> bool {
        let l = self.optical.inverse_transform_point(p);
        let d = l.coords.norm();
        let Some((u, v)) = self.info.project(l.x, l.y, l.z) else {
            return false;
        };
        if d <= OCCLUSION_MARGIN {
            return false;
        }
        // The z-depth a solid must be nearer than to hide `p`.
        let hides_below = l.z * (1.0 - OCCLUSION_MARGIN / d);
        let (u0, v0) = ((u - 0.5).floor(), (v - 0.5).floor());
        let mut farthest = Real::NEG_INFINITY;
        for (du, dv) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)] {
            let (pu, pv) = (u0 + du, v0 + dv);
            if pu < 0.0 || pv < 0.0 {
                continue;
            }
            // No return (NaN) is nothing in front, like a pixel off the image.
            let z = match self.image.depth_at(pu as u32, pv as u32) {
                Some(z) if z.is_finite() => z as Real,
                _ => Real::INFINITY,
            };
            farthest = farthest.max(z);
        }
        farthest.is_finite() && farthest < hides_below
    }
}

impl Ros2Robot {
    /// Points the head at `target` (map frame) and waits for the readings stamped
    /// after it, and for the camera's frame on tf after it: the readings and the
    /// optical frame's pose in the map.
    fn point_and_read(&mut self, target: &Point) -> Result<(Readings, Isometry)> {
        let i = &self.profile.interfaces;
        let since = Time::now();
        let goal = PointHeadGoal {
            target: PointStamped {
                header: Header::new(since, i.frames.map.clone()),
                point: (*target).into(),
            },
            pointing_axis: Vector3 {
                x: 1.0,
                y: 0.0,
                z: 0.0,
            },
            pointing_frame: i.frames.camera.clone(),
            ..Default::default()
        };
        let t = self.timeouts.answer;
        let (ended, _) = self.timed_call::<PointHeadAction>(|c| &c.head, goal, t, t + t)?;
        if let Ended::Failed(status, _) = ended {
            return Err(PrimitiveError::Failed(format!(
                "{}: the head did not point at ({:.3}, {:.3}, {:.3}) ({status:?})",
                self.clients.head.0, target.x, target.y, target.z
            )));
        }
        let start = Instant::now();
        let since = since.as_secs_f64();
        let map = self.profile.interfaces.frames.map.clone();
        // The camera's pose as tf has it since the pointing: a stale transform (a robot
        // that stopped publishing it) is not where the camera looked from.
        let camera = |l: &super::Latest| {
            let r = l.readings(since)?;
            Some(l.tf.lookup(&map, &r.depth.header.frame_id, Some(since)))
        };
        self.latest.wait(t, |l| matches!(camera(l), Some(Ok(_))));
        self.clock += start.elapsed().as_secs_f64();
        match (self.latest.readings(since), camera(&self.latest)) {
            (Some(r), Some(Ok(optical))) => Ok((r, optical)),
            (Some(_), Some(Err(e))) => Err(PrimitiveError::Failed(format!(
                "the camera's frame, within {t:?} after the head pointed: {e}"
            ))),
            _ => {
                let i = &self.profile.interfaces;
                Err(PrimitiveError::Failed(format!(
                    "no readings on {}, {} and {} stamped after the head pointed, within {t:?}",
                    i.detections, i.depth_image, i.camera_info
                )))
            }
        }
    }

    /// One look: towards the region, or at the work surface in front.
    fn look(
        &mut self,
        region: Option<&Region>,
        probes: &[Point],
        coverage: bool,
    ) -> Result<Observation> {
        check_probes(probes)?;
        let Some((min_range, max_range)) = self.profile.sensor_range else {
            return Err(PrimitiveError::Unsupported(
                "object-detection: the profile names no detector".into(),
            ));
        };
        let target = match region {
            Some(r) => Point::from(r.center.translation.vector),
            None => self.base_pose() * Point::from(DEFAULT_LOOK_AT),
        };
        let (r, optical) = self.point_and_read(&target)?;
        let map = self.profile.interfaces.frames.map.clone();
        let (horizontal_fov, vertical_fov) = r.camera_info.fields_of_view().ok_or_else(|| {
            PrimitiveError::Failed(format!(
                "{}: the camera is not calibrated (a focal length of 0)",
                self.profile.interfaces.camera_info
            ))
        })?;
        if (r.camera_info.width, r.camera_info.height) != (r.depth.width, r.depth.height) {
            return Err(PrimitiveError::Failed(format!(
                "the calibration is for {}×{} pixels, the depth image has {}×{}",
                r.camera_info.width, r.camera_info.height, r.depth.width, r.depth.height
            )));
        }
        let view = SensorView {
            pose: optical * optical_in_body().inverse(),
            horizontal_fov,
            vertical_fov,
            min_range,
            max_range,
        };
        let depth = Depth {
            optical,
            info: &r.camera_info,
            image: &r.depth,
        };
        let visible = |p: &Point| view.in_view(p) && !depth.occluded(p);
        let coverage = region.filter(|_| coverage).map_or(1.0, |r| {
            let samples = coverage_samples(r);
            samples.iter().filter(|p| visible(p)).count() as Real / samples.len() as Real
        });
        let probes = probes
            .iter()
            .map(|p| {
                if region.is_some_and(|r| !r.contains(p)) || !view.in_view_by(p, PROBE_MARGIN) {
                    Visibility::OutOfView
                } else if depth.occluded(p) {
                    Visibility::Occluded
                } else {
                    Visibility::Visible
                }
            })
            .collect();
        let detections = self.detections(&r, &map, region, &view)?;
        Ok(Observation {
            detections,
            coverage,
            view,
            probes,
        })
    }

    /// The detections of `r` in the map frame, in `region`, nearest to the camera first.
    fn detections(
        &self,
        r: &Readings,
        map: &str,
        region: Option<&Region>,
        view: &SensorView,
    ) -> Result<Vec<Detection>> {
        let camera = Point::from(view.pose.translation.vector);
        let mut out = Vec::new();
        for d in &r.detections.detections {
            let frame = if d.header.frame_id.is_empty() {
                &r.detections.header.frame_id
            } else {
                &d.header.frame_id
            };
            let in_map = self
                .latest
                .tf
                .lookup(map, frame, None)
                .map_err(|e| PrimitiveError::Failed(format!("a detection's frame: {e}")))?;
            // The best hypothesis names the kind and gives the pose; none: the box's.
            let best = d
                .results
                .iter()
                .max_by(|a, b| a.hypothesis.score.total_cmp(&b.hypothesis.score));
            let (kind, pose) = match best {
                Some(h) => (h.hypothesis.class_id.clone(), h.pose.pose),
                None => (String::new(), d.bbox.center),
            };
            // A detection whose pose is not one, or with no kind, is not believed.
            let (Ok(pose), false) = (Isometry::try_from(pose), kind.is_empty()) else {
                continue;
            };
            let pose = in_map * pose;
            if region.is_some_and(|r| !r.contains(&Point::from(pose.translation.vector))) {
                continue;
            }
            out.push(Detection {
                kind,
                label: (!d.id.is_empty()).then(|| d.id.clone()),
                pose,
                size: d.bbox.size.into(),
            });
        }
        let distance = |d: &Detection| (Point::from(d.pose.translation.vector) - camera).norm();
        out.sort_by(|a, b| distance(a).total_cmp(&distance(b)));
        Ok(out)
    }
}

impl Perception for Ros2Robot {
    fn observe(&mut self, region: Option<&Region>, probes: &[Point]) -> Result<Observation> {
        self.look(region, probes, true)
    }

    fn detect(&mut self, region: Option<&Region>) -> Result<Vec<Detection>> {
        self.look(region, &[], false).map(|o| o.detections)
    }
}
