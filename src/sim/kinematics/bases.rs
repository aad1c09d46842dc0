//! [`Kinematics`]: which base the robot has, with its limits, as a config, a scenario file's
//! `[robot] kinematics` and a checkpoint name it.

use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

/// The robot's base and its limits (docs/kinematics.md). A resource of the crowd world.
///
/// TOML: `kinematics = { model = "unicycle", v_max = 1.0 }`; omitted limits take the defaults.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq, Serialize)]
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

    /// Checks the limits against their physical ranges ([`SPEED_MAX`], [`TURN_RATE_MAX`],
    /// [`ACCEL_MAX`], [`WHEEL_BASE_RANGE`]; docs/kinematics.md): beyond them the arithmetic of
    /// a step, or training, leaves the finite numbers.
    ///
    /// # Errors
    /// A one-line reason naming the bad value and the fix.
    pub fn check(&self) -> Result<(), String> {
        let within = |name: &str, x: f64, (lo, hi): (f64, f64), unit: &str| {
            if x.is_finite() && x > lo && x <= hi {
                Ok(())
            } else {
                Err(format!(
                    "{name} = {x} must lie in ({lo}, {hi}] {unit} (omit it for the default)"
                ))
            }
        };
        match self {
            Self::Holonomic => Ok(()),
            Self::Unicycle(u) => {
                within("v_max", u.v_max, (0.0, SPEED_MAX), "m/s")?;
                within("w_max", u.w_max, (0.0, TURN_RATE_MAX), "rad/s")?;
                within("a_max", u.a_max, (0.0, ACCEL_MAX), "m/s²")?;
                within("alpha_max", u.alpha_max, (0.0, ACCEL_MAX), "rad/s²")
            }
            Self::DiffDrive(d) => {
                let (lo, hi) = WHEEL_BASE_RANGE;
                if !(d.wheel_base.is_finite() && d.wheel_base >= lo && d.wheel_base <= hi) {
                    return Err(format!(
                        "wheel_base = {} must lie in [{lo}, {hi}] m (omit it for the default)",
                        d.wheel_base
                    ));
                }
                within(
                    "wheel_speed_max",
                    d.wheel_speed_max,
                    (0.0, SPEED_MAX),
                    "m/s",
                )?;
                within(
                    "wheel_accel_max",
                    d.wheel_accel_max,
                    (0.0, ACCEL_MAX),
                    "m/s²",
                )
            }
        }
    }
}

/// The largest speed limit (forward or wheel), m/s in the paper's half-scale world: 20 times
/// the Jackal's, far beyond any ground robot among people.
pub const SPEED_MAX: f64 = 20.0;
/// The largest turn-rate limit, rad/s.
pub const TURN_RATE_MAX: f64 = 100.0;
/// The largest acceleration limit (linear m/s², angular rad/s²).
pub const ACCEL_MAX: f64 = 1000.0;
/// The wheel base's range, m: below it ω = Δv / b leaves the finite numbers in one step.
pub const WHEEL_BASE_RANGE: (f64, f64) = (0.01, 10.0);

/// `kinematics = { model = …, … }` read with every key checked: a limit the model does not
/// have (or any limit of the holonomic robot, which has none) is an error, as in every table of
/// `throng.scenario/1`, never silently dropped.
impl<'de> Deserialize<'de> for Kinematics {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let mut table = toml::Table::deserialize(d)?;
        let model = match table.remove("model") {
            Some(toml::Value::String(m)) => m,
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "kinematics model must be a string (\"holonomic\", \"unicycle\" or \"diff_drive\"), got {other}"
                )));
            }
            None => {
                return Err(D::Error::custom(
                    "kinematics needs model = \"holonomic\", \"unicycle\" or \"diff_drive\"",
                ));
            }
        };
        let rest = toml::Value::Table(table);
        match model.as_str() {
            "holonomic" => match rest {
                toml::Value::Table(t) if t.is_empty() => Ok(Self::Holonomic),
                toml::Value::Table(t) => Err(D::Error::custom(format!(
                    "the holonomic robot takes no limits, but the table sets {}; remove them, or pick model = \"unicycle\" or \"diff_drive\"",
                    t.keys().map(String::as_str).collect::<Vec<_>>().join(", ")
                ))),
                _ => Err(D::Error::custom("kinematics must be a table")),
            },
            "unicycle" => UnicycleLimits::deserialize(rest)
                .map(Self::Unicycle)
                .map_err(|e| D::Error::custom(format!("unicycle kinematics: {}", e.message()))),
            "diff_drive" => DiffDriveLimits::deserialize(rest)
                .map(Self::DiffDrive)
                .map_err(|e| D::Error::custom(format!("diff_drive kinematics: {}", e.message()))),
            other => Err(D::Error::custom(format!(
                "unknown kinematics model '{}'; use \"holonomic\", \"unicycle\" or \"diff_drive\"",
                other.escape_debug()
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_of_a_kinematics_table_is_checked() {
        #[derive(Deserialize, Debug)]
        #[allow(dead_code)]
        struct T {
            kinematics: Kinematics,
        }
        let read =
            |s: &str| toml::from_str::<T>(&format!("kinematics = {s}")).map(|t| t.kinematics);
        assert_eq!(
            read("{ model = \"holonomic\" }").unwrap(),
            Kinematics::Holonomic
        );
        for (bad, needle) in [
            ("{ model = \"holonomic\", v_max = -1.0 }", "takes no limits"),
            (
                "{ model = \"unicycle\", bogus = \"x\" }",
                "unknown field `bogus`",
            ),
            (
                "{ model = \"diff_drive\", v_max = 1.0 }",
                "unknown field `v_max`",
            ),
            ("{ model = \"tank\" }", "unknown kinematics model 'tank'"),
            ("{ v_max = 1.0 }", "needs model"),
        ] {
            let e = read(bad).unwrap_err().to_string();
            assert!(e.contains(needle), "{bad}: {e}");
        }
        // extreme but finite limits are refused by the range check, not trained into NaN
        for k in [
            read("{ model = \"unicycle\", v_max = 1e308 }").unwrap(),
            read("{ model = \"diff_drive\", wheel_base = 5e-324 }").unwrap(),
            read("{ model = \"unicycle\", a_max = 1e9 }").unwrap(),
        ] {
            assert!(k.check().is_err(), "{k:?}");
        }
        assert!(
            read("{ model = \"unicycle\", v_max = 20.0 }")
                .unwrap()
                .check()
                .is_ok()
        );
    }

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
