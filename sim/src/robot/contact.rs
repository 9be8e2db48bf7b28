//! Contact: the obstacles the arm and what it holds can hit, and where they touch.

use super::*;

/// Obstacles touched at the start of a motion are ignored while the tool is this close
/// to where it started, so that a robot can lift a held box off a table [m].
const LEAVE_CONTACT: Real = 0.05;

impl SimRobot {
    pub(super) fn obstacles(&self) -> Vec<Obstacle> {
        let mut o = self.fixtures.clone();
        let held = self.held.map(|(i, _)| i);
        o.extend(collision::obstacles(
            &World {
                fixtures: Vec::new(),
                ..self.world.clone()
            },
            held,
        ));
        o
    }

    pub(super) fn shapes(&self, q: &[Real]) -> Vec<collision::Moving> {
        self.shapes_from(&self.base_true, q)
    }

    /// The robot's moving shapes at `q` with the base at `base` (its true pose, or the
    /// pose it believes it has).
    pub(super) fn shapes_from(&self, base: &Isometry, q: &[Real]) -> Vec<collision::Moving> {
        collision::robot_shapes(&self.profile, &self.world, base, q, self.width, self.held)
    }

    /// The first obstacle hit at `q`, ignoring `touching` while the tool is near `from`.
    pub(super) fn hit<'o>(
        &self,
        q: &[Real],
        obstacles: &'o [Obstacle],
        touching: &[String],
        from: &Point,
    ) -> Option<&'o Obstacle> {
        self.hit_from(&self.base_true, q, obstacles, touching, from)
    }

    /// [`Self::hit`] with the base at `base`.
    pub(super) fn hit_from<'o>(
        &self,
        base: &Isometry,
        q: &[Real],
        obstacles: &'o [Obstacle],
        touching: &[String],
        from: &Point,
    ) -> Option<&'o Obstacle> {
        let tool: Point = (base * self.profile.chain.tool(q))
            .translation
            .vector
            .into();
        let near = (tool - from).norm() < LEAVE_CONTACT;
        let shapes = self.shapes_from(base, q);
        obstacles
            .iter()
            .filter(|o| !(near && touching.contains(&o.id)))
            .find(|o| collision::first_collision(&shapes, std::slice::from_ref(*o)).is_some())
    }

    pub(super) fn touching(&self, obstacles: &[Obstacle]) -> Vec<String> {
        self.touching_from(&self.base_true, obstacles)
    }

    /// The obstacles the arm touches where it stands, with the base at `base`.
    pub(super) fn touching_from(&self, base: &Isometry, obstacles: &[Obstacle]) -> Vec<String> {
        let shapes = self.shapes_from(base, &self.q);
        obstacles
            .iter()
            .filter(|o| collision::first_collision(&shapes, std::slice::from_ref(*o)).is_some())
            .map(|o| o.id.clone())
            .collect()
    }

    /// The first fixture of the map that the arm (and what it holds) would sweep
    /// through along the joint `path` from where it stands, as the robot believes it
    /// stands — a blind arm's controller checking a motion against the cell's map
    /// before it starts it, as a workspace monitor does. Fixtures the arm touches where
    /// it starts are left out while the tool is near there.
    pub(super) fn swept_fixture(&self, path: &[Vec<Real>]) -> Option<String> {
        let base = &self.base_belief;
        let touching = self.touching_from(base, &self.map);
        let from: Point = (base * self.profile.chain.tool(&self.q))
            .translation
            .vector
            .into();
        path.windows(2)
            .flat_map(|w| arm::joint_samples(&w[0], &w[1]))
            .find_map(|(_, q)| self.hit_from(base, &q, &self.map, &touching, &from))
            .map(|o| o.id.clone())
    }

    /// The error of a blind motion to `target` that [`Self::swept_fixture`] refuses.
    pub(super) fn sweep_refused(target: &Isometry, fixture: &str) -> PrimitiveError {
        let t = target.translation.vector;
        PrimitiveError::Unreachable(format!(
            "tool pose ({:.3}, {:.3}, {:.3}): the arm would sweep through `{fixture}` on the way \
             (the controller checks a motion against the cell's map before it starts)",
            t.x, t.y, t.z
        ))
    }
}
