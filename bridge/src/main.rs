//! `fdi-bridge [-c FILE] [-m MODE] [-e ENDPOINT]... [-l ENDPOINT]...`: runs the bridge until
//! it is stopped (or for `--duration` seconds), then prints its counters as JSON.

use std::path::PathBuf;
use std::time::Duration;

use clap::Parser;
use fdi_bridge::{Bridge, BridgeConfig};
use zenoh::Wait;

#[derive(Parser)]
#[command(name = "fdi-bridge", about = "The online FDI-mitigation pipeline as a zenoh node")]
struct Args {
    /// The bridge's JSON5 configuration (zenoh's own under its key `zenoh`).
    #[arg(short, long)]
    config: Option<PathBuf>,
    /// zenoh session mode: peer or client (overrides the file).
    #[arg(short, long, value_parser = ["peer", "client"])]
    mode: Option<String>,
    /// Endpoints to connect to, e.g. tcp/127.0.0.1:7447 (overrides the file).
    #[arg(short = 'e', long)]
    connect: Vec<String>,
    /// Endpoints to listen on (overrides the file).
    #[arg(short, long)]
    listen: Vec<String>,
    /// Turns multicast scouting on (off by default).
    #[arg(long)]
    multicast_scouting: bool,
    /// Stops after this many seconds and prints the counters.
    #[arg(long)]
    duration: Option<f64>,
    /// Prints the effective configuration and exits.
    #[arg(long)]
    print_config: bool,
}

fn run(args: Args) -> Result<(), String> {
    let mut cfg = match &args.config {
        Some(path) => BridgeConfig::read(path)?,
        None => BridgeConfig::default(),
    };
    let z = cfg.zenoh.as_object_mut().ok_or("zenoh: expected an object")?;
    if let Some(m) = &args.mode {
        z.insert("mode".into(), m.as_str().into());
    }
    if !args.connect.is_empty() {
        z.insert("connect".into(), serde_json::json!({ "endpoints": args.connect }));
    }
    if !args.listen.is_empty() {
        z.insert("listen".into(), serde_json::json!({ "endpoints": args.listen }));
    }
    if args.multicast_scouting {
        z.insert(
            "scouting".into(),
            serde_json::json!({ "multicast": { "enabled": true } }),
        );
    }
    cfg.validate()?;
    if args.print_config {
        println!("{}", serde_json::to_string_pretty(&cfg).map_err(|e| e.to_string())?);
        return Ok(());
    }
    let session = zenoh::open(cfg.zenoh_config()?)
        .wait()
        .map_err(|e| format!("zenoh: {e}"))?;
    let name = cfg.name.clone();
    let bridge = Bridge::start(cfg, session.clone())?;
    let keys = &bridge.shared.keys;
    println!("fdi-bridge {name} ready: {} -> {}", keys.measured, keys.corrected);
    match args.duration {
        Some(s) => std::thread::sleep(Duration::from_secs_f64(s.max(0.0))),
        None => loop {
            std::thread::park();
        },
    }
    println!("{}", bridge.shared.stats());
    drop(bridge);
    session.close().wait().map_err(|e| format!("zenoh: {e}"))?;
    Ok(())
}

fn main() -> std::process::ExitCode {
    // zenoh's own diagnostics on stderr: errors by default, more with RUST_LOG.
    zenoh::init_log_from_env_or("error");
    match run(Args::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fdi-bridge: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
