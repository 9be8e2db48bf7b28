//! The ROS 2 Jazzy message and action types, one module per ROS package.
//!
//! Each struct lists its `.msg` fields in file order (CDR has no field names, see the
//! crate docs), with `float64` → `f64`, `uint8` / `byte` → `u8`, `string` → `String`,
//! `T[N]` → `[T; N]` and `T[]` / `T[<=N]` → `Vec<T>`. Every message implements
//! [`RosType`] (its ROS package and name) and the [`ros2_client::Message`] marker; the
//! Goal / Result / Feedback parts of an action are bound together by a marker type
//! implementing [`RosAction`].

use ros2_client::{ActionTypeName, Message, MessageTypeName};

pub mod builtin;
pub mod control_msgs;
pub mod geometry_msgs;
pub mod nav2_msgs;
pub mod nav_msgs;
pub mod sensor_msgs;
pub mod std_msgs;
pub mod tf2_msgs;
pub mod trajectory_msgs;
pub mod vision_msgs;

/// A ROS message type: its package and name, as in `sensor_msgs/msg/JointState`.
pub trait RosType {
    /// The ROS package, e.g. `"sensor_msgs"`.
    const PACKAGE: &'static str;
    /// The type's name within the package, e.g. `"JointState"`.
    const NAME: &'static str;

    /// The name `ros2_client` creates a topic of this type with
    /// (`sensor_msgs::msg::dds_::JointState_` on the wire).
    fn message_type_name() -> MessageTypeName {
        MessageTypeName::new(Self::PACKAGE, Self::NAME)
    }
}

/// A ROS action type: its package and name, as in
/// `control_msgs/action/FollowJointTrajectory`, and its three payloads.
///
/// The payloads are what `ros2_client`'s action servers and clients are generic over:
/// `node.create_action_server::<A::Goal, A::Result, A::Feedback>(.., &A::action_type_name(), ..)`
/// (the crate wraps them in the goal id / status envelopes itself).
pub trait RosAction {
    /// The ROS package, e.g. `"control_msgs"`.
    const PACKAGE: &'static str;
    /// The action's name within the package, e.g. `"FollowJointTrajectory"`.
    const NAME: &'static str;
    /// The goal sent to the server.
    type Goal: Message + Clone + 'static;
    /// The result the server answers with.
    type Result: Message + Clone + 'static;
    /// The feedback the server publishes while it works.
    type Feedback: Message + 'static;

    /// The name `ros2_client` creates this action's services and topics with.
    fn action_type_name() -> ActionTypeName {
        ActionTypeName::new(Self::PACKAGE, Self::NAME)
    }
}

/// Implements [`RosType`] and [`Message`] for message structs of one package:
/// `ros_type!("std_msgs"; Header, ...)`, each named as its Rust struct.
macro_rules! ros_type {
    ($package:literal; $($ty:ident),+ $(,)?) => {
        $(
            impl $crate::msgs::RosType for $ty {
                const PACKAGE: &'static str = $package;
                const NAME: &'static str = stringify!($ty);
            }
            impl ::ros2_client::Message for $ty {}
        )+
    };
}
pub(crate) use ros_type;

/// Serde for fixed-size arrays longer than serde's own limit of 32 elements
/// (the `float64[36]` covariances): written as a tuple, i.e. the bare elements with no
/// count, exactly as serde writes `[T; N]` for `N <= 32` and as CDR wants a `T[N]`.
pub(crate) mod big_array {
    use std::fmt;
    use std::marker::PhantomData;

    use serde::de::{Deserialize, Deserializer, Error, SeqAccess, Visitor};
    use serde::ser::{Serialize, SerializeTuple, Serializer};

    /// Serializes `array` as an `N`-tuple.
    pub fn serialize<S, T, const N: usize>(array: &[T; N], serializer: S) -> Result<S::Ok, S::Error>
    where
        S: Serializer,
        T: Serialize,
    {
        let mut tuple = serializer.serialize_tuple(N)?;
        for element in array {
            tuple.serialize_element(element)?;
        }
        tuple.end()
    }

    /// Deserializes an `N`-tuple into an array.
    pub fn deserialize<'de, D, T, const N: usize>(deserializer: D) -> Result<[T; N], D::Error>
    where
        D: Deserializer<'de>,
        T: Deserialize<'de> + Copy + Default,
    {
        struct ArrayVisitor<T, const N: usize>(PhantomData<T>);

        impl<'de, T, const N: usize> Visitor<'de> for ArrayVisitor<T, N>
        where
            T: Deserialize<'de> + Copy + Default,
        {
            type Value = [T; N];

            fn expecting(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(formatter, "an array of {N} elements")
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
                let mut array = [T::default(); N];
                for (i, slot) in array.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| A::Error::invalid_length(i, &self))?;
                }
                Ok(array)
            }
        }

        deserializer.deserialize_tuple(N, ArrayVisitor::<T, N>(PhantomData))
    }
}
