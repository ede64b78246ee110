//! `homeward`: with no subcommand, serve the mission console; otherwise run a planner or
//! simulator subcommand.

use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use homeward_server::config::{self, FileConfig, SourceArgs};
use homeward_server::links::serial::SerialSpec;
use homeward_server::{cli, serve};

#[derive(Debug, Parser)]
#[command(
    name = "homeward",
    version,
    about = "Homeward: plan, fly and replay a return-to-point balloon payload"
)]
#[command(args_conflicts_with_subcommands = true)]
struct Cli {
    #[command(flatten)]
    serve: ServeArgs,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    #[command(flatten)]
    Tool(cli::ToolCommand),
    /// Check a field setup with the settings the console would run with: serial devices and
    /// their permissions, the port, the data folder and its free space, the secrets' file
    /// modes, the forecast, the console and map files. One line per check; exit status 1 when
    /// any check fails.
    Doctor(ServeArgs),
}

#[derive(Debug, Args)]
struct ServeArgs {
    #[command(flatten)]
    sources: SourceArgs,
    /// Autopilot (MAVLink 2) serial device, PATH[:BAUD].
    #[arg(long, env = "HOMEWARD_AUTOPILOT")]
    autopilot: Option<SerialSpec>,
    /// Folder for the SQLite flight store and the access token [default: data].
    #[arg(long, env = "HOMEWARD_DATA_DIR")]
    data_dir: Option<PathBuf>,
    /// Address to serve on [default: 127.0.0.1:8080]. Beyond loopback exposes the console.
    #[arg(long, env = "HOMEWARD_BIND")]
    bind: Option<SocketAddr>,
    /// Folder of a built console (index.html, pkg/, vendor/, basemap/) to serve instead of
    /// the one embedded in the binary (for console development).
    #[arg(long, env = "HOMEWARD_STATIC_DIR")]
    static_dir: Option<PathBuf>,
    /// Leaflet tile URL template, e.g. https://tile.example.org/{z}/{x}/{y}.png.
    #[arg(long, env = "HOMEWARD_TILE_URL")]
    tile_url: Option<String>,
    /// Attribution the map shows for --tile-url's tiles (their licence usually requires one).
    #[arg(long, env = "HOMEWARD_TILE_ATTRIBUTION")]
    tile_attribution: Option<String>,
    /// GFS GRIB2 file with the winds for predictions (HGT, UGRD, VGRD on isobaric levels).
    #[arg(long, env = "HOMEWARD_WIND")]
    wind: Option<PathBuf>,
    /// MBTiles file of offline map tiles, served to the console at /tiles/{z}/{x}/{y}.
    #[arg(long, env = "HOMEWARD_MBTILES")]
    mbtiles: Option<PathBuf>,
    /// Simulated seconds per real second for the demo flight (when no device is given).
    #[arg(long, env = "HOMEWARD_DEMO_SPEED", default_value_t = homeward_server::config::DEFAULT_DEMO_SPEED)]
    demo_speed: f64,
    /// Least simulated seconds the demo vehicle waits on the pad for a mission (the time to
    /// plan and upload one; it flies the server's plan otherwise, sent at half this time).
    #[arg(long, env = "HOMEWARD_DEMO_PAD_S", default_value_t = homeward_server::demo::PAD_S)]
    demo_pad_s: f64,
    /// A host name the server may be reached by besides its IP addresses and localhost (a
    /// DNS name, a reverse proxy); requests naming any other Host are refused. Repeatable.
    #[arg(
        long = "allowed-host",
        env = "HOMEWARD_ALLOWED_HOSTS",
        value_delimiter = ','
    )]
    allowed_hosts: Vec<String>,
    /// TOML file with any of the settings above (flags and environment win).
    #[arg(long, env = "HOMEWARD_CONFIG")]
    config: Option<PathBuf>,
}

/// A failure is one line on stderr (`homeward: what went wrong: why`) and exit status 1;
/// the causes are joined on that line rather than printed as a debug dump.
fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("homeward: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Tool(cmd)) => {
            die_quietly_on_closed_pipe();
            cli::run(cmd)
        }
        Some(Command::Doctor(a)) => doctor(a),
        None => serve(cli.serve),
    }
}

/// Flags and environment over the config file over defaults.
fn resolve(a: ServeArgs) -> anyhow::Result<(config::ServeConfig, Vec<String>)> {
    let file = match &a.config {
        Some(path) => FileConfig::load(path)?,
        None => FileConfig::default(),
    };
    let cfg = config::resolve(
        file,
        a.sources,
        a.autopilot,
        a.data_dir,
        a.bind,
        a.static_dir,
        a.tile_url,
    )?;
    let cfg = config::ServeConfig {
        demo_speed: a.demo_speed,
        demo_pad_s: a.demo_pad_s,
        wind: a.wind.or(cfg.wind.clone()),
        mbtiles: a.mbtiles.or(cfg.mbtiles.clone()),
        tile_attribution: a.tile_attribution.or(cfg.tile_attribution.clone()),
        ..cfg
    };
    anyhow::ensure!(
        cfg.demo_speed > 0.0 && cfg.demo_speed <= 1000.0,
        "--demo-speed must be in (0, 1000]"
    );
    anyhow::ensure!(
        (60.0..=86_400.0).contains(&cfg.demo_pad_s),
        "--demo-pad-s must be in [60, 86400]"
    );
    Ok((cfg, a.allowed_hosts))
}

fn serve(a: ServeArgs) -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into()),
        )
        .init();
    let (cfg, allowed_hosts) = resolve(a)?;
    let runtime = tokio::runtime::Runtime::new().context("cannot start the async runtime")?;
    runtime.block_on(serve::serve(cfg, allowed_hosts))
}

fn doctor(a: ServeArgs) -> anyhow::Result<()> {
    let (cfg, _) = resolve(a)?;
    let console = homeward_server::console::Console::new(cfg.static_dir.clone());
    let runtime = tokio::runtime::Runtime::new().context("cannot start the async runtime")?;
    let checks = runtime.block_on(homeward_server::doctor::run(&cfg, &console));
    for c in &checks {
        println!("{c}");
    }
    let failed = checks
        .iter()
        .filter(|c| c.level == homeward_server::doctor::Level::Fail)
        .count();
    anyhow::ensure!(failed == 0, "{failed} of {} checks failed", checks.len());
    Ok(())
}

/// A subcommand's output piped into `head` ends like any Unix filter's: killed by SIGPIPE
/// when the reader leaves, instead of `println!` panicking on the closed pipe. (Rust ignores
/// SIGPIPE by default; the server keeps that, so a lost client never kills it.)
fn die_quietly_on_closed_pipe() {
    use nix::sys::signal::{signal, SigHandler, Signal};
    // SAFETY: installs the default disposition, not a handler: no code runs in signal context.
    let _ = unsafe { signal(Signal::SIGPIPE, SigHandler::SigDfl) };
}
