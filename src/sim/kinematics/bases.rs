//! [`Kinematics`]: which base the robot has, with its limits, as a config, a scenario file's
//! `[robot] kinematics` and a checkpoint name it.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

/// The robot's base and its limits (docs/kinematics.md). A resource of the crowd world.
///
/// TOML: `kinematics = { model = "unicycle", v_max = 1.0 }`; omitted limits take the defaults.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum Kinematics {
    /// The paper's MPE point mass (docs/reference-mode.md §1–§2).
    #[default]
    Holonomic,
    /// Forward speed v and turn rate ω, each bounded and acceleration-limited.
    Unicycle(UnicycleLimits),
    /// Two wheels `wheel_base` apart, each speed bounded and acceleration-limited.
    DiffDrive(DiffDriveLimits),
}

/// Limits of a unicycle base, in the paper's units (its world is half-scale: lengths and
/// speeds × 0.5, angles and time unscaled, docs/scenario-files.md "Recorded crowds").
///
/// Defaults: Clearpath Jackal's velocity controller (`jackal/jackal`,
/// `jackal_control/config/control.yaml`: 2.0 m/s, 20 m/s², 4.0 rad/s, 25 rad/s²) at scale 0.5.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UnicycleLimits {
    /// Largest forward speed, m/s (> 0).
    pub v_max: f64,
    /// Largest turn rate, rad/s (> 0).
    pub w_max: f64,
    /// Largest change of speed, m/s² (> 0).
    pub a_max: f64,
    /// Largest change of turn rate, rad/s² (> 0).
    pub alpha_max: f64,
    /// Whether the base may drive backwards (down to −v_max); otherwise v ≥ 0.
    pub reverse: bool,
}

impl Default for UnicycleLimits {
    fn default() -> Self {
        Self {
            v_max: 1.0,
            w_max: 4.0,
            a_max: 10.0,
            alpha_max: 25.0,
            reverse: false,
        }
    }
}

/// Limits of a differential-drive base, in the paper's units (as [`UnicycleLimits`]).
///
/// Defaults: the Jackal at scale 0.5: its track 0.376 m (`jackal_description`) → 0.188, its
/// 2.0 m/s and 20 m/s² as each wheel's bound → 1.0 and 10.0.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DiffDriveLimits {
    /// Distance between the wheels, m (> 0).
    pub wheel_base: f64,
    /// Largest wheel (ground) speed, m/s (> 0).
    pub wheel_speed_max: f64,
    /// Largest change of a wheel's speed, m/s² (> 0).
    pub wheel_accel_max: f64,
}

impl Default for DiffDriveLimits {
    fn default() -> Self {
        Self {
            wheel_base: 0.188,
            wheel_speed_max: 1.0,
            wheel_accel_max: 10.0,
        }
    }
}

/// The model of a [`Kinematics`] without its limits: what a checkpoint records and a sweep
/// compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum KinematicsKind {
    /// [`Kinematics::Holonomic`].
    Holonomic,
    /// [`Kinematics::Unicycle`].
    Unicycle,
    /// [`Kinematics::DiffDrive`].
    DiffDrive,
}

impl KinematicsKind {
    /// Every kind, in flag order.
    pub const ALL: [Self; 3] = [Self::Holonomic, Self::Unicycle, Self::DiffDrive];

    /// `holonomic`, `unicycle`, `diff_drive` (the TOML `model`, the `--kinematics` value).
    pub fn name(self) -> &'static str {
        match self {
            Self::Holonomic => "holonomic",
            Self::Unicycle => "unicycle",
            Self::DiffDrive => "diff_drive",
        }
    }

    /// The kind named `name` ([`KinematicsKind::name`]).
    ///
    /// # Errors
    /// An unknown name: one line listing the known ones.
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| {
                format!(
                    "unknown kinematics '{name}'; use one of {}",
                    Self::ALL.map(Self::name).join(", ")
                )
            })
    }

    /// This kind with its default limits.
    pub fn with_defaults(self) -> Kinematics {
        match self {
            Self::Holonomic => Kinematics::Holonomic,
            Self::Unicycle => Kinematics::Unicycle(UnicycleLimits::default()),
            Self::DiffDrive => Kinematics::DiffDrive(DiffDriveLimits::default()),
        }
    }
}

impl std::fmt::Display for KinematicsKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Kinematics {
    /// The model without its limits.
    pub fn kind(&self) -> KinematicsKind {
        match self {
            Self::Holonomic => KinematicsKind::Holonomic,
            Self::Unicycle(_) => KinematicsKind::Unicycle,
            Self::DiffDrive(_) => KinematicsKind::DiffDrive,
        }
    }

    /// Whether this is the paper's point mass.
    pub fn is_holonomic(&self) -> bool {
        matches!(self, Self::Holonomic)
    }

    /// Checks the limits.
    ///
    /// # Errors
    /// A one-line reason naming the bad value and the fix.
    pub fn check(&self) -> Result<(), String> {
        let positive = |name: &str, x: f64, unit: &str| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(format!(
                    "{name} = {x} must be a finite value > 0 {unit} (omit it for the default)"
                ))
            }
        };
        match self {
            Self::Holonomic => Ok(()),
            Self::Unicycle(u) => {
                positive("v_max", u.v_max, "m/s")?;
                positive("w_max", u.w_max, "rad/s")?;
                positive("a_max", u.a_max, "m/s²")?;
                positive("alpha_max", u.alpha_max, "rad/s²")
            }
            Self::DiffDrive(d) => {
                positive("wheel_base", d.wheel_base, "m")?;
                positive("wheel_speed_max", d.wheel_speed_max, "m/s")?;
                positive("wheel_accel_max", d.wheel_accel_max, "m/s²")
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_names_the_model_and_keeps_the_defaults() {
        #[derive(Deserialize)]
        struct T {
            kinematics: Kinematics,
        }
        let t: T = toml::from_str("kinematics = { model = \"unicycle\", v_max = 0.5 }").unwrap();
        assert_eq!(
            t.kinematics,
            Kinematics::Unicycle(UnicycleLimits {
                v_max: 0.5,
                ..UnicycleLimits::default()
            })
        );
        let t: T = toml::from_str("kinematics = { model = \"diff_drive\" }").unwrap();
        assert_eq!(t.kinematics, KinematicsKind::DiffDrive.with_defaults());
        let t: T = toml::from_str("kinematics = { model = \"holonomic\" }").unwrap();
        assert!(t.kinematics.is_holonomic());
        let e = toml::from_str::<T>("kinematics = { model = \"unicycle\", vmax = 1.0 }")
            .err()
            .unwrap();
        assert!(e.to_string().contains("vmax"), "{e}");
    }

    #[test]
    fn non_positive_limits_are_one_line_naming_the_value() {
        let bad = [
            Kinematics::Unicycle(UnicycleLimits {
                v_max: 0.0,
                ..Default::default()
            }),
            Kinematics::Unicycle(UnicycleLimits {
                w_max: -1.0,
                ..Default::default()
            }),
            Kinematics::Unicycle(UnicycleLimits {
                a_max: f64::NAN,
                ..Default::default()
            }),
            Kinematics::Unicycle(UnicycleLimits {
                alpha_max: 0.0,
                ..Default::default()
            }),
            Kinematics::DiffDrive(DiffDriveLimits {
                wheel_base: 0.0,
                ..Default::default()
            }),
            Kinematics::DiffDrive(DiffDriveLimits {
                wheel_speed_max: -0.1,
                ..Default::default()
            }),
            Kinematics::DiffDrive(DiffDriveLimits {
                wheel_accel_max: f64::INFINITY,
                ..Default::default()
            }),
        ];
        let names = [
            "v_max",
            "w_max",
            "a_max",
            "alpha_max",
            "wheel_base",
            "wheel_speed_max",
            "wheel_accel_max",
        ];
        for (k, name) in bad.iter().zip(names) {
            let e = k.check().unwrap_err();
            assert!(e.starts_with(name) && !e.contains('\n'), "{e}");
        }
        for kind in KinematicsKind::ALL {
            assert!(kind.with_defaults().check().is_ok());
            assert_eq!(KinematicsKind::from_name(kind.name()), Ok(kind));
        }
        assert!(
            KinematicsKind::from_name("tank")
                .unwrap_err()
                .contains("unicycle")
        );
    }
}
