//! `fdi-router -c router.json5 [-l ENDPOINT]...`: a zenoh router from a zenoh configuration
//! file (zenohd's format: TLS, access control and all), for deployments and tests without
//! `zenohd`. It routes and applies the file's access control; it runs no plugins.

use std::path::PathBuf;

use clap::Parser;
use zenoh::Wait;

#[derive(Parser)]
#[command(name = "fdi-router", about = "A zenoh router from a zenoh configuration file")]
struct Args {
    /// zenoh's JSON5 configuration (the mode is set to router).
    #[arg(short, long)]
    config: Option<PathBuf>,
    /// Endpoints to listen on (overrides the file).
    #[arg(short, long)]
    listen: Vec<String>,
}

fn run(args: Args) -> Result<(), String> {
    let mut config = match &args.config {
        Some(path) => zenoh::Config::from_file(path).map_err(|e| format!("{}: {e}", path.display()))?,
        None => zenoh::Config::default(),
    };
    let set = |c: &mut zenoh::Config, key: &str, value: String| {
        c.insert_json5(key, &value).map_err(|e| format!("{key}: {e}"))
    };
    set(&mut config, "mode", "\"router\"".into())?;
    if !args.listen.is_empty() {
        let endpoints = serde_json::to_string(&args.listen).map_err(|e| e.to_string())?;
        set(&mut config, "listen/endpoints", endpoints)?;
    }
    let session = zenoh::open(config).wait().map_err(|e| format!("zenoh: {e}"))?;
    println!("fdi-router ready: {}", session.zid());
    loop {
        std::thread::park();
    }
}

fn main() -> std::process::ExitCode {
    // zenoh's own diagnostics on stderr: errors by default, more with RUST_LOG.
    zenoh::init_log_from_env_or("error");
    match run(Args::parse()) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fdi-router: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
