//! Serial kinematic chains from URDF: forward kinematics, the geometric Jacobian and
//! damped-least-squares inverse kinematics within joint limits.

use nalgebra::{DMatrix, DVector, Unit};
use rand::Rng;
use skillhost_robot::{Isometry, Point, Real, Rotation, Vector};
use std::collections::BTreeMap;

/// Kind and limits of a movable joint.
#[derive(Debug, Clone, PartialEq)]
pub enum JointKind {
    /// Rotation within `[lower, upper]` [rad].
    Revolute {
        /// Lower limit [rad].
        lower: Real,
        /// Upper limit [rad].
        upper: Real,
    },
    /// Unlimited rotation; the simulator keeps it within ±π.
    Continuous,
    /// Translation within `[lower, upper]` [m].
    Prismatic {
        /// Lower limit [m].
        lower: Real,
        /// Upper limit [m].
        upper: Real,
    },
}

/// One movable joint of the chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Transform from the previous joint's moving frame (or the chain base) to this
    /// joint's frame at zero position, fixed joints folded in.
    pub origin: Isometry,
    /// Axis in the joint frame.
    pub axis: Unit<Vector>,
    /// Kind and limits.
    pub kind: JointKind,
    /// Velocity limit [rad/s or m/s].
    pub velocity: Real,
}

impl Joint {
    /// `(lower, upper)`; ±π for continuous joints.
    pub fn limits(&self) -> (Real, Real) {
        match self.kind {
            JointKind::Revolute { lower, upper } | JointKind::Prismatic { lower, upper } => {
                (lower, upper)
            }
            JointKind::Continuous => (-std::f64::consts::PI, std::f64::consts::PI),
        }
    }

    /// Whether `q` is within the limits (1e-9 slack).
    pub fn within(&self, q: Real) -> bool {
        let (lo, hi) = self.limits();
        q >= lo - 1e-9 && q <= hi + 1e-9
    }

    /// `q` brought within the limits (wrapped for a continuous joint).
    pub fn clamp(&self, q: Real) -> Real {
        match self.kind {
            JointKind::Continuous => wrap(q),
            _ => {
                let (lo, hi) = self.limits();
                q.clamp(lo, hi)
            }
        }
    }

    fn motion(&self, q: Real) -> Isometry {
        match self.kind {
            JointKind::Prismatic { .. } => {
                Isometry::translation(self.axis.x * q, self.axis.y * q, self.axis.z * q)
            }
            _ => Isometry::from_parts(Default::default(), Rotation::from_axis_angle(&self.axis, q)),
        }
    }
}

fn wrap(a: Real) -> Real {
    let pi = std::f64::consts::PI;
    (a + pi).rem_euclid(2.0 * pi) - pi
}

/// A serial chain from a base link to a tool frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Chain {
    joints: Vec<Joint>,
    /// Last joint's moving frame to the tool frame.
    tool: Isometry,
}

fn iso(o: &urdf_rs::Pose) -> Isometry {
    let [x, y, z] = *o.xyz;
    let [r, p, yw] = *o.rpy;
    Isometry::from_parts(
        Vector::new(x, y, z).into(),
        Rotation::from_euler_angles(r, p, yw),
    )
}

impl Chain {
    /// The chain from `base` to `tool` in a URDF. Joints named in `fixed` are held at
    /// the given value (e.g. the PR2 torso).
    pub fn from_urdf(
        robot: &urdf_rs::Robot,
        base: &str,
        tool: &str,
        fixed: &BTreeMap<String, Real>,
    ) -> Result<Chain, String> {
        let by_child: BTreeMap<&str, &urdf_rs::Joint> = robot
            .joints
            .iter()
            .map(|j| (j.child.link.as_str(), j))
            .collect();
        let mut path = Vec::new();
        let mut link = tool;
        while link != base {
            let j = by_child.get(link).ok_or_else(|| {
                format!("no joint chain from `{base}` to `{tool}` (link `{link}` has no parent)")
            })?;
            path.push(*j);
            link = &j.parent.link;
        }
        path.reverse();
        for name in fixed.keys() {
            if !path.iter().any(|j| &j.name == name) {
                return Err(format!(
                    "fixed joint `{name}` is not on the chain from `{base}` to `{tool}`"
                ));
            }
        }
        let mut joints = Vec::new();
        let mut pending = Isometry::identity();
        for j in path {
            let origin = pending * iso(&j.origin);
            let axis = Unit::try_new(
                Vector::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]),
                1e-9,
            )
            .ok_or_else(|| format!("joint `{}` has a zero axis", j.name))?;
            let kind = match j.joint_type {
                urdf_rs::JointType::Fixed => None,
                urdf_rs::JointType::Revolute => Some(JointKind::Revolute {
                    lower: j.limit.lower,
                    upper: j.limit.upper,
                }),
                urdf_rs::JointType::Continuous => Some(JointKind::Continuous),
                urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic {
                    lower: j.limit.lower,
                    upper: j.limit.upper,
                }),
                ref other => {
                    return Err(format!(
                        "joint `{}`: type {other:?} is not supported",
                        j.name
                    ));
                }
            };
            match (kind, fixed.get(&j.name)) {
                (None, _) => pending = origin,
                (Some(kind), Some(&value)) => {
                    let joint = Joint {
                        name: j.name.clone(),
                        origin,
                        axis,
                        kind,
                        velocity: j.limit.velocity,
                    };
                    if !joint.within(value) {
                        return Err(format!(
                            "fixed value {value} of `{}` is outside its limits",
                            j.name
                        ));
                    }
                    pending = origin * joint.motion(value);
                }
                (Some(kind), None) => {
                    joints.push(Joint {
                        name: j.name.clone(),
                        origin,
                        axis,
                        kind,
                        velocity: j.limit.velocity,
                    });
                    pending = Isometry::identity();
                }
            }
        }
        if joints.is_empty() {
            return Err(format!(
                "the chain from `{base}` to `{tool}` has no movable joint"
            ));
        }
        Ok(Chain {
            joints,
            tool: pending,
        })
    }

    /// Number of movable joints.
    pub fn dof(&self) -> usize {
        self.joints.len()
    }

    /// The movable joints, base to tip.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// Each joint's frame (after its motion) in the base frame, then the tool frame.
    pub fn frames(&self, q: &[Real]) -> Vec<Isometry> {
        let mut out = Vec::with_capacity(self.joints.len() + 1);
        let mut t = Isometry::identity();
        for (j, &qi) in self.joints.iter().zip(q) {
            t = t * j.origin * j.motion(qi);
            out.push(t);
        }
        out.push(t * self.tool);
        out
    }

    /// The tool frame in the base frame.
    pub fn tool(&self, q: &[Real]) -> Isometry {
        *self.frames(q).last().expect("at least the tool frame")
    }

    /// A configuration drawn uniformly within the joint limits.
    pub fn random(&self, rng: &mut impl Rng) -> Vec<Real> {
        self.joints
            .iter()
            .map(|j| {
                let (lo, hi) = j.limits();
                rng.random_range(lo..=hi)
            })
            .collect()
    }

    /// Whether every value is within its joint's limits.
    pub fn within_limits(&self, q: &[Real]) -> bool {
        q.len() == self.joints.len() && self.joints.iter().zip(q).all(|(j, &v)| j.within(v))
    }

    /// 6 × n geometric Jacobian of the tool frame (linear rows first) in the base frame.
    fn jacobian(&self, frames: &[Isometry]) -> DMatrix<Real> {
        let n = self.joints.len();
        let tip: Point = frames[n].translation.vector.into();
        let mut jac = DMatrix::zeros(6, n);
        for (i, j) in self.joints.iter().enumerate() {
            // The joint's axis and origin in the base frame: the frame before its motion.
            let before = if i == 0 {
                j.origin
            } else {
                frames[i - 1] * j.origin
            };
            let axis = before.rotation * j.axis.into_inner();
            let origin: Point = before.translation.vector.into();
            let (lin, ang) = match j.kind {
                JointKind::Prismatic { .. } => (axis, Vector::zeros()),
                _ => (axis.cross(&(tip - origin)), axis),
            };
            jac.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
            jac.fixed_view_mut::<3, 1>(3, i).copy_from(&ang);
        }
        jac
    }

    /// Joint values that put the tool at `target` (base frame), within the limits:
    /// damped least squares from `seed`, then from up to `restarts` random
    /// configurations drawn from `rng`. Converged means within 0.5 mm and 0.005 rad.
    pub fn inverse(
        &self,
        target: &Isometry,
        seed: &[Real],
        restarts: usize,
        rng: &mut impl Rng,
    ) -> Option<Vec<Real>> {
        let mut start = seed.to_vec();
        for attempt in 0..=restarts {
            if attempt > 0 {
                start = self.random(rng);
            }
            if let Some(q) = self.solve(target, start.clone()) {
                return Some(q);
            }
        }
        None
    }

    fn solve(&self, target: &Isometry, mut q: Vec<Real>) -> Option<Vec<Real>> {
        const IK_ITERATIONS: usize = 400;
        const LAMBDA: Real = 0.05;
        for _ in 0..IK_ITERATIONS {
            let frames = self.frames(&q);
            let tool = frames[self.joints.len()];
            let dp = target.translation.vector - tool.translation.vector;
            let dr = (target.rotation * tool.rotation.inverse()).scaled_axis();
            if dp.norm() < 5e-4 && dr.norm() < 5e-3 {
                return Some(q);
            }
            let mut e = DVector::zeros(6);
            // Limit the step so that the linearisation holds.
            let scale = (0.1 / dp.norm().max(1e-12)).min(1.0);
            let rscale = (0.3 / dr.norm().max(1e-12)).min(1.0);
            e.fixed_rows_mut::<3>(0).copy_from(&(dp * scale));
            e.fixed_rows_mut::<3>(3).copy_from(&(dr * rscale));
            let jac = self.jacobian(&frames);
            let jjt = &jac * jac.transpose() + DMatrix::identity(6, 6) * LAMBDA * LAMBDA;
            let dq = jac.transpose() * jjt.lu().solve(&e)?;
            for (i, j) in self.joints.iter().enumerate() {
                q[i] = j.clamp(q[i] + dq[i]);
            }
        }
        None
    }
}
