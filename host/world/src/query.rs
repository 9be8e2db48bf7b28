//! Entity queries.

use crate::entity::{Entity, Value};
use crate::error::{Result, WorldError};
use crate::kinds::Kinds;
use crate::math::{Point, Vector};

/// Slack below a location's surface that still counts as "at" it [m].
pub const AT_SLACK_BELOW: f64 = 0.01;

/// A ball for "near" queries.
#[derive(Debug, Clone, PartialEq)]
pub struct Sphere {
    /// Centre [m].
    pub center: Point,
    /// Radius [m].
    pub radius: f64,
}

/// A conjunctive filter; unset fields match everything.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Query {
    /// Kind or a sub-kind of it.
    pub kind: Option<String>,
    /// Attribute with exactly this value.
    pub attribute: Option<(String, Value)>,
    /// Position inside this ball.
    pub near: Option<Sphere>,
    /// Position inside this location's footprint.
    pub at: Option<String>,
}

impl Query {
    /// Matches entities of `kind` (or its sub-kinds).
    pub fn kind(kind: &str) -> Query {
        Query {
            kind: Some(kind.into()),
            ..Query::default()
        }
    }

    /// Also requires the position to be at location `id`.
    pub fn at(mut self, id: &str) -> Query {
        self.at = Some(id.into());
        self
    }

    pub(crate) fn check(&self, kinds: &Kinds) -> Result<()> {
        if let Some(k) = &self.kind {
            kinds.check(k)?;
        }
        if let Some(s) = &self.near
            && !(s.radius.is_finite() && s.radius >= 0.0 && s.center.iter().all(|v| v.is_finite()))
        {
            return Err(WorldError::InvalidArgument(format!(
                "near-query sphere must have a finite centre and a finite, non-negative radius (got radius {})",
                s.radius
            )));
        }
        Ok(())
    }

    /// Whether `e` passes every set field; `location` is the resolved `at` entity.
    pub(crate) fn matches(&self, kinds: &Kinds, e: &Entity, location: Option<&Entity>) -> bool {
        let p = Point::from(e.pose.translation.vector);
        self.kind.as_ref().is_none_or(|k| kinds.is_a(&e.kind, k))
            && self
                .attribute
                .as_ref()
                .is_none_or(|(n, v)| e.attributes.get(n) == Some(v))
            && self
                .near
                .as_ref()
                .is_none_or(|s| (p - s.center).norm() <= s.radius)
            && location.is_none_or(|l| l.id != e.id && inside_footprint(l, &p))
    }
}

/// Whether a world point lies in a location's footprint: within half its width and
/// depth of its pose, and from [`AT_SLACK_BELOW`] under its surface up to its clear
/// height.
pub fn inside_footprint(location: &Entity, point: &Point) -> bool {
    let local: Vector = location.pose.inverse_transform_point(point).coords;
    local.x.abs() <= location.size.x / 2.0
        && local.y.abs() <= location.size.y / 2.0
        && local.z >= -AT_SLACK_BELOW
        && local.z <= location.size.z
}
