//! The two unit systems of scenario files and the conversion of scenario
//! values to the engine's SI units.

use tether_core::units::{FOOT_M, POUND_FORCE_N, SLUG_KG, STANDARD_GRAVITY_M_S2};

/// The unit system a scenario file's values are written in (`units = "si"`
/// or `units = "us"`).
///
/// US customary units: lengths ft, forces lbf, masses slug, speeds ft/s,
/// areas ft², densities slug/ft³, line weight lbf/ft. Times are seconds in
/// both systems.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Units {
    /// SI: m, kg, N, s.
    Si,
    /// US customary: ft, slug, lbf, s.
    Us,
}

impl Units {
    /// Parses the value of the `units` key (`"si"` or `"us"`).
    pub fn parse(text: &str) -> Option<Units> {
        match text {
            "si" => Some(Units::Si),
            "us" => Some(Units::Us),
            _ => None,
        }
    }

    /// The value of the `units` key for this system.
    pub fn as_str(self) -> &'static str {
        match self {
            Units::Si => "si",
            Units::Us => "us",
        }
    }
}

/// The physical quantity of a scenario value: decides its unit and its
/// conversion to SI.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Quantity {
    /// A pure number.
    Dimensionless,
    /// s in both systems.
    Time,
    /// Hz in both systems.
    Frequency,
    /// m / ft.
    Length,
    /// m² / ft².
    Area,
    /// m/s / ft/s.
    Speed,
    /// m/s² / ft/s².
    Acceleration,
    /// kg / slug.
    Mass,
    /// N / lbf (also weights and EA).
    Force,
    /// kg/m³ / slug/ft³.
    Density,
    /// kg/m / slug/ft.
    LinearDensity,
    /// N/m / lbf/ft (line weight, and R1 of the line-out law).
    ForcePerLength,
    /// N·s / lbf·s (damping coefficient ηA).
    ForceTime,
    /// N/(m/s)² / lbf/(ft/s)² (R1 of the line-out-rate law).
    ForcePerSpeedSquared,
    /// N·m / lbf·ft (the retrieval drive torque).
    Torque,
    /// N·m² / lbf·ft² (bending stiffness EI).
    BendingStiffness,
    /// A in both systems (the electrodynamic current).
    Current,
    /// T in both systems (the magnetic field).
    MagneticField,
    /// kg·m² / slug·ft² (a rigid body's inertia).
    MomentOfInertia,
    /// rad/s in both systems (a rigid body's angular velocity).
    AngularRate,
    /// Degrees in both systems (attitude and angle-of-attack tables; the
    /// engine takes radians: see the reader).
    AngleDeg,
    /// Ω in both systems (the electrodynamic tether's circuit).
    Resistance,
    /// V in both systems (the plasma contactors' voltage drop).
    Voltage,
    /// A·m² in both systems (a magnetic dipole moment).
    MagneticMoment,
}

impl Quantity {
    /// The factor that converts a value in `units` to SI.
    pub(crate) fn to_si(self, units: Units) -> f64 {
        if units == Units::Si {
            return 1.0;
        }
        match self {
            Quantity::Dimensionless
            | Quantity::Time
            | Quantity::Frequency
            | Quantity::Current
            | Quantity::MagneticField
            | Quantity::AngularRate
            | Quantity::AngleDeg
            | Quantity::Resistance
            | Quantity::Voltage
            | Quantity::MagneticMoment => 1.0,
            Quantity::MomentOfInertia => SLUG_KG * FOOT_M * FOOT_M,
            Quantity::Length | Quantity::Speed | Quantity::Acceleration => FOOT_M,
            Quantity::Area => FOOT_M * FOOT_M,
            Quantity::Mass => SLUG_KG,
            Quantity::Force | Quantity::ForceTime => POUND_FORCE_N,
            Quantity::Density => SLUG_KG / (FOOT_M * FOOT_M * FOOT_M),
            Quantity::LinearDensity => SLUG_KG / FOOT_M,
            Quantity::ForcePerLength => POUND_FORCE_N / FOOT_M,
            Quantity::ForcePerSpeedSquared => POUND_FORCE_N / (FOOT_M * FOOT_M),
            Quantity::Torque => POUND_FORCE_N * FOOT_M,
            Quantity::BendingStiffness => POUND_FORCE_N * FOOT_M * FOOT_M,
        }
    }

    /// The unit's symbol in `units` (empty for pure numbers).
    pub(crate) fn unit(self, units: Units) -> &'static str {
        let (si, us) = match self {
            Quantity::Dimensionless => ("", ""),
            Quantity::Time => ("s", "s"),
            Quantity::Frequency => ("Hz", "Hz"),
            Quantity::Length => ("m", "ft"),
            Quantity::Area => ("m^2", "ft^2"),
            Quantity::Speed => ("m/s", "ft/s"),
            Quantity::Acceleration => ("m/s^2", "ft/s^2"),
            Quantity::Mass => ("kg", "slug"),
            Quantity::Force => ("N", "lbf"),
            Quantity::Density => ("kg/m^3", "slug/ft^3"),
            Quantity::LinearDensity => ("kg/m", "slug/ft"),
            Quantity::ForcePerLength => ("N/m", "lbf/ft"),
            Quantity::ForceTime => ("N s", "lbf s"),
            Quantity::ForcePerSpeedSquared => ("N/(m/s)^2", "lbf/(ft/s)^2"),
            Quantity::Torque => ("N m", "lbf ft"),
            Quantity::BendingStiffness => ("N m^2", "lbf ft^2"),
            Quantity::Current => ("A", "A"),
            Quantity::MagneticField => ("T", "T"),
            Quantity::MomentOfInertia => ("kg m^2", "slug ft^2"),
            Quantity::AngularRate => ("rad/s", "rad/s"),
            Quantity::AngleDeg => ("deg", "deg"),
            Quantity::Resistance => ("ohm", "ohm"),
            Quantity::Voltage => ("V", "V"),
            Quantity::MagneticMoment => ("A m^2", "A m^2"),
        };
        match units {
            Units::Si => si,
            Units::Us => us,
        }
    }
}

/// Mass, kg, of a weight given in newtons, at standard gravity (weights in
/// scenario files are converted with standard gravity whatever
/// `environment.gravity` says).
pub(crate) fn mass_from_weight_n(weight_n: f64) -> f64 {
    weight_n / STANDARD_GRAVITY_M_S2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn us_factors() {
        assert_eq!(Quantity::Length.to_si(Units::Us), 0.3048);
        assert_eq!(Quantity::Force.to_si(Units::Us), 4.448_221_615_260_5);
        assert!((Quantity::Mass.to_si(Units::Us) - 14.593_902_937_206_364).abs() < 1e-12);
        assert_eq!(Quantity::Time.to_si(Units::Us), 1.0);
        assert_eq!(Quantity::Length.to_si(Units::Si), 1.0);
        // 1 lbf/(ft/s)^2 = 47.880 N s^2/m^2.
        let r1 = Quantity::ForcePerSpeedSquared.to_si(Units::Us);
        assert!((r1 - 47.880_258_980_335_84).abs() < 1e-9, "{r1}");
        assert_eq!(Quantity::Force.unit(Units::Us), "lbf");
        // 1 lbf ft = 1.3558 N m; amperes and teslas are the same in both.
        let torque = Quantity::Torque.to_si(Units::Us);
        assert!((torque - 1.355_817_948_331_400_4).abs() < 1e-12, "{torque}");
        assert_eq!(Quantity::Current.to_si(Units::Us), 1.0);
        assert_eq!(Quantity::MagneticField.unit(Units::Us), "T");
        assert_eq!(Units::parse("us"), Some(Units::Us));
        assert_eq!(Units::parse("US"), None);
    }
}
