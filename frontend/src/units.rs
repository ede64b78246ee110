//! Display formatting in the user's unit system. Values arrive in SI; only these
//! functions convert, so the metric/imperial switch changes every panel at once.

pub use homeward_planner::units::{KG_PER_LB, MPS_PER_MPH, M_PER_FT, M_PER_MILE};

/// The unit system chosen in the header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Units {
    #[default]
    Metric,
    Imperial,
}

impl Units {
    pub fn toggled(self) -> Self {
        match self {
            Units::Metric => Units::Imperial,
            Units::Imperial => Units::Metric,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Units::Metric => "metric",
            Units::Imperial => "imperial",
        }
    }

    /// Altitude unit label: what chart axes show.
    pub fn alt_unit(self) -> &'static str {
        match self {
            Units::Metric => "m",
            Units::Imperial => "ft",
        }
    }

    /// Horizontal speed unit label.
    pub fn speed_unit(self) -> &'static str {
        match self {
            Units::Metric => "m/s",
            Units::Imperial => "mph",
        }
    }

    /// An altitude in the display unit (a number, for charts).
    pub fn alt_value(self, alt_m: f64) -> f64 {
        match self {
            Units::Metric => alt_m,
            Units::Imperial => alt_m / M_PER_FT,
        }
    }

    /// A horizontal speed in the display unit (a number, for charts).
    pub fn speed_value(self, mps: f64) -> f64 {
        match self {
            Units::Metric => mps,
            Units::Imperial => mps / MPS_PER_MPH,
        }
    }
}

/// What an input field holds, for showing its SI value in the chosen units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Deg,
    /// Altitudes and short distances: m or ft.
    Length,
    /// Horizontal speeds: m/s or mph.
    Speed,
    /// Vertical speeds: m/s or ft/s.
    Rate,
    /// Masses: kg or lb.
    Mass,
    /// Areas: m² or ft².
    Area,
    /// The same in both systems, with this unit label.
    Plain(&'static str),
}

impl Quantity {
    /// SI units in one display unit, and the display unit's label.
    pub fn si_per_unit(self, units: Units) -> (f64, &'static str) {
        match (self, units) {
            (Quantity::Deg, _) => (1.0, "°"),
            (Quantity::Length, Units::Metric) => (1.0, "m"),
            (Quantity::Length, Units::Imperial) => (M_PER_FT, "ft"),
            (Quantity::Speed, Units::Metric) => (1.0, "m/s"),
            (Quantity::Speed, Units::Imperial) => (MPS_PER_MPH, "mph"),
            (Quantity::Rate, Units::Metric) => (1.0, "m/s"),
            (Quantity::Rate, Units::Imperial) => (M_PER_FT, "ft/s"),
            (Quantity::Mass, Units::Metric) => (1.0, "kg"),
            (Quantity::Mass, Units::Imperial) => (KG_PER_LB, "lb"),
            (Quantity::Area, Units::Metric) => (1.0, "m²"),
            (Quantity::Area, Units::Imperial) => (M_PER_FT * M_PER_FT, "ft²"),
            (Quantity::Plain(unit), _) => (1.0, unit),
        }
    }
}

/// Altitude to the nearest whole unit: "1600 m", "5249 ft".
pub fn altitude(alt_m: f64, units: Units) -> String {
    format!("{:.0} {}", units.alt_value(alt_m), units.alt_unit())
}

/// Horizontal speed with one decimal: "12.5 m/s", "28.0 mph".
pub fn speed(mps: f64, units: Units) -> String {
    format!("{:.1} {}", units.speed_value(mps), units.speed_unit())
}

/// Vertical rate, signed (up positive): "+5.0 m/s", "-16.4 ft/s".
pub fn vertical_rate(mps: f64, units: Units) -> String {
    match units {
        Units::Metric => format!("{mps:+.1} m/s"),
        Units::Imperial => format!("{:+.1} ft/s", mps / M_PER_FT),
    }
}

/// Ground distance: metres below 1 km then km; feet below a tenth of a mile then miles.
pub fn distance(m: f64, units: Units) -> String {
    match units {
        Units::Metric if m < 1000.0 => format!("{m:.0} m"),
        Units::Metric => format!("{:.2} km", m / 1000.0),
        Units::Imperial if m < 0.1 * M_PER_MILE => format!("{:.0} ft", m / M_PER_FT),
        Units::Imperial => format!("{:.2} mi", m / M_PER_MILE),
    }
}

/// A direction in whole degrees, 0–359: "270°".
pub fn degrees(deg: f64) -> String {
    format!("{:03.0}°", deg.rem_euclid(360.0).round() % 360.0)
}

/// Minutes and seconds of a duration: "12:05"; hours when long: "1:02:03".
pub fn duration(ms: i64) -> String {
    let s = ms.max(0) / 1000;
    let (h, m, s) = (s / 3600, (s / 60) % 60, s % 60);
    if h > 0 {
        format!("{h}:{m:02}:{s:02}")
    } else {
        format!("{m}:{s:02}")
    }
}

/// A position to copy into car navigation: decimal degrees to 1 m, "39.60821, -104.04140".
pub fn position(lat_deg: f64, lon_deg: f64) -> String {
    format!("{lat_deg:.5}, {lon_deg:.5}")
}

/// An RFC 5870 `geo:` link (opens the phone's maps app).
pub fn geo_uri(lat_deg: f64, lon_deg: f64) -> String {
    format!("geo:{lat_deg:.6},{lon_deg:.6}")
}

/// Time of day in UTC to the second: "13:52:07 UTC" (chase teams share one clock).
pub fn clock_utc(unix_ms: i64) -> String {
    clock_short(unix_ms) + " UTC"
}

/// "14:05:09": [`clock_utc`] without the zone, where a line is short (the alert banner).
pub fn clock_short(unix_ms: i64) -> String {
    let s = unix_ms.div_euclid(1000).rem_euclid(86_400);
    format!("{:02}:{:02}:{:02}", s / 3600, (s / 60) % 60, s % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thirty_kilometres_is_about_a_hundred_thousand_feet() {
        assert_eq!(altitude(30_480.0, Units::Imperial), "100000 ft");
        assert_eq!(altitude(30_480.0, Units::Metric), "30480 m");
    }

    #[test]
    fn the_thesis_airspeed_of_15_mph_reads_back_in_both_systems() {
        assert_eq!(speed(15.0 * MPS_PER_MPH, Units::Imperial), "15.0 mph");
        assert_eq!(speed(15.0 * MPS_PER_MPH, Units::Metric), "6.7 m/s");
    }

    #[test]
    fn the_thesis_free_fall_rate_of_160_57_ft_s_reads_as_a_signed_descent() {
        assert_eq!(
            vertical_rate(-160.57 * M_PER_FT, Units::Imperial),
            "-160.6 ft/s"
        );
        assert_eq!(vertical_rate(5.0, Units::Metric), "+5.0 m/s");
    }

    #[test]
    fn short_distances_use_the_small_unit_and_long_ones_the_large() {
        assert_eq!(distance(850.0, Units::Metric), "850 m");
        assert_eq!(distance(12_345.0, Units::Metric), "12.35 km");
        assert_eq!(distance(50.0 * M_PER_FT, Units::Imperial), "50 ft");
        assert_eq!(distance(10.0 * M_PER_MILE, Units::Imperial), "10.00 mi");
    }

    #[test]
    fn directions_wrap_into_a_compass_circle() {
        assert_eq!(degrees(-90.0), "270°");
        assert_eq!(degrees(359.7), "000°");
        assert_eq!(degrees(5.0), "005°");
    }

    #[test]
    fn durations_show_hours_only_when_needed() {
        assert_eq!(duration(725_000), "12:05");
        assert_eq!(duration(3_723_000), "1:02:03");
    }

    #[test]
    fn the_thesis_free_fall_example_reads_in_pounds_and_square_feet() {
        // 12 lb and 0.5 ft² (thesis free-fall example) are 5.443 kg and 0.04645 m².
        let (kg, lb) = Quantity::Mass.si_per_unit(Units::Imperial);
        assert_eq!(lb, "lb");
        assert!((12.0 * kg - 5.443).abs() < 1e-3);
        let (m2, ft2) = Quantity::Area.si_per_unit(Units::Imperial);
        assert_eq!(ft2, "ft²");
        assert!((0.5 * m2 - 0.046_452).abs() < 1e-6);
        assert_eq!(Quantity::Mass.si_per_unit(Units::Metric), (1.0, "kg"));
    }

    #[test]
    fn toggling_twice_returns_to_the_same_system() {
        assert_eq!(Units::Metric.toggled(), Units::Imperial);
        assert_eq!(Units::Metric.toggled().toggled(), Units::Metric);
    }

    #[test]
    fn positions_read_to_a_metre_and_link_as_geo_uris() {
        assert_eq!(position(39.608_214, -104.041_4), "39.60821, -104.04140");
        assert_eq!(geo_uri(39.608_214, -104.041_4), "geo:39.608214,-104.041400");
    }

    #[test]
    fn clock_times_are_utc_time_of_day() {
        // 2024-06-01 12:34:56 UTC.
        assert_eq!(clock_utc(1_717_245_296_000), "12:34:56 UTC");
        assert_eq!(clock_utc(1_717_245_296_999), "12:34:56 UTC");
    }
}
