//! The `homeward` subcommands other than serving: thin file-in/file-out glue over the
//! planner and the simulator. Each module owns its subcommands.

pub mod backup_cmd;
pub mod import_cmd;
pub mod planner_cmds;
pub mod sim_cmds;
pub mod vehicle_cmd;
pub mod wind_cmd;
pub mod window_cmd;

use clap::Subcommand;

#[derive(Debug, Subcommand)]
pub enum ToolCommand {
    #[command(flatten)]
    Planner(planner_cmds::PlannerCommand),
    #[command(flatten)]
    Sim(sim_cmds::SimCommand),
    /// Import a recorded flight (NMEA log, MAVLink tlog, our CSV/GeoJSON export) as a new flight.
    Import(import_cmd::ImportArgs),
    /// Forecasts in the data folder: `homeward wind fetch` downloads a GFS subset.
    #[command(subcommand)]
    Wind(wind_cmd::WindCommand),
    /// Plan every launch time of a window on a GFS forecast: go/no-go, margin and miss by hour.
    Window(window_cmd::WindowArgs),
    /// Copy the flight store to a new file, consistently, while the server keeps running.
    Backup(backup_cmd::BackupArgs),
    /// The autopilot at the bench: `homeward vehicle setup-signing` sets its signing key.
    #[command(subcommand)]
    Vehicle(vehicle_cmd::VehicleCommand),
}

pub fn run(cmd: ToolCommand) -> anyhow::Result<()> {
    match cmd {
        ToolCommand::Planner(c) => planner_cmds::run(c),
        ToolCommand::Sim(c) => sim_cmds::run(c),
        ToolCommand::Import(a) => import_cmd::run(a),
        ToolCommand::Backup(a) => backup_cmd::run(a),
        ToolCommand::Window(a) => window_cmd::run(a),
        ToolCommand::Wind(c) => wind_cmd::run(c),
        ToolCommand::Vehicle(c) => vehicle_cmd::run(c),
    }
}
