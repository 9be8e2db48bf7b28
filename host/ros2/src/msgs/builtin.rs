//! `builtin_interfaces`: time stamps and durations.
//!
//! Follows ros2/rcl_interfaces, branch `jazzy`: `builtin_interfaces/msg/Time.msg` and
//! `builtin_interfaces/msg/Duration.msg` (both `int32 sec`, `uint32 nanosec`).
//!
//! Our own structs rather than `ros2_client::builtin_interfaces`'s (whose `Time` is a
//! nanosecond count and whose `Duration` hides its fields): these are `Default`, have
//! public fields and convert to and from seconds; [`crate::convert`] converts them to
//! `ros2_client`'s.
//!
//! Both are normalised the way rclcpp does it: `nanosec` in `[0, 10⁹)` and `sec` the
//! floor, so −1.5 s is `{ sec: -2, nanosec: 500_000_000 }`.

use serde::{Deserialize, Serialize};

use super::ros_type;

const NANOS_PER_SEC: i64 = 1_000_000_000;

/// A point in time: seconds and nanoseconds since the epoch of the clock that stamped
/// it (the Unix epoch, or the start of the simulation under `use_sim_time`).
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
pub struct Time {
    /// Whole seconds (the floor of the time in seconds).
    pub sec: i32,
    /// Nanoseconds past `sec`, in `[0, 10⁹)`.
    pub nanosec: u32,
}

/// A span of time: seconds and nanoseconds, possibly negative.
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
pub struct Duration {
    /// Whole seconds (the floor of the span in seconds).
    pub sec: i32,
    /// Nanoseconds past `sec`, in `[0, 10⁹)`.
    pub nanosec: u32,
}

ros_type!("builtin_interfaces"; Time, Duration);

/// `(sec, nanosec)` of `nanos`, saturating at the `i32` range of seconds.
fn split_nanos(nanos: i64) -> (i32, u32) {
    let sec = nanos.div_euclid(NANOS_PER_SEC);
    let nanosec = nanos.rem_euclid(NANOS_PER_SEC);
    match i32::try_from(sec) {
        // rem_euclid is in [0, 10⁹): it fits.
        Ok(sec) => (sec, nanosec as u32),
        Err(_) if sec < 0 => (i32::MIN, 0),
        Err(_) => (i32::MAX, (NANOS_PER_SEC - 1) as u32),
    }
}

/// `(sec, nanosec)` of `seconds`, to the nearest nanosecond, saturating at the `i32`
/// range; NaN is 0. The fraction is taken before scaling, so a Unix time keeps its
/// sub-microsecond digits (going through an `i64` count of nanoseconds would not).
fn split_secs(seconds: f64) -> (i32, u32) {
    if seconds.is_nan() {
        return (0, 0);
    }
    let whole = seconds.floor();
    if whole < f64::from(i32::MIN) {
        return (i32::MIN, 0);
    }
    if whole > f64::from(i32::MAX) {
        return (i32::MAX, (NANOS_PER_SEC - 1) as u32);
    }
    // In [0, 10⁹] after rounding; `as` is exact on these integers.
    let nanos = ((seconds - whole) * 1e9).round() as i64;
    split_nanos(whole as i64 * NANOS_PER_SEC + nanos)
}

fn join(sec: i32, nanosec: u32) -> i64 {
    i64::from(sec) * NANOS_PER_SEC + i64::from(nanosec)
}

fn as_secs(sec: i32, nanosec: u32) -> f64 {
    f64::from(sec) + f64::from(nanosec) * 1e-9
}

impl Time {
    /// The epoch.
    pub const ZERO: Time = Time { sec: 0, nanosec: 0 };

    /// The wall clock now (ROS time without `use_sim_time`).
    pub fn now() -> Time {
        let since = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap_or_default();
        Time::from_nanos(i64::try_from(since.as_nanos()).unwrap_or(i64::MAX))
    }

    /// A stamp from seconds since the epoch, to the nearest nanosecond (saturating
    /// outside the `i32` range of seconds; NaN is the epoch).
    pub fn from_secs_f64(seconds: f64) -> Time {
        let (sec, nanosec) = split_secs(seconds);
        Time { sec, nanosec }
    }

    /// Seconds since the epoch.
    pub fn as_secs_f64(&self) -> f64 {
        as_secs(self.sec, self.nanosec)
    }

    /// A stamp from nanoseconds since the epoch (saturating).
    pub fn from_nanos(nanos: i64) -> Time {
        let (sec, nanosec) = split_nanos(nanos);
        Time { sec, nanosec }
    }

    /// Nanoseconds since the epoch (a `nanosec` of 10⁹ or more, which a normalised
    /// stamp never has, counts in full).
    pub fn as_nanos(&self) -> i64 {
        join(self.sec, self.nanosec)
    }
}

impl Duration {
    /// No time at all.
    pub const ZERO: Duration = Duration { sec: 0, nanosec: 0 };

    /// A duration of `seconds`, to the nearest nanosecond (saturating outside the `i32`
    /// range of seconds; NaN is zero).
    pub fn from_secs_f64(seconds: f64) -> Duration {
        let (sec, nanosec) = split_secs(seconds);
        Duration { sec, nanosec }
    }

    /// The duration in seconds.
    pub fn as_secs_f64(&self) -> f64 {
        as_secs(self.sec, self.nanosec)
    }

    /// A duration of `nanos` nanoseconds (saturating).
    pub fn from_nanos(nanos: i64) -> Duration {
        let (sec, nanosec) = split_nanos(nanos);
        Duration { sec, nanosec }
    }

    /// The duration in nanoseconds.
    pub fn as_nanos(&self) -> i64 {
        join(self.sec, self.nanosec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_split_into_floor_and_positive_nanoseconds() {
        assert_eq!(
            Time::from_secs_f64(1.5),
            Time {
                sec: 1,
                nanosec: 500_000_000
            }
        );
        assert_eq!(
            Duration::from_secs_f64(-1.5),
            Duration {
                sec: -2,
                nanosec: 500_000_000
            }
        );
        assert_eq!(Duration::from_secs_f64(-1.5).as_secs_f64(), -1.5);
        assert_eq!(
            Duration::from_nanos(-1),
            Duration {
                sec: -1,
                nanosec: 999_999_999
            }
        );
        assert_eq!(Duration::from_nanos(-1).as_nanos(), -1);
        // Rounding up to a whole second carries.
        assert_eq!(
            Time::from_secs_f64(2.999_999_999_9),
            Time { sec: 3, nanosec: 0 }
        );
    }

    #[test]
    fn a_unix_time_keeps_its_microseconds() {
        let t = Time::from_secs_f64(1_717_000_000.123_456);
        assert_eq!(t.sec, 1_717_000_000);
        assert!((i64::from(t.nanosec) - 123_456_000).abs() < 1_000, "{t:?}");
    }

    #[test]
    fn out_of_range_saturates() {
        assert_eq!(Time::from_secs_f64(f64::NAN), Time::ZERO);
        assert_eq!(Time::from_secs_f64(1e12).sec, i32::MAX);
        assert_eq!(
            Time::from_secs_f64(-1e12),
            Time {
                sec: i32::MIN,
                nanosec: 0
            }
        );
        assert_eq!(Time::from_secs_f64(f64::INFINITY).sec, i32::MAX);
        assert_eq!(
            Duration::from_nanos(i64::MIN),
            Duration {
                sec: i32::MIN,
                nanosec: 0
            }
        );
        assert_eq!(Duration::from_nanos(i64::MAX).sec, i32::MAX);
    }
}
