//! `homeward`: with no subcommand, serve the mission console; otherwise run a planner or
//! simulator subcommand.

use std::net::SocketAddr;
use std::path::PathBuf;

use anyhow::Context;
use clap::{Args, Parser};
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
    command: Option<cli::ToolCommand>,
}

#[derive(Debug, Args)]
struct ServeArgs {
    /// Tracker serial device, PATH[:BAUD] (default baud 4800). Without one, a demo flight
    /// is generated and read through a pseudo-terminal.
    #[arg(long, env = "HOMEWARD_TRACKER")]
    tracker: Option<homeward_server::links::serial::SerialSpec>,
    /// Folder for the SQLite flight store.
    #[arg(long, env = "HOMEWARD_DATA_DIR", default_value = "data")]
    data_dir: PathBuf,
    /// Address to serve on. Binding beyond loopback exposes the console to the network.
    #[arg(long, env = "HOMEWARD_BIND", default_value = "127.0.0.1:8080")]
    bind: SocketAddr,
    /// Folder of the built console (index.html, pkg/, vendor/).
    #[arg(long, env = "HOMEWARD_STATIC_DIR", default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/../static"))]
    static_dir: PathBuf,
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    if let Some(cmd) = cli.command {
        return cli::run(cmd);
    }
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "info".into()),
        )
        .init();
    let a = cli.serve;
    let runtime = tokio::runtime::Runtime::new().context("cannot start the async runtime")?;
    runtime.block_on(serve::serve(serve::ServeConfig {
        tracker: a.tracker,
        data_dir: a.data_dir,
        bind: a.bind,
        static_dir: a.static_dir,
    }))
}
