//! Planner subcommands: `homeward atmosphere`, (and predict, plan).

use clap::Subcommand;

#[derive(Debug, Subcommand)]
pub enum PlannerCommand {
    /// Print the US Standard Atmosphere 1976 at one or more geometric altitudes.
    Atmosphere {
        /// Geometric altitudes above mean sea level, metres.
        #[arg(required = true, allow_negative_numbers = true)]
        alt_m: Vec<f64>,
        /// Print one JSON document instead of a table.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(cmd: PlannerCommand) -> anyhow::Result<()> {
    match cmd {
        PlannerCommand::Atmosphere { alt_m, json } => atmosphere(&alt_m, json),
    }
}

fn atmosphere(alts_m: &[f64], json: bool) -> anyhow::Result<()> {
    use homeward_planner::atmosphere::at_geometric;
    let mut rows = Vec::new();
    for &alt_m in alts_m {
        let air = at_geometric(alt_m)?;
        rows.push(serde_json::json!({
            "alt_m": alt_m,
            "temperature_k": air.temperature_k,
            "pressure_pa": air.pressure_pa,
            "density_kg_m3": air.density_kg_m3,
            "speed_of_sound_mps": air.speed_of_sound_mps,
        }));
    }
    if json {
        println!("{}", serde_json::Value::Array(rows));
    } else {
        println!(
            "{:>10} {:>10} {:>12} {:>12} {:>10}",
            "alt_m", "T_K", "p_Pa", "rho_kg_m3", "a_mps"
        );
        for r in rows {
            println!(
                "{:>10.1} {:>10.3} {:>12.4} {:>12.6} {:>10.3}",
                r["alt_m"].as_f64().unwrap_or_default(),
                r["temperature_k"].as_f64().unwrap_or_default(),
                r["pressure_pa"].as_f64().unwrap_or_default(),
                r["density_kg_m3"].as_f64().unwrap_or_default(),
                r["speed_of_sound_mps"].as_f64().unwrap_or_default()
            );
        }
    }
    Ok(())
}
