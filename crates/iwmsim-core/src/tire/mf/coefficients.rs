//! The Magic Formula's property-file keys: one table of every key the model reads, with the
//! section it belongs to, its physical dimension (for the file's `[UNITS]`) and the value the MF
//! documentation gives it when a file leaves it out (0, or 1 for a scaling factor).
//!
//! The fields of [`MfCoefficients`] carry the property file's own names (`PCX1`, `LMUX`, …), so
//! that the equations in [`super::eval`] read as the MF-Tyre documentation and Pacejka's book
//! write them, and so that a sweep names a coefficient as the file does (`tire.mf.LMUX`).

use serde::{Deserialize, Serialize};

/// The physical dimension of a property-file value, which decides how the file's `[UNITS]`
/// convert it to SI.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// A pure number (every Magic Formula coefficient and scaling factor).
    None,
    /// A length \[m\].
    Length,
    /// A force \[N\].
    Force,
    /// An angle \[rad\].
    Angle,
    /// A speed \[m/s\].
    Speed,
    /// A pressure \[Pa\].
    Pressure,
    /// A mass \[kg\].
    Mass,
    /// A moment of inertia \[kg·m²\].
    Inertia,
    /// An acceleration \[m/s²\].
    Acceleration,
    /// A translational stiffness \[N/m\].
    Stiffness,
    /// A translational damping \[N·s/m\].
    Damping,
    /// A rotational stiffness \[N·m/rad\].
    RotationalStiffness,
    /// A frequency \[1/s\].
    Frequency,
}

impl Dimension {
    /// The SI unit, as the run summary prints it.
    pub fn si_unit(self) -> &'static str {
        match self {
            Dimension::None => "-",
            Dimension::Length => "m",
            Dimension::Force => "N",
            Dimension::Angle => "rad",
            Dimension::Speed => "m/s",
            Dimension::Pressure => "Pa",
            Dimension::Mass => "kg",
            Dimension::Inertia => "kg*m^2",
            Dimension::Acceleration => "m/s^2",
            Dimension::Stiffness => "N/m",
            Dimension::Damping => "N*s/m",
            Dimension::RotationalStiffness => "N*m/rad",
            Dimension::Frequency => "1/s",
        }
    }
}

/// One key of the table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MfKey {
    /// The key as a property file writes it (`PCX1`).
    pub name: &'static str,
    /// The section it belongs to, without brackets (`LONGITUDINAL_COEFFICIENTS`).
    pub section: &'static str,
    /// Its dimension.
    pub dimension: Dimension,
    /// The value a file that leaves it out gets (SI).
    pub default: f64,
}

macro_rules! mf_table {
    ($( $section:literal { $( $name:ident : $dim:ident = $default:expr ),* $(,)? } )*) => {
        /// Every value of a Magic Formula property file the model reads, in SI, by the file's
        /// names. [`Default`] gives each key the value of [`MF_KEYS`].
        #[allow(non_snake_case)]
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct MfCoefficients {
            $( $(
                #[doc = concat!("`", stringify!($name), "` of `[", $section, "]`.")]
                pub $name: f64,
            )* )*
        }

        impl Default for MfCoefficients {
            fn default() -> Self {
                Self { $( $( $name: $default, )* )* }
            }
        }

        /// The table of keys: section, dimension and default of each.
        pub const MF_KEYS: &[MfKey] = &[
            $( $( MfKey { name: stringify!($name), section: $section, dimension: Dimension::$dim, default: $default }, )* )*
        ];

        impl MfCoefficients {
            /// The value of the key `name` (a property-file name, upper case).
            pub fn get(&self, name: &str) -> Option<f64> {
                match name {
                    $( $( stringify!($name) => Some(self.$name), )* )*
                    _ => None,
                }
            }

            /// Sets the key `name`; `false` if the table has no such key.
            pub fn set(&mut self, name: &str, value: f64) -> bool {
                match name {
                    $( $( stringify!($name) => { self.$name = value; true } )* )*
                    _ => false,
                }
            }
        }
    };
}

const INF: f64 = f64::INFINITY;

mf_table! {
    "MODEL" {
        FITTYP: None = 61.0,
        LONGVL: Speed = 16.7,
        VXLOW: Speed = 1.0,
    }
    "DIMENSION" {
        UNLOADED_RADIUS: Length = 0.0,
        WIDTH: Length = 0.0,
        ASPECT_RATIO: None = 0.0,
        RIM_RADIUS: Length = 0.0,
        RIM_WIDTH: Length = 0.0,
    }
    "OPERATING_CONDITIONS" {
        INFLPRES: Pressure = 0.0,
        NOMPRES: Pressure = 0.0,
    }
    "INERTIA" {
        MASS: Mass = 0.0,
        IXX: Inertia = 0.0,
        IYY: Inertia = 0.0,
        BELT_MASS: Mass = 0.0,
        BELT_IXX: Inertia = 0.0,
        BELT_IYY: Inertia = 0.0,
        GRAVITY: Acceleration = -9.81,
    }
    "VERTICAL" {
        FNOMIN: Force = 0.0,
        VERTICAL_STIFFNESS: Stiffness = 0.0,
        VERTICAL_DAMPING: Damping = 0.0,
        MC_CONTOUR_A: None = 0.0,
        MC_CONTOUR_B: None = 0.0,
        BREFF: None = 0.0,
        DREFF: None = 0.0,
        FREFF: None = 0.0,
        Q_RE0: None = 1.0,
        Q_V1: None = 0.0,
        Q_V2: None = 0.0,
        Q_FZ1: None = 0.0,
        Q_FZ2: None = 0.0,
        Q_FZ3: None = 0.0,
        Q_FCX: None = 0.0,
        Q_FCY: None = 0.0,
        Q_FCY2: None = 0.0,
        Q_CAM: None = 0.0,
        Q_CAM1: None = 0.0,
        Q_CAM2: None = 0.0,
        Q_CAM3: None = 0.0,
        Q_FYS1: None = 0.0,
        Q_FYS2: None = 0.0,
        Q_FYS3: None = 0.0,
        PFZ1: None = 0.0,
        BOTTOM_OFFST: Length = 0.0,
        BOTTOM_STIFF: Stiffness = 0.0,
    }
    "STRUCTURAL" {
        LONGITUDINAL_STIFFNESS: Stiffness = 0.0,
        LATERAL_STIFFNESS: Stiffness = 0.0,
        YAW_STIFFNESS: RotationalStiffness = 0.0,
        FREQ_LONG: Frequency = 0.0,
        FREQ_LAT: Frequency = 0.0,
        FREQ_YAW: Frequency = 0.0,
        FREQ_WINDUP: Frequency = 0.0,
        DAMP_LONG: None = 0.0,
        DAMP_LAT: None = 0.0,
        DAMP_YAW: None = 0.0,
        DAMP_WINDUP: None = 0.0,
        DAMP_RESIDUAL: Damping = 0.0,
        DAMP_VLOW: Damping = 0.0,
        Q_BVX: None = 0.0,
        Q_BVT: None = 0.0,
        PCFX1: None = 0.0,
        PCFX2: None = 0.0,
        PCFX3: None = 0.0,
        PCFY1: None = 0.0,
        PCFY2: None = 0.0,
        PCFY3: None = 0.0,
        PCMZ1: None = 0.0,
    }
    "LONG_SLIP_RANGE" {
        KPUMIN: None = -INF,
        KPUMAX: None = INF,
    }
    "SLIP_ANGLE_RANGE" {
        ALPMIN: Angle = -INF,
        ALPMAX: Angle = INF,
    }
    "INCLINATION_ANGLE_RANGE" {
        CAMMIN: Angle = -INF,
        CAMMAX: Angle = INF,
    }
    "VERTICAL_FORCE_RANGE" {
        FZMIN: Force = 0.0,
        FZMAX: Force = INF,
    }
    "INFLATION_PRESSURE_RANGE" {
        PRESMIN: Pressure = 0.0,
        PRESMAX: Pressure = INF,
    }
    "SCALING_COEFFICIENTS" {
        LFZO: None = 1.0,
        LCX: None = 1.0,
        LMUX: None = 1.0,
        LEX: None = 1.0,
        LKX: None = 1.0,
        LHX: None = 1.0,
        LVX: None = 1.0,
        LGAX: None = 1.0,
        LCY: None = 1.0,
        LMUY: None = 1.0,
        LEY: None = 1.0,
        LKY: None = 1.0,
        LKYC: None = 1.0,
        LKZC: None = 1.0,
        LHY: None = 1.0,
        LVY: None = 1.0,
        LGAY: None = 1.0,
        LTR: None = 1.0,
        LRES: None = 1.0,
        LGAZ: None = 1.0,
        LXAL: None = 1.0,
        LYKA: None = 1.0,
        LVYKA: None = 1.0,
        LS: None = 1.0,
        LSGKP: None = 1.0,
        LSGAL: None = 1.0,
        LGYR: None = 1.0,
        LMX: None = 1.0,
        LVMX: None = 1.0,
        LMY: None = 1.0,
        LMP: None = 1.0,
        LMUV: None = 0.0,
    }
    "LONGITUDINAL_COEFFICIENTS" {
        PCX1: None = 0.0,
        PDX1: None = 0.0,
        PDX2: None = 0.0,
        PDX3: None = 0.0,
        PEX1: None = 0.0,
        PEX2: None = 0.0,
        PEX3: None = 0.0,
        PEX4: None = 0.0,
        PKX1: None = 0.0,
        PKX2: None = 0.0,
        PKX3: None = 0.0,
        PHX1: None = 0.0,
        PHX2: None = 0.0,
        PVX1: None = 0.0,
        PVX2: None = 0.0,
        PPX1: None = 0.0,
        PPX2: None = 0.0,
        PPX3: None = 0.0,
        PPX4: None = 0.0,
        RBX1: None = 0.0,
        RBX2: None = 0.0,
        RBX3: None = 0.0,
        RCX1: None = 0.0,
        REX1: None = 0.0,
        REX2: None = 0.0,
        RHX1: None = 0.0,
        PTX1: None = 0.0,
        PTX2: None = 0.0,
        PTX3: None = 0.0,
    }
    "OVERTURNING_COEFFICIENTS" {
        QSX1: None = 0.0,
        QSX2: None = 0.0,
        QSX3: None = 0.0,
        QSX4: None = 0.0,
        QSX5: None = 0.0,
        QSX6: None = 0.0,
        QSX7: None = 0.0,
        QSX8: None = 0.0,
        QSX9: None = 0.0,
        QSX10: None = 0.0,
        QSX11: None = 0.0,
        QSX12: None = 0.0,
        QSX13: None = 0.0,
        QSX14: None = 0.0,
        PPMX1: None = 0.0,
    }
    "LATERAL_COEFFICIENTS" {
        PCY1: None = 0.0,
        PDY1: None = 0.0,
        PDY2: None = 0.0,
        PDY3: None = 0.0,
        PEY1: None = 0.0,
        PEY2: None = 0.0,
        PEY3: None = 0.0,
        PEY4: None = 0.0,
        PEY5: None = 0.0,
        PKY1: None = 0.0,
        PKY2: None = 0.0,
        PKY3: None = 0.0,
        PKY4: None = 2.0,
        PKY5: None = 0.0,
        PKY6: None = 0.0,
        PKY7: None = 0.0,
        PHY1: None = 0.0,
        PHY2: None = 0.0,
        PHY3: None = 0.0,
        PVY1: None = 0.0,
        PVY2: None = 0.0,
        PVY3: None = 0.0,
        PVY4: None = 0.0,
        PPY1: None = 0.0,
        PPY2: None = 0.0,
        PPY3: None = 0.0,
        PPY4: None = 0.0,
        PPY5: None = 0.0,
        RBY1: None = 0.0,
        RBY2: None = 0.0,
        RBY3: None = 0.0,
        RBY4: None = 0.0,
        RCY1: None = 0.0,
        REY1: None = 0.0,
        REY2: None = 0.0,
        RHY1: None = 0.0,
        RHY2: None = 0.0,
        RVY1: None = 0.0,
        RVY2: None = 0.0,
        RVY3: None = 0.0,
        RVY4: None = 0.0,
        RVY5: None = 0.0,
        RVY6: None = 0.0,
        PTY1: None = 0.0,
        PTY2: None = 0.0,
    }
    "ROLLING_COEFFICIENTS" {
        QSY1: None = 0.0,
        QSY2: None = 0.0,
        QSY3: None = 0.0,
        QSY4: None = 0.0,
        QSY5: None = 0.0,
        QSY6: None = 0.0,
        QSY7: None = 0.0,
        QSY8: None = 0.0,
    }
    "ALIGNING_COEFFICIENTS" {
        QBZ1: None = 0.0,
        QBZ2: None = 0.0,
        QBZ3: None = 0.0,
        QBZ4: None = 0.0,
        QBZ5: None = 0.0,
        QBZ9: None = 0.0,
        QBZ10: None = 0.0,
        QCZ1: None = 0.0,
        QDZ1: None = 0.0,
        QDZ2: None = 0.0,
        QDZ3: None = 0.0,
        QDZ4: None = 0.0,
        QDZ6: None = 0.0,
        QDZ7: None = 0.0,
        QDZ8: None = 0.0,
        QDZ9: None = 0.0,
        QDZ10: None = 0.0,
        QDZ11: None = 0.0,
        QEZ1: None = 0.0,
        QEZ2: None = 0.0,
        QEZ3: None = 0.0,
        QEZ4: None = 0.0,
        QEZ5: None = 0.0,
        QHZ1: None = 0.0,
        QHZ2: None = 0.0,
        QHZ3: None = 0.0,
        QHZ4: None = 0.0,
        PPZ1: None = 0.0,
        PPZ2: None = 0.0,
        SSZ1: None = 0.0,
        SSZ2: None = 0.0,
        SSZ3: None = 0.0,
        SSZ4: None = 0.0,
    }
}

/// Looks a key up in [`MF_KEYS`] by its property-file name (upper case).
pub fn mf_key(name: &str) -> Option<&'static MfKey> {
    MF_KEYS.iter().find(|k| k.name == name)
}

/// Keys a property file may carry that the model reads but does not use, each with the reason
/// (turn slip, the contact-patch and thermal models, and the file's bookkeeping). The reader
/// takes them without a warning.
pub const MF_IGNORED_SECTIONS: &[(&str, &str)] = &[
    ("MDI_HEADER", "the file's header"),
    ("SHAPE", "the enveloping contact's shape table"),
    ("CONTACT_PATCH", "the contact-patch model (iwmsim uses a point contact)"),
    ("TURNSLIP_COEFFICIENTS", "turn slip (out of scope: iwmsim's tyres do not spin about the vertical axis)"),
    ("TEMPERATURE_COEFFICIENTS", "the thermal model"),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Every key is in the table once, `get` and `set` reach each by its name, and the default
    /// of a scaling factor (section `SCALING_COEFFICIENTS`, apart from LMUV) is 1.
    #[test]
    fn every_key_is_reached_by_its_name_once() {
        let mut c = MfCoefficients::default();
        for (i, k) in MF_KEYS.iter().enumerate() {
            assert!(MF_KEYS[..i].iter().all(|o| o.name != k.name), "{} twice", k.name);
            assert_eq!(c.get(k.name).map(f64::to_bits), Some(k.default.to_bits()), "{}", k.name);
            assert!(c.set(k.name, 1234.5 + i as f64), "{}", k.name);
            assert_eq!(c.get(k.name), Some(1234.5 + i as f64), "{}", k.name);
            if k.section == "SCALING_COEFFICIENTS" && k.name != "LMUV" {
                assert_eq!(k.default, 1.0, "{}", k.name);
            }
        }
        assert!(!c.set("PCX9", 1.0));
        assert_eq!(c.get("pcx1"), None, "names are upper case");
        assert_eq!(mf_key("PKY4").map(|k| k.default), Some(2.0));
    }
}
