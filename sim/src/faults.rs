//! Seeded random faults (docs/simulator.md "Faults"): missed detections, a gripper
//! that slips as it closes, drives that stop short or arrive off target, and a station
//! moved after the robot calibrated against it. Faults draw from a random stream of
//! their own, so a robot's noise is the same with and without them; every injected
//! fault is written to the event log (`disturbance`, `fault: ...`).

use serde::Deserialize;
use skillhost_robot::Real;

/// A station moved once, behind the robot's back.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct MovedStation {
    /// The fixture (what stands on it moves with it).
    pub fixture: String,
    /// After which skill execution it moves (1-based).
    pub after_skill: usize,
    /// How far, along the floor's x and y [m].
    pub shift: [Real; 2],
}

/// How often each fault happens.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Faults {
    /// Seed of the faults' own random stream.
    pub seed: u64,
    /// Probability that an item in view is not reported by one `detect`.
    #[serde(default)]
    pub missed_detection: Real,
    /// Probability that a grasp slips: the fingers close on nothing, the item stays.
    #[serde(default)]
    pub gripper_slip: Real,
    /// Probability that a drive stops halfway with an error.
    #[serde(default)]
    pub navigation_failure: Real,
    /// σ of an extra arrival error the robot does not know about [m].
    #[serde(default)]
    pub navigation_deviation: Real,
    /// A station moved after calibration.
    #[serde(default)]
    pub moved_station: Option<MovedStation>,
    /// Items every grasp of which slips (screwed down, or too heavy for the fingers): a
    /// persistent failure of one binding, where the random faults above come and go.
    #[serde(default)]
    pub unliftable: Vec<String>,
}

impl Faults {
    /// No faults at all (with `seed` for the stream).
    pub fn none(seed: u64) -> Faults {
        Faults {
            seed,
            missed_detection: 0.0,
            gripper_slip: 0.0,
            navigation_failure: 0.0,
            navigation_deviation: 0.0,
            moved_station: None,
            unliftable: Vec::new(),
        }
    }

    /// The mix the fault bench uses: 10 % missed detections, 10 % slipping grasps,
    /// 5 % failed drives, 2 cm arrival deviation, and a station among `stations` moved
    /// by up to 3 cm after one of the first four skills — each chosen from `seed`.
    pub fn typical(seed: u64, stations: &[&str]) -> Faults {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x5eed_fa17);
        let moved_station = (!stations.is_empty()).then(|| MovedStation {
            fixture: stations[rng.random_range(0..stations.len())].to_string(),
            after_skill: rng.random_range(1..=4),
            shift: [
                rng.random_range(-0.03..=0.03),
                rng.random_range(-0.03..=0.03),
            ],
        });
        Faults {
            seed,
            missed_detection: 0.10,
            gripper_slip: 0.10,
            navigation_failure: 0.05,
            navigation_deviation: 0.02,
            moved_station,
            unliftable: Vec::new(),
        }
    }

    /// Parses a fault file (TOML, the fields above in kebab-case), naming the file in
    /// errors.
    pub fn parse(text: &str, path: &std::path::Path) -> crate::Result<Faults> {
        let f: Faults = toml::from_str(text).map_err(|e| crate::Error::Toml {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let invalid = |field: &str, message: String| crate::Error::Invalid {
            path: path.to_path_buf(),
            field: field.into(),
            message,
        };
        for (name, p) in [
            ("missed-detection", f.missed_detection),
            ("gripper-slip", f.gripper_slip),
            ("navigation-failure", f.navigation_failure),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return Err(invalid(name, format!("{p} is not a probability (0 to 1)")));
            }
        }
        if !(f.navigation_deviation.is_finite() && f.navigation_deviation >= 0.0) {
            return Err(invalid(
                "navigation-deviation",
                format!("{} is not a distance ≥ 0", f.navigation_deviation),
            ));
        }
        if let Some(m) = &f.moved_station
            && !(m.shift.iter().all(|v| v.is_finite()) && m.after_skill >= 1)
        {
            return Err(invalid(
                "moved-station",
                "shift must be finite and after-skill ≥ 1".into(),
            ));
        }
        Ok(f)
    }
}
