//! Numbers for people: the unit of each kind of quantity in SI and US
//! customary units, the conversion between them and the 6-significant-digit
//! form used in tables, scene labels and messages.

use tether_core::units::{FOOT_M, POUND_FORCE_N, SLUG_KG};

/// What a table value measures: decides its SI and US units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dim {
    /// A pure number (no unit).
    None,
    /// An integer count (no unit).
    Count,
    /// s.
    Time,
    /// m / ft.
    Length,
    /// m/s / ft/s.
    Speed,
    /// kg / slug.
    Mass,
    /// N / lbf.
    Force,
    /// N/m / lbf/ft.
    Stiffness,
    /// kg/m / slug/ft.
    LinearDensity,
    /// Multiples of standard gravity.
    Gravities,
    /// rad/s.
    AngularRate,
    /// kg/m³ / slug/ft³.
    Density,
    /// Pa / lbf/ft².
    Pressure,
    /// K / °R.
    Temperature,
}

impl Dim {
    /// SI unit symbol.
    pub fn si_unit(self) -> &'static str {
        match self {
            Dim::None | Dim::Count => "",
            Dim::Time => "s",
            Dim::Length => "m",
            Dim::Speed => "m/s",
            Dim::Mass => "kg",
            Dim::Force => "N",
            Dim::Stiffness => "N/m",
            Dim::LinearDensity => "kg/m",
            Dim::Gravities => "g",
            Dim::AngularRate => "rad/s",
            Dim::Density => "kg/m^3",
            Dim::Pressure => "Pa",
            Dim::Temperature => "K",
        }
    }

    /// US customary unit symbol.
    pub fn us_unit(self) -> &'static str {
        match self {
            Dim::Length => "ft",
            Dim::Speed => "ft/s",
            Dim::Mass => "slug",
            Dim::Force => "lbf",
            Dim::Stiffness => "lbf/ft",
            Dim::LinearDensity => "slug/ft",
            Dim::Density => "slug/ft^3",
            Dim::Pressure => "lbf/ft^2",
            Dim::Temperature => "degR",
            other => other.si_unit(),
        }
    }

    /// Converts an SI value to US customary units.
    pub fn to_us(self, si: f64) -> f64 {
        match self {
            Dim::Length | Dim::Speed => si / FOOT_M,
            Dim::Mass => si / SLUG_KG,
            Dim::Force => si / POUND_FORCE_N,
            Dim::Stiffness => si * FOOT_M / POUND_FORCE_N,
            Dim::LinearDensity => si * FOOT_M / SLUG_KG,
            Dim::Density => si * FOOT_M.powi(3) / SLUG_KG,
            Dim::Pressure => si * FOOT_M.powi(2) / POUND_FORCE_N,
            Dim::Temperature => si * 1.8,
            _ => si,
        }
    }
}

/// Formats a number for a table: integers of [`Dim::Count`] as such, other
/// values with 6 significant digits (exponent form outside 1e-4..1e9),
/// trailing zeros trimmed; `—` for a missing or non-finite value.
pub fn format_number(x: Option<f64>, dim: Dim) -> String {
    let Some(x) = x.filter(|x| x.is_finite()) else {
        return "—".to_string();
    };
    if dim == Dim::Count {
        return format!("{}", x.round() as i64);
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let a = x.abs();
    if !(1e-4..1e9).contains(&a) {
        return format!("{x:.5e}");
    }
    let digits = (5 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers() {
        assert_eq!(format_number(None, Dim::Time), "—");
        assert_eq!(format_number(Some(f64::NAN), Dim::Time), "—");
        assert_eq!(format_number(Some(45.0), Dim::Time), "45");
        assert_eq!(format_number(Some(1234.5678), Dim::Force), "1234.57");
        assert_eq!(format_number(Some(0.0123456789), Dim::Force), "0.0123457");
        assert_eq!(format_number(Some(2.5e12), Dim::Force), "2.50000e12");
        assert_eq!(format_number(Some(1234.0), Dim::Count), "1234");
        assert_eq!(format_number(Some(0.0), Dim::Speed), "0");
    }

    #[test]
    fn us_conversions() {
        assert!((Dim::Length.to_us(0.3048) - 1.0).abs() < 1e-12);
        assert!((Dim::Force.to_us(POUND_FORCE_N) - 1.0).abs() < 1e-12);
        assert!((Dim::Mass.to_us(SLUG_KG) - 1.0).abs() < 1e-12);
        assert!((Dim::Temperature.to_us(288.15) - 518.67).abs() < 1e-9);
        assert!((Dim::Density.to_us(1.225) - 0.0023769).abs() < 1e-6);
        assert!((Dim::Pressure.to_us(101_325.0) - 2116.22).abs() < 0.01);
    }
}
