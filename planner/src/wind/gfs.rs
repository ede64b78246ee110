//! GFS forecast winds from a GRIB2 file: geopotential height (HGT) and the wind
//! components UGRD/VGRD (velocity TOWARD east/north, m/s) on isobaric levels, one or
//! more forecast hours.
//!
//! Interpolation follows the CUSF Tawhiri predictor: linear in time, latitude and
//! longitude between the 8 surrounding grid values, which gives every pressure level a
//! height at the query point; the two levels bracketing the altitude are found by that
//! height and the components are interpolated linearly in height between them. The
//! query altitude (geometric, as GPS gives it) is converted to geopotential first,
//! because HGT is geopotential metres. Outside the levels the nearest level is held.
//!
//! NCEP packs UGRD and VGRD of a level into one GRIB message as two fields, so every
//! field ("submessage") is read, not only the first of each message.

use std::collections::BTreeMap;

use grib::codetables::grib2::Table4_4;
use grib::{Grib2SubmessageDecoder, LatLons, Name};
use thiserror::Error;

use super::{Wind, WindField};
use crate::atmosphere::geopotential_m;

/// GRIB2 code of an isobaric surface (level value in Pa).
const ISOBARIC_SURFACE: u8 = 100;

#[derive(Debug, Error)]
pub enum GfsError {
    #[error("not GRIB2: {0}")]
    NotGrib2(String),
    #[error("not a readable GRIB2 file: {0}")]
    Grib(String),
    #[error("field {field} is on a {found} grid, the file's first field on a {expected} grid: one wind field needs one grid")]
    MixedGrids {
        field: String,
        found: String,
        expected: String,
    },
    #[error("field {field}: {message}")]
    Field { field: String, message: String },
    #[error("the launch is {hours:.2} h after the model run, outside the file's forecast hours {first}–{last} h")]
    OutsideForecast { hours: f64, first: f64, last: f64 },
    #[error("no isobaric level has HGT, UGRD and VGRD for every forecast hour (found {found})")]
    NoLevels { found: String },
}

/// Largest grid read: a global 0.125° grid (2,880 × 1,441) fits, four times the 0.25° GFS.
const MAX_GRID_POINTS: usize = 1 << 22;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Var {
    Hgt = 0,
    U = 1,
    V = 2,
}

/// A regular latitude/longitude grid as the file scans it (i fastest).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Grid {
    ni: usize,
    nj: usize,
    lat0_deg: f64,
    dlat_deg: f64,
    lon0_deg: f64,
    dlon_deg: f64,
    wraps: bool,
}

impl Grid {
    /// Same nodes: shape, origin and spacing equal to well within a node.
    fn same_as(&self, o: &Grid) -> bool {
        let close = |a: f64, b: f64| (a - b).abs() < 1e-6;
        let dlon0 = (self.lon0_deg - o.lon0_deg).rem_euclid(360.0);
        self.ni == o.ni
            && self.nj == o.nj
            && close(self.lat0_deg, o.lat0_deg)
            && close(self.dlat_deg, o.dlat_deg)
            && !(1e-6..=360.0 - 1e-6).contains(&dlon0)
            && close(self.dlon_deg, o.dlon_deg)
    }

    fn describe(&self) -> String {
        format!(
            "{}×{} ({}°, {}° from {}°N {}°E)",
            self.ni, self.nj, self.dlon_deg, self.dlat_deg, self.lat0_deg, self.lon0_deg
        )
    }

    /// Fractional column of a longitude. A global grid wraps; a regional one is first
    /// placed within ±180° of its own middle (so a point just west of it is west, not
    /// 359° east) and then clamped to its edges.
    fn column(&self, lon_deg: f64) -> (usize, usize, f64) {
        if self.wraps {
            let fi = ((lon_deg - self.lon0_deg) / self.dlon_deg).rem_euclid(self.ni as f64);
            let i0 = (fi.floor() as usize) % self.ni;
            return (i0, (i0 + 1) % self.ni, fi - fi.floor());
        }
        let half = 0.5 * (self.ni - 1) as f64 * self.dlon_deg;
        let from_middle = (lon_deg - (self.lon0_deg + half) + 180.0).rem_euclid(360.0) - 180.0;
        let fi = ((from_middle + half) / self.dlon_deg).clamp(0.0, (self.ni - 1) as f64);
        let i0 = (fi.floor() as usize).min(self.ni.saturating_sub(2));
        (i0, (i0 + 1).min(self.ni - 1), fi - i0 as f64)
    }
}

/// A GFS wind field read into memory.
#[derive(Debug, Clone)]
pub struct GfsWind {
    grid: Grid,
    /// Pressure levels, Pa, highest pressure (lowest altitude) first.
    levels_pa: Vec<f64>,
    /// Forecast hours after the run's reference time, ascending.
    hours: Vec<f64>,
    /// Values indexed `((hour * levels + level) * 3 + var) * points + j * ni + i`.
    values: Vec<f32>,
    run_unix_s: i64,
    time_origin_unix_s: i64,
}

impl GfsWind {
    /// Reads every HGT/UGRD/VGRD isobaric field of a GRIB2 file. A file that makes the
    /// GRIB2 reader panic (section lengths past the message's end overflow its arithmetic,
    /// found by fuzzing, issue 16 item 9) is an error like any unreadable file.
    pub fn from_grib2(bytes: &[u8]) -> Result<Self, GfsError> {
        std::panic::catch_unwind(|| Self::read_grib2(bytes)).unwrap_or_else(|_| {
            Err(GfsError::Grib(
                "its sections do not fit its length (the GRIB2 reader gave up)".into(),
            ))
        })
    }

    fn read_grib2(bytes: &[u8]) -> Result<Self, GfsError> {
        // Section 0: "GRIB", two reserved bytes, the discipline, the edition number.
        match bytes.get(..8) {
            Some(h) if &h[..4] == b"GRIB" && h[7] == 2 => {}
            Some(h) if &h[..4] == b"GRIB" => {
                return Err(GfsError::NotGrib2(format!(
                    "a GRIB edition {} file; GFS winds are read from GRIB2",
                    h[7]
                )))
            }
            _ => {
                return Err(GfsError::NotGrib2(
                    "the file does not start with a GRIB header (\"GRIB\")".into(),
                ))
            }
        }
        let grib2 = grib::from_bytes(bytes).map_err(|e| GfsError::Grib(e.to_string()))?;
        let mut fields: BTreeMap<(u32, i64, Var), Vec<f32>> = BTreeMap::new();
        let mut grid: Option<Grid> = None;
        let mut run_unix_s = None;
        for ((msg, sub), submessage) in grib2.iter() {
            let name = format!("{}.{}", msg + 1, sub + 1);
            let field_err = |message: String| GfsError::Field {
                field: name.clone(),
                message,
            };
            if submessage.indicator().discipline != 0 {
                continue;
            }
            let prod = submessage.prod_def();
            let var = match (prod.parameter_category(), prod.parameter_number()) {
                (Some(3), Some(5)) => Var::Hgt,
                (Some(2), Some(2)) => Var::U,
                (Some(2), Some(3)) => Var::V,
                _ => continue,
            };
            let Some((surface, _)) = prod.fixed_surfaces() else {
                continue;
            };
            if surface.surface_type != ISOBARIC_SURFACE {
                continue;
            }
            let hour = match prod.forecast_time() {
                Some(ft) if ft.unit == Name(Table4_4::Hour) => ft.value,
                Some(ft) if ft.unit == Name(Table4_4::Minute) && ft.value % 60 == 0 => {
                    ft.value / 60
                }
                other => {
                    return Err(field_err(format!(
                        "expected a forecast time in hours, found {other:?}"
                    )))
                }
            };
            if run_unix_s.is_none() {
                let t = submessage.identification().ref_time_unchecked();
                run_unix_s = Some(
                    unix_seconds(t.year.into(), t.month.into(), t.day.into())
                        + i64::from(t.hour) * 3600
                        + i64::from(t.minute) * 60
                        + i64::from(t.second),
                );
            }
            let (ni, nj) = submessage
                .grid_shape()
                .map_err(|e| field_err(e.to_string()))?;
            // The reader allocates the declared grid before reading any value: a hostile or
            // broken header declaring billions of points would end the process.
            if ni.checked_mul(nj).is_none_or(|n| n > MAX_GRID_POINTS) {
                return Err(field_err(format!(
                    "a grid of {ni} × {nj} points, more than any GFS grid ({MAX_GRID_POINTS} at most)"
                )));
            }
            let latlons: Vec<(f64, f64)> = submessage
                .latlons()
                .map_err(|e| field_err(e.to_string()))?
                .collect();
            let this = regular_grid(ni, nj, &latlons).map_err(field_err)?;
            match &grid {
                None => grid = Some(this),
                Some(g) if g.same_as(&this) => {}
                Some(g) => {
                    return Err(GfsError::MixedGrids {
                        field: name.clone(),
                        found: this.describe(),
                        expected: g.describe(),
                    })
                }
            }
            let decoder =
                Grib2SubmessageDecoder::from(submessage).map_err(|e| field_err(e.to_string()))?;
            let values: Vec<f32> = decoder
                .dispatch()
                .map_err(|e| field_err(e.to_string()))?
                .collect();
            let g = grid.as_ref().map(|g| g.ni * g.nj).unwrap_or(0);
            if values.len() != g {
                return Err(field_err(format!(
                    "expected {g} grid values, found {}",
                    values.len()
                )));
            }
            fields.insert((hour, surface.value().round() as i64, var), values);
        }
        let grid = grid.ok_or_else(|| GfsError::NoLevels {
            found: "no HGT/UGRD/VGRD isobaric fields".into(),
        })?;
        let mut hours: Vec<u32> = fields.keys().map(|k| k.0).collect();
        hours.dedup();
        let mut levels: Vec<i64> = fields.keys().map(|k| k.1).collect();
        levels.sort_unstable();
        levels.dedup();
        levels.retain(|&l| {
            hours.iter().all(|&h| {
                [Var::Hgt, Var::U, Var::V]
                    .iter()
                    .all(|&v| fields.contains_key(&(h, l, v)))
            })
        });
        if levels.is_empty() {
            return Err(GfsError::NoLevels {
                found: format!("{} fields", fields.len()),
            });
        }
        levels.reverse(); // highest pressure first
        let mut values = Vec::with_capacity(hours.len() * levels.len() * 3 * grid.ni * grid.nj);
        for &h in &hours {
            for &l in &levels {
                for v in [Var::Hgt, Var::U, Var::V] {
                    values.extend_from_slice(&fields[&(h, l, v)]);
                }
            }
        }
        let run = run_unix_s.unwrap_or(0);
        Ok(Self {
            grid,
            levels_pa: levels.iter().map(|&l| l as f64).collect(),
            hours: hours.iter().map(|&h| f64::from(h)).collect(),
            values,
            run_unix_s: run,
            time_origin_unix_s: run,
        })
    }

    /// Makes `t_s` in [`WindField::wind_at`] count from this Unix time (e.g. the
    /// launch) instead of from the model run's reference time.
    pub fn with_time_origin_unix_s(mut self, unix_s: i64) -> Self {
        self.time_origin_unix_s = unix_s;
        self
    }

    /// The model run's reference time, Unix seconds.
    pub fn run_unix_s(&self) -> i64 {
        self.run_unix_s
    }

    pub fn levels_pa(&self) -> &[f64] {
        &self.levels_pa
    }

    pub fn forecast_hours(&self) -> &[f64] {
        &self.hours
    }

    /// Where `unix_s` falls in the file: hours after the run, or an error when it is
    /// outside the file's forecast hours (the nearest field would be held silently).
    pub fn hours_after_run_of(&self, unix_s: i64) -> Result<f64, GfsError> {
        let h = (unix_s - self.run_unix_s) as f64 / 3600.0;
        self.check_hours_after_run(h)
    }

    /// `hours` after the run if the file covers it.
    pub fn check_hours_after_run(&self, hours: f64) -> Result<f64, GfsError> {
        let (first, last) = (self.hours[0], self.hours[self.hours.len() - 1]);
        if (first..=last).contains(&hours) {
            Ok(hours)
        } else {
            Err(GfsError::OutsideForecast { hours, first, last })
        }
    }

    /// The raw grid value of one variable at grid node (i, j), for checks.
    fn node(&self, hour: usize, level: usize, var: Var, i: usize, j: usize) -> f64 {
        let pts = self.grid.ni * self.grid.nj;
        let base = ((hour * self.levels_pa.len() + level) * 3 + var as usize) * pts;
        f64::from(self.values[base + j * self.grid.ni + i])
    }

    /// Geopotential height (m) and wind of a pressure level at a grid node.
    pub fn node_level(
        &self,
        hour_index: usize,
        level_index: usize,
        i: usize,
        j: usize,
    ) -> (f64, Wind) {
        (
            self.node(hour_index, level_index, Var::Hgt, i, j),
            Wind {
                east_mps: self.node(hour_index, level_index, Var::U, i, j),
                north_mps: self.node(hour_index, level_index, Var::V, i, j),
            },
        )
    }

    /// Latitude and longitude of grid node (i, j).
    pub fn node_lat_lon(&self, i: usize, j: usize) -> (f64, f64) {
        let g = &self.grid;
        (
            g.lat0_deg + j as f64 * g.dlat_deg,
            g.lon0_deg + i as f64 * g.dlon_deg,
        )
    }

    pub fn grid_shape(&self) -> (usize, usize) {
        (self.grid.ni, self.grid.nj)
    }

    /// The 8 (time, lat, lon) corners around a query and their weights.
    fn corners(&self, t_s: f64, lat_deg: f64, lon_deg: f64) -> [(usize, usize, f64); 8] {
        let hour = (self.time_origin_unix_s - self.run_unix_s) as f64 / 3600.0 + t_s / 3600.0;
        let (h0, h1, fh) = bracket(&self.hours, hour);
        let g = &self.grid;
        let fj = ((lat_deg - g.lat0_deg) / g.dlat_deg).clamp(0.0, (g.nj - 1) as f64);
        let j0 = (fj.floor() as usize).min(g.nj.saturating_sub(2));
        let wj = fj - j0 as f64;
        let j1 = (j0 + 1).min(g.nj - 1);
        let (i0, i1, wi) = g.column(lon_deg);
        let mut out = [(0, 0, 0.0); 8];
        let mut k = 0;
        for (h, wh) in [(h0, 1.0 - fh), (h1, fh)] {
            for (j, wjj) in [(j0, 1.0 - wj), (j1, wj)] {
                for (i, wii) in [(i0, 1.0 - wi), (i1, wi)] {
                    out[k] = (h, j * g.ni + i, wh * wjj * wii);
                    k += 1;
                }
            }
        }
        out
    }

    fn interp(&self, corners: &[(usize, usize, f64); 8], level: usize, var: Var) -> f64 {
        let pts = self.grid.ni * self.grid.nj;
        let nl = self.levels_pa.len();
        corners
            .iter()
            .map(|&(h, p, w)| {
                w * f64::from(self.values[((h * nl + level) * 3 + var as usize) * pts + p])
            })
            .sum()
    }
}

impl WindField for GfsWind {
    fn wind_at(&self, t_s: f64, lat_deg: f64, lon_deg: f64, alt_m: f64) -> Wind {
        let c = self.corners(t_s, lat_deg, lon_deg);
        let h = geopotential_m(alt_m);
        let nl = self.levels_pa.len();
        let height = |l: usize| self.interp(&c, l, Var::Hgt);
        let wind = |l: usize| Wind {
            east_mps: self.interp(&c, l, Var::U),
            north_mps: self.interp(&c, l, Var::V),
        };
        if nl == 1 || h <= height(0) {
            return wind(0);
        }
        if h >= height(nl - 1) {
            return wind(nl - 1);
        }
        // Binary search for the level pair bracketing h: heights rise with level index.
        let (mut lo, mut hi) = (0, nl - 1);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if height(mid) <= h {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let (h0, h1) = (height(lo), height(hi));
        let f = if h1 > h0 { (h - h0) / (h1 - h0) } else { 0.0 };
        wind(lo).lerp(wind(hi), f)
    }
}

/// Index pair bracketing `x` in ascending `xs`, and the fraction between them (held at the ends).
fn bracket(xs: &[f64], x: f64) -> (usize, usize, f64) {
    let n = xs.len();
    if n == 1 || x <= xs[0] {
        return (0, 0, 0.0);
    }
    if x >= xs[n - 1] {
        return (n - 1, n - 1, 0.0);
    }
    let i = xs.partition_point(|&v| v <= x);
    (i - 1, i, (x - xs[i - 1]) / (xs[i] - xs[i - 1]))
}

/// Checks the grid is regular in latitude and longitude and returns its geometry.
fn regular_grid(ni: usize, nj: usize, latlons: &[(f64, f64)]) -> Result<Grid, String> {
    if ni < 2 || nj < 2 || latlons.len() != ni * nj {
        return Err(format!(
            "expected a regular lat/lon grid of at least 2×2, found {ni}×{nj} with {} points",
            latlons.len()
        ));
    }
    let (lat0, lon0) = latlons[0];
    let dlon = (latlons[1].1 - lon0).rem_euclid(360.0);
    let dlat = latlons[ni].0 - lat0;
    let regular = latlons
        .iter()
        .enumerate()
        .step_by(97)
        .all(|(k, &(lat, lon))| {
            let (i, j) = (k % ni, k / ni);
            (lat - (lat0 + j as f64 * dlat)).abs() < 1e-6
                && ((lon - (lon0 + i as f64 * dlon)).rem_euclid(360.0) < 1e-6
                    || (lon - (lon0 + i as f64 * dlon)).rem_euclid(360.0) > 360.0 - 1e-6)
        });
    if !regular || dlon == 0.0 || dlat == 0.0 {
        return Err(
            "expected a regular latitude/longitude grid scanned along longitude first".into(),
        );
    }
    Ok(Grid {
        ni,
        nj,
        lat0_deg: lat0,
        dlat_deg: dlat,
        lon0_deg: lon0,
        dlon_deg: dlon,
        wraps: (ni as f64 * dlon - 360.0).abs() < 1e-6,
    })
}

/// Days since 1970-01-01 of a proleptic Gregorian date, times 86,400.
fn unix_seconds(year: i64, month: i64, day: i64) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (month + 9) % 12;
    let doy = (153 * mp + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    (era * 146_097 + doe - 719_468) * 86_400
}

#[cfg(test)]
mod tests {
    /// A fuzzer's find: a section longer than the message that holds it.
    #[test]
    fn a_section_longer_than_its_message_is_an_error_not_a_panic() {
        let mut f = b"GRIB\0\0\0\x02".to_vec();
        f.extend_from_slice(&21u64.to_be_bytes());
        f.extend_from_slice(&21u32.to_be_bytes());
        f.push(1);
        f.extend_from_slice(&[0; 16]);
        f.extend_from_slice(b"7777");
        assert!(matches!(GfsWind::from_grib2(&f), Err(GfsError::Grib(_))));
    }

    use super::*;

    /// A fuzzer's find (issue 16 item 9): a 919-byte file whose grid declares billions of
    /// points; the GRIB2 reader tried to allocate 34 GB for its longitudes and aborted.
    #[test]
    fn a_grid_larger_than_any_gfs_grid_is_an_error_not_an_abort() {
        let hex: String = [
        "47524942ffff000200000000000002d100000015010007000002010107e10418060000000100000048030000",
        "0001950000000006ffffffffffffffffffffffffff0100ffffffe4fff6000f00000000ffffffff01efe92010",
        "3e05203001851960110462600007a1200007a12000000000220400000000030502ff60000000010000002464",
        "0000000064ffffffffffff0000003105000001950003473a69f3800800000f0001006258d19a000000000000",
        "0027000400000001010000001a0501020000000606ff00000207070000d067a0cf4f0ea1f011fa4f60292948",
        "007ba4f950a400052b8a7874f6001f52b900f74b3a9b880e1a59b4f0c0aed2cd04554b369d7839aa5734d202",
        "a452b9a6e21e6e95c09eca572324295200a627212600196712251c2a2b1b2924182129192a23291b242a3119",
        "2d2848272429332d2a2a3025272029232b2e272a322f29342c50312c302a3130312f322920312e312d312d2b",
        "232a302c332e713da690ba4522e348aed76b971c36bfafecec75fb1ec0a0f8003d291ed48b88fc7a6947a44c",
        "e6748a3d76e19ad775f85d7e1f5ccc000a1e9703d7042a151ea3d728f5ca3d1eb95bc28002f95297d4c5800a",
        "8fcf94f3a933b89000149ea8bdb347bd52000522928948f68f5cae1eb0b853d616f58fc2a3f47a45c6e185cd",
        "6175c00994539737b00151452533d3e5252677b7b90a4a4b8cdb9e201002a3d67677b90cdb9e2cd000000128",
        "a54aa7afa952cd9c0015148f8ce673da4148b966b89c2f77b3da3f0b8542e171f99cd2675d00153e3e527b67",
        "908fa5b80050a002850aa828014a852f73007cf6966f7ec005400f99d99499d9d999d9d499d999dedeee400a",
        "4f5499d9999ee3e923d52952a54955254a802aa54d2a4002c7c7ea4a6d0cef8f921739d9b9d7375497549234",
        "975c5c5ee000052527a7aa4a4cccf1f1f7149491f1ef7211ecd1f497173c2002a2a527c7c7ca4cecf2121211",
        "f4af6f6f8f6cef721217173c4037373737e19c2332668b819938685147b337af1463dc516b9d700007b23c7a",
        "d70b0a666ae13326647c7ace11702e2664f5a3d520b85adbd78a514614b5c7ae0a02928d718f68fae28f99a3",
        "d7adc251d1f479997ae3da3eb8b8733e13aee16e128c001e8cd479c28f68fae28f99a3d709995c57085266b8",
        "6e1c2ae0c2b33d735cc24000000022040000000002030246747881450f538507d70e51999935c07000d47197",
        "036666ffcb99951e428eaa38feb335ca850251c63d1c513384a14935ba26638a255c0037373737",
        ]
        .concat();
        let bytes: Vec<u8> = (0..hex.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
            .collect();
        match GfsWind::from_grib2(&bytes) {
            Err(GfsError::Field { message, .. }) => {
                assert!(message.contains("more than any GFS grid"), "{message}")
            }
            other => panic!("{:?}", other.map(|_| ())),
        }
    }

    #[test]
    fn unix_time_of_known_dates() {
        assert_eq!(unix_seconds(1970, 1, 1), 0);
        // 2011-01-10 00:00 UTC, the run date of the sample GFS file.
        assert_eq!(unix_seconds(2011, 1, 10), 1_294_617_600);
        assert_eq!(unix_seconds(2000, 3, 1), 951_868_800);
    }

    #[test]
    fn bracket_holds_the_ends_and_interpolates_inside() {
        assert_eq!(bracket(&[0.0, 3.0, 6.0], -1.0), (0, 0, 0.0));
        assert_eq!(bracket(&[0.0, 3.0, 6.0], 4.5), (1, 2, 0.5));
        assert_eq!(bracket(&[0.0, 3.0, 6.0], 9.0), (2, 2, 0.0));
    }
}
