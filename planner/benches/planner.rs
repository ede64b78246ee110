//! The planner's speed targets (issue 3, item 7), on the example scenario:
//! one full prediction ≤ 1 ms; a robust region with ≥ 81 scenarios over a 30 km
//! descent in 100 m stages ≤ 20 ms; 1,000 predictions ≤ 100 ms.

use std::hint::black_box;
use std::str::FromStr;

use criterion::{criterion_group, criterion_main, Criterion};
use homeward_planner::mission::predict_scenario;
use homeward_planner::region::{descent_stages, regions, Uncertainty};
use homeward_planner::scenario::Scenario;

fn example() -> Scenario {
    Scenario::from_str(include_str!("../scenarios/example.toml")).expect("example scenario parses")
}

fn full_prediction(c: &mut Criterion) {
    let s = example();
    let wind = s.wind_field(None).expect("table wind");
    c.bench_function("full_prediction", |b| {
        b.iter(|| predict_scenario(black_box(&s), wind.as_ref()).expect("predicts"))
    });
}

fn robust_region(c: &mut Criterion) {
    let s = example();
    let wind = s.wind_field(None).expect("table wind");
    let canopy = s.canopy().expect("parafoil");
    let u = Uncertainty::default();
    assert!(u.scenario_count() >= 81);
    c.bench_function("robust_region_162_scenarios_30km_100m_stages", |b| {
        b.iter(|| {
            let stages = descent_stages(
                |z| wind.wind_at(0.0, 39.6, -104.0, z),
                &canopy,
                31_500.0,
                1_500.0,
                100.0,
            );
            assert_eq!(stages.len(), 300);
            regions(black_box(&stages), (0.0, 0.0), (20_000.0, 0.0), &u)
        })
    });
}

fn thousand_predictions(c: &mut Criterion) {
    let base = example();
    // 1,000 launches on a 0.01° grid around the example's (a launch-site sweep).
    let scenarios: Vec<Scenario> = (0..1000)
        .map(|i| {
            let mut s = base.clone();
            s.launch.lat_deg += 0.01 * (i % 32) as f64;
            s.launch.lon_deg += 0.01 * (i / 32) as f64;
            s
        })
        .collect();
    let wind = base.wind_field(None).expect("table wind");
    let mut g = c.benchmark_group("batch");
    g.sample_size(20);
    g.bench_function("1000_predictions", |b| {
        b.iter(|| {
            scenarios
                .iter()
                .map(|s| {
                    predict_scenario(s, wind.as_ref())
                        .expect("predicts")
                        .landing
                        .lat_deg
                })
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    full_prediction,
    robust_region,
    thousand_predictions
);
criterion_main!(benches);
