//! What the robot's sensors see now.

use crate::bindings::skillhost::skill::perception as wit;
use crate::convert::{PrimitiveError, pose_in, pose_out, vec_in, vec_out};
use crate::math::{Pose, Vector};

/// An oriented box in the world frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// Centre and orientation.
    pub center: Pose,
    /// Full extents [m].
    pub size: Vector,
}

/// One thing perceived.
#[derive(Debug, Clone, PartialEq)]
pub struct Detection {
    /// Recognised kind.
    pub kind: String,
    /// Code payload or label.
    pub label: Option<String>,
    /// Measured pose.
    pub pose: Pose,
    /// Measured size [m].
    pub size: Vector,
}

/// Detects what is in `region` (or the whole field of view), nearest first. An empty
/// list does not say the region is empty; [`observe`] says what was covered.
pub fn detect(region: Option<&Region>) -> Result<Vec<Detection>, PrimitiveError> {
    let region = region.map(|r| wit::Region {
        center: pose_out(&r.center),
        size: vec_out(&r.size),
    });
    Ok(wit::detect(region)?.into_iter().map(detection_in).collect())
}

/// Kinds of detection that are signs on fixtures, not things standing there: a
/// station's QR `marker`, a machine's `status-light`, a feeder's `fill-level`.
pub const FIXTURE_SIGNS: [&str; 3] = ["marker", "status-light", "fill-level"];

impl Detection {
    /// Whether this is a sign on a fixture ([`FIXTURE_SIGNS`]) rather than an item.
    pub fn is_fixture_sign(&self) -> bool {
        FIXTURE_SIGNS.contains(&self.kind.as_str())
    }
}

fn detection_in(d: wit::Detection) -> Detection {
    Detection {
        kind: d.kind,
        label: d.label,
        pose: pose_in(&d.pose),
        size: vec_in(&d.size),
    }
}

/// How a point asked about appeared to the sensor during one [`observe`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Visibility {
    /// In the asked region, the field of view and range, with a clear line of sight:
    /// a detectable thing there would have been detected (up to the detector's miss
    /// rate).
    Visible,
    /// Outside the asked region, the field of view or the range.
    OutOfView,
    /// In view and range but behind something solid.
    Occluded,
}

/// Where the sensor was and what it could see when it looked.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorView {
    /// Sensor pose in the world frame, looking along its +x axis.
    pub pose: Pose,
    /// Full horizontal field of view [rad].
    pub horizontal_fov: f64,
    /// Full vertical field of view [rad].
    pub vertical_fov: f64,
    /// Nearest detection distance [m].
    pub min_range: f64,
    /// Farthest detection distance [m].
    pub max_range: f64,
}

/// One look: what was detected and what the look covered.
#[derive(Debug, Clone, PartialEq)]
pub struct Observation {
    /// What was detected, nearest first.
    pub detections: Vec<Detection>,
    /// Fraction of the asked region's volume that was visible (0 to 1).
    pub coverage: f64,
    /// Where the sensor looked from.
    pub view: SensorView,
    /// One visibility per probe point, in the order asked.
    pub probes: Vec<Visibility>,
}

/// Most probe points one [`observe`] answers for.
pub const MAX_PROBES: usize = 256;

/// Detects what is in `region` (or the whole field of view) and says what the look
/// covered: for each of `probes` (world points, e.g. where the world model believes
/// items are; at most [`MAX_PROBES`]) whether it was visible, out of view or
/// occluded. Forget an item only when its probe was [`Visibility::Visible`] and nothing
/// matching it was detected: an empty list alone does not mean "not there".
pub fn observe(region: Option<&Region>, probes: &[Vector]) -> Result<Observation, PrimitiveError> {
    let region = region.map(|r| wit::Region {
        center: pose_out(&r.center),
        size: vec_out(&r.size),
    });
    let probes: Vec<_> = probes.iter().map(vec_out).collect();
    let o = wit::observe(region, &probes)?;
    Ok(Observation {
        detections: o.detections.into_iter().map(detection_in).collect(),
        coverage: o.coverage,
        view: SensorView {
            pose: pose_in(&o.view.pose),
            horizontal_fov: o.view.horizontal_fov,
            vertical_fov: o.view.vertical_fov,
            min_range: o.view.min_range,
            max_range: o.view.max_range,
        },
        probes: o
            .probes
            .into_iter()
            .map(|v| match v {
                wit::Visibility::Visible => Visibility::Visible,
                wit::Visibility::OutOfView => Visibility::OutOfView,
                wit::Visibility::Occluded => Visibility::Occluded,
            })
            .collect(),
    })
}
