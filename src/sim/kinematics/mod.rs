//! The robot's base: how its action moves it (docs/kinematics.md).
//!
//! - [`Kinematics::Holonomic`] (the default) is the paper's MPE point mass: the action is a
//!   force, integrated by explicit Euler with every other body (`physics::integrate`);
//!   nothing here runs, so the reference stays bit-identical.
//! - [`Kinematics::Unicycle`] and [`Kinematics::DiffDrive`] are velocity-controlled bases:
//!   the 5-d action becomes a commanded (v, ω) or wheel-speed pair ([`command`]), limited by
//!   the acceleration bounds, and the pose moves along the exact arc of that constant (v, ω)
//!   over dt ([`arc`]). The soft contact force does not push such a base; pedestrians are
//!   pushed by it as before ([`drive`]).

pub mod arc;
mod bases;
pub mod command;
pub mod drive;

pub use crate::sim::components::{BaseCommand, BaseState};
pub use arc::{arc_step, wrap_angle};
pub use bases::{
    ACCEL_MAX, DiffDriveLimits, Kinematics, KinematicsKind, SPEED_MAX, TURN_RATE_MAX,
    UnicycleLimits, WHEEL_BASE_RANGE,
};
pub use command::{
    BaseVelocity, base_command, base_target, limit_base, limit_rate, native_for_target,
};
pub use drive::{drive_robot_base, face_goal, mount_base};
