//! The atmosphere against the published US Standard Atmosphere 1976 Table I values
//! (`../shared/data/atmosphere/`, transcribed from the ussa1976 project's tests).

use homeward_planner::atmosphere::at_geopotential;
use std::path::PathBuf;

fn shared_data(rel: &str) -> PathBuf {
    let root = std::env::var_os("HOMEWARD_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"));
    let path = root.join(rel);
    assert!(
        path.exists(),
        "reference data {} is missing (set HOMEWARD_SHARED_DATA)",
        path.display()
    );
    path
}

/// Rows of (geopotential altitude m, T K, p Pa, rho kg/m³) from one of the CSV files.
fn rows(rel: &str) -> Vec<[f64; 4]> {
    let text = std::fs::read_to_string(shared_data(rel)).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("geopotential_altitude_m,temperature_K,pressure_Pa,density_kg_m3"),
        "{header}"
    );
    lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|f| f.trim().parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect()
}

fn check(rel: &str, min_rows: usize) {
    let rows = rows(rel);
    assert!(rows.len() >= min_rows, "{rel}: only {} rows", rows.len());
    for [h, t, p, rho] in rows {
        let air = at_geopotential(h).unwrap();
        for (name, got, want) in [
            ("temperature", air.temperature_k, t),
            ("pressure", air.pressure_pa, p),
            ("density", air.density_kg_m3, rho),
        ] {
            let err = ((got - want) / want).abs();
            assert!(
                err < 1e-3,
                "{rel}: {name} at {h} m geopotential: {got} vs table {want} ({:.4} %)",
                err * 100.0
            );
        }
        // The table has no speed-of-sound column: check a = sqrt(γRT) against the tabulated T.
        let a_table = (1.4 * 287.052_87 * t).sqrt();
        assert!(((air.speed_of_sound_mps - a_table) / a_table).abs() < 1e-3);
    }
}

#[test]
fn matches_table_one_at_fourteen_altitudes_within_a_tenth_of_a_percent() {
    check("atmosphere/us76_table1_points_from_ussa1976_tests.csv", 10);
}

#[test]
fn matches_the_eight_layer_bases_within_a_tenth_of_a_percent() {
    check(
        "atmosphere/us76_layer_boundaries_from_ussa1976_tests.csv",
        8,
    );
}
