//! The bridge under load (issue 10, item 6): `cargo bench -p fdi-bridge --bench streams`
//! [`-- --streams 100,500,1000 --seconds 10 --saturate 5 --slots 10 --time-limit MS --echo
//! --bridge-cpus LIST`].
//!
//! Starts `fdi-bridge` (the release binary) on a loopback port, publishes N sequenced
//! streams at 20 Hz from one zenoh session (spread over `--slots` instants of each period,
//! by default ten, 5 ms apart) and receives the corrected samples in the same
//! session. The time field of each measurement is the send instant, which comes back in
//! the corrected sample, so each latency is measured on one clock: from the robot's put to
//! the corrected sample received. The first 2 s (each stream's first sample creates its
//! filter and declares its keys) are a warm-up and not measured. Prints, per N: samples filtered and republished per
//! second, latency p50 / p99 / max, what the bridge dropped or missed, and the bridge
//! process's CPU time per stream. The saturation run puts as fast as one session can, for
//! a few seconds, over 1000 streams, and reports what came back per second.
//!
//! Everything runs on the one machine: the load generator shares the cores with the bridge.
//! The load generator's own CPU time per sample is printed beside the bridge's.
//!
//! `--echo` puts a zenoh echo node in the bridge's place, with the same load: a process of
//! its own (this harness started again) with the bridge's zenoh settings and its threads
//! (the subscriber's callback hands each sample to one worker per core, each stream to
//! one of them), which puts every measurement back unchanged on its stream's corrected
//! key (its input and output keys declared at its first sample, as the bridge does): the
//! bridge without its filter, its counters and the rest of its per-stream state. What the
//! bridge's latency has above the echo's is the share of the bridge's own work.
//!
//! `--bridge-cpus LIST` starts the bridge (or the echo) under `taskset -c LIST`: with the
//! harness under `taskset -c 0` and `--bridge-cpus 1`, the load generator and the bridge
//! each have a core of their own.

use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use fdi_bridge::payload;
use zenoh::Wait;

const TS: f64 = 0.05;
/// Instants per sample period over which the paced streams are spread by default (5 ms
/// apart); `--slots N` changes it.
const SLOTS: usize = 10;
/// Samples per stream (2 s at 20 Hz) before the measurement starts: the bridge creates
/// each stream's filter and declares its keys on its first sample.
const WARMUP_SAMPLES: u64 = 40;

struct Args {
    streams: Vec<usize>,
    seconds: f64,
    saturate: f64,
    slots: usize,
    /// zenoh's `transport.link.tx.queue.batching.time_limit` [ms] on both sides; without
    /// it each side keeps its own default (the bridge's `BATCHING_TIME_LIMIT_MS`, zenoh's
    /// 1 ms for the robots' session).
    time_limit: Option<u64>,
    /// The echo node in the bridge's place.
    echo: bool,
    /// The CPUs the bridge (or echo) process may run on (`taskset -c` list), e.g. `1`
    /// with the harness itself under `taskset -c 0`: the load generator off the bridge's
    /// core.
    bridge_cpus: Option<String>,
}

fn args() -> Args {
    let mut a = Args {
        streams: vec![100, 500, 1000, 2000],
        seconds: 10.0,
        saturate: 5.0,
        slots: SLOTS,
        time_limit: None,
        echo: false,
        bridge_cpus: None,
    };
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let mut i = 0;
    while i < argv.len() {
        let value = argv.get(i + 1).cloned().unwrap_or_default();
        match argv[i].as_str() {
            "--streams" => {
                a.streams = value
                    .split(',')
                    .map(|s| s.parse().expect("--streams N,N,..."))
                    .collect()
            }
            "--seconds" => a.seconds = value.parse().expect("--seconds S"),
            "--saturate" => a.saturate = value.parse().expect("--saturate S"),
            "--time-limit" => a.time_limit = Some(value.parse().expect("--time-limit MS")),
            "--slots" => a.slots = value.parse().ok().filter(|&n| n > 0).expect("--slots N (N >= 1)"),
            "--bridge-cpus" => a.bridge_cpus = Some(value),
            "--echo" => {
                a.echo = true;
                i += 1;
                continue;
            }
            _ => {
                i += 1;
                continue;
            }
        }
        i += 2;
    }
    a
}

fn bridge_binary() -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let path = root.join("target/release/fdi-bridge");
    assert!(
        path.is_file(),
        "{} is missing: cargo build --release -p fdi-bridge",
        path.display()
    );
    path
}

struct BridgeProcess {
    child: Child,
    endpoint: String,
}

impl BridgeProcess {
    fn start(dir: &std::path::Path, transport: &str, echo: bool, cpus: Option<&str>) -> BridgeProcess {
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let endpoint = format!("tcp/127.0.0.1:{port}");
        let config = dir.join(format!("bench-{port}.json5"));
        // The record is left out: one corrected sample per measurement, as a robot reads it.
        std::fs::write(
            &config,
            format!(
                r#"{{ name: "bench", queue_depth: 64, stale_after: 5, evict_after: 60,
                     keys: {{ record: null, alive: null }},
                     zenoh: {{ mode: "peer", listen: {{ endpoints: ["{endpoint}"] }}{transport} }} }}"#
            ),
        )
        .unwrap();
        let program = if echo {
            std::env::current_exe().unwrap()
        } else {
            bridge_binary()
        };
        let mut command = match cpus {
            Some(list) => {
                let mut c = Command::new("taskset");
                c.arg("-c").arg(list).arg(program);
                c
            }
            None => Command::new(program),
        };
        if echo {
            command.arg(ECHO_NODE).arg(&endpoint).arg(transport);
        } else {
            command.arg("-c").arg(&config);
        }
        let mut child = command.stdout(Stdio::piped()).spawn().unwrap();
        let mut line = String::new();
        std::io::BufRead::read_line(&mut std::io::BufReader::new(child.stdout.take().unwrap()), &mut line).unwrap();
        assert!(line.contains("ready"), "the bridge did not start: {line}");
        BridgeProcess { child, endpoint }
    }

    /// User + system CPU seconds of the bridge process so far.
    fn cpu_seconds(&self) -> f64 {
        cpu_seconds(&self.child.id().to_string())
    }
}

/// User + system CPU seconds of process `pid` (or `self`) so far.
fn cpu_seconds(pid: &str) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap().split_whitespace().collect();
    let ticks: f64 = fields[11].parse::<f64>().unwrap() + fields[12].parse::<f64>().unwrap();
    ticks / 100.0
}

/// The argument that makes this harness the echo node (`ECHO_NODE endpoint transport`).
const ECHO_NODE: &str = "--serve-echo";

/// The echo node: a zenoh peer listening on `endpoint` with the bridge's zenoh settings
/// (`transport`, else its batching time limit), which puts each measurement's payload
/// back on its stream's corrected key, from a worker thread, on a publisher declared at
/// the stream's first sample, until it is killed.
fn serve_echo(endpoint: &str, transport: &str) {
    let transport = if transport.is_empty() {
        let ms = fdi_bridge::config::BATCHING_TIME_LIMIT_MS;
        format!(", transport: {{ link: {{ tx: {{ queue: {{ batching: {{ time_limit: {ms} }} }} }} }} }}")
    } else {
        transport.to_string()
    };
    let c = format!(
        r#"{{ mode: "peer", listen: {{ endpoints: ["{endpoint}"] }}, scouting: {{ multicast: {{ enabled: false }} }}{transport} }}"#
    );
    let z = zenoh::open(zenoh::Config::from_json5(&c).unwrap()).wait().unwrap();
    // As the bridge does: one worker thread per core, each stream on one of them.
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    let senders: Vec<_> = (0..workers)
        .map(|_| {
            let (tx, rx) = std::sync::mpsc::channel::<(String, zenoh::bytes::ZBytes)>();
            let zw = z.clone();
            std::thread::spawn(move || {
                // Per stream its publisher and, as the bridge keeps them, its declared
                // input key (zenoh keeps routes for declared keys only).
                let mut publishers = std::collections::HashMap::new();
                while let Ok((id, payload)) = rx.recv() {
                    let (publisher, _measured) = publishers.entry(id).or_insert_with_key(|id| {
                        let measured = zw.declare_keyexpr(format!("robot/{id}/pose/measured")).wait().unwrap();
                        let ke = zw.declare_keyexpr(format!("robot/{id}/pose/corrected")).wait().unwrap();
                        (zw.declare_publisher(ke).wait().unwrap(), measured)
                    });
                    publisher.put(payload).wait().unwrap();
                }
            });
            tx
        })
        .collect();
    let assigned = Mutex::new(std::collections::HashMap::<String, usize>::new());
    let _sub = z
        .declare_subscriber("robot/*/pose/measured")
        .callback(move |s| {
            let Some(id) = s.key_expr().as_str().split('/').nth(1) else {
                return;
            };
            let mut a = assigned.lock().unwrap();
            let next = a.len() % workers;
            let w = *a.entry(id.to_string()).or_insert(next);
            drop(a);
            let _ = senders[w].send((id.to_string(), s.payload().clone()));
        })
        .wait()
        .unwrap();
    println!("ready");
    loop {
        std::thread::sleep(Duration::from_secs(3600));
    }
}

impl Drop for BridgeProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn session(endpoint: &str, transport: &str) -> zenoh::Session {
    let c = format!(
        r#"{{ mode: "peer", connect: {{ endpoints: ["{endpoint}"] }}, scouting: {{ multicast: {{ enabled: false }} }}{transport} }}"#
    );
    zenoh::open(zenoh::Config::from_json5(&c).unwrap()).wait().unwrap()
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

struct Run {
    streams: usize,
    sent: u64,
    received: usize,
    seconds: f64,
    latencies_ms: Vec<f64>,
    cpu: f64,
    /// The load generator's (this process's) CPU seconds over the same time.
    generator_cpu: f64,
    /// The bridge's counters; none from the echo node.
    stats: Option<serde_json::Value>,
}

fn stats(z: &zenoh::Session) -> serde_json::Value {
    for _ in 0..5 {
        // At interactive-high priority, which the reply takes: ahead of the corrections.
        let replies = z
            .get("fdi/bridge/bench/stats")
            .priority(zenoh::qos::Priority::InteractiveHigh)
            .wait()
            .unwrap();
        match replies.recv().map(|r| r.into_result()) {
            Ok(Ok(s)) => return serde_json::from_slice(&s.payload().to_bytes()).unwrap(),
            Ok(Err(e)) => eprintln!(
                "no answer from the bridge's stats ({:?}), asking again",
                e.payload().try_to_string()
            ),
            Err(e) => eprintln!("no answer from the bridge's stats ({e}), asking again"),
        }
    }
    panic!("the bridge's stats queryable does not answer")
}

/// N streams at 20 Hz for `seconds` (rate = None), or as fast as possible.
fn run(
    dir: &std::path::Path,
    streams: usize,
    seconds: f64,
    paced: Option<usize>,
    time_limit: Option<u64>,
    echo: bool,
    cpus: Option<&str>,
) -> Run {
    // The same transport settings for the bridge and the robots' session, if any.
    let transport = time_limit.map_or(String::new(), |ms| {
        format!(", transport: {{ link: {{ tx: {{ queue: {{ batching: {{ time_limit: {ms} }} }} }} }} }}")
    });
    let bridge = BridgeProcess::start(dir, &transport, echo, cpus);
    let z = session(&bridge.endpoint, &transport);
    let start = Instant::now();
    let latencies = Arc::new(Mutex::new(Vec::with_capacity(streams * (seconds / TS) as usize + 16)));
    let lat = latencies.clone();
    let origin = start;
    let _sub = z
        .declare_subscriber("robot/*/pose/corrected")
        .callback(move |s| {
            if let Ok(r) = payload::decode(s.payload()) {
                // The warm-up (streams created, keys declared) is not measured.
                if r.seq.is_some_and(|k| k >= WARMUP_SAMPLES) {
                    let now = origin.elapsed().as_secs_f64();
                    lat.lock().unwrap().push((now - r.time) * 1e3);
                }
            }
        })
        .wait()
        .unwrap();
    let publishers: Vec<_> = (0..streams)
        .map(|i| {
            // A robot's publisher on its declared key (zenoh keeps the route).
            let ke = z.declare_keyexpr(format!("robot/s{i}/pose/measured")).wait().unwrap();
            z.declare_publisher(ke).wait().unwrap()
        })
        .collect();
    // The robots' side of the corrected keys, declared too (each robot reads its own).
    let _corrected: Vec<_> = (0..streams)
        .map(|i| z.declare_keyexpr(format!("robot/s{i}/pose/corrected")).wait().unwrap())
        .collect();
    std::thread::sleep(Duration::from_millis(1000));
    let mut cpu0 = bridge.cpu_seconds();
    let mut generator0 = cpu_seconds("self");
    let warmup = WARMUP_SAMPLES as f64 * TS;
    let seconds = seconds + warmup;
    let mut t0 = Instant::now();
    let start_of_run = t0;
    let mut sent = 0u64;
    let mut k = 0u64;
    let mut measuring = false;
    // Paced: the streams are spread over `slots` instants of each sample period, as robots
    // that are not synchronised with each other would be.
    let slots = paced.unwrap_or(1);
    while start_of_run.elapsed().as_secs_f64() < seconds {
        if !measuring && k == WARMUP_SAMPLES {
            measuring = true;
            cpu0 = bridge.cpu_seconds();
            generator0 = cpu_seconds("self");
            sent = 0;
            t0 = Instant::now();
        }
        for slot in 0..slots {
            if paced.is_some() {
                let at = start_of_run + Duration::from_secs_f64((k as f64 + slot as f64 / slots as f64) * TS);
                std::thread::sleep(at.saturating_duration_since(Instant::now()));
            }
            for (i, p) in publishers.iter().enumerate().skip(slot).step_by(slots) {
                let y = 0.035 * k as f64 + 0.001 * i as f64;
                let now = origin.elapsed().as_secs_f64();
                p.put(payload::corrected(Some(k), now, y)).wait().unwrap();
                sent += 1;
            }
        }
        k += 1;
    }
    let elapsed = t0.elapsed().as_secs_f64();
    // Let the last samples come back.
    let deadline = Instant::now() + Duration::from_secs(3);
    while latencies.lock().unwrap().len() < sent as usize && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    let cpu = bridge.cpu_seconds() - cpu0;
    let generator_cpu = cpu_seconds("self") - generator0;
    let stats = (!echo).then(|| stats(&z));
    let mut l = latencies.lock().unwrap().clone();
    l.sort_by(f64::total_cmp);
    let received = l.len();
    drop(publishers);
    z.close().wait().unwrap();
    Run {
        streams,
        sent,
        received,
        seconds: elapsed,
        latencies_ms: l,
        cpu,
        generator_cpu,
        stats,
    }
}

fn main() {
    let argv: Vec<String> = std::env::args().collect();
    if argv.get(1).map(String::as_str) == Some(ECHO_NODE) {
        return serve_echo(&argv[2], argv.get(3).map_or("", String::as_str));
    }
    let a = args();
    let dir = std::env::temp_dir().join(format!("fdi-bridge-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let node = if a.echo {
        "the echo node (no filter)"
    } else {
        "fdi-bridge"
    };
    println!("{node} under load: sequenced f64 streams at 20 Hz, {cores} cores shared with the load generator");
    println!();
    println!("| streams | sent/s | corrected back/s | p50 ms | p99 ms | max ms | dropped | missed | bridge (or echo) CPU % | CPU µs per sample | load generator CPU µs per sample |");
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut runs: Vec<(Run, bool)> = a
        .streams
        .iter()
        .map(|&n| {
            let r = run(
                &dir,
                n,
                a.seconds,
                Some(a.slots),
                a.time_limit,
                a.echo,
                a.bridge_cpus.as_deref(),
            );
            (r, true)
        })
        .collect();
    if a.saturate > 0.0 {
        let r = run(
            &dir,
            1000,
            a.saturate,
            None,
            a.time_limit,
            a.echo,
            a.bridge_cpus.as_deref(),
        );
        runs.push((r, false));
    }
    for (r, paced) in &runs {
        let counter = |name: &str| r.stats.as_ref().map_or("–".into(), |s| s["totals"][name].to_string());
        let l = &r.latencies_ms;
        let per_sample = |cpu: f64| 1e6 * cpu / (r.sent.max(1) as f64);
        println!(
            "| {}{} | {:.0} | {:.0} | {:.3} | {:.3} | {:.2} | {} | {} | {:.0} | {:.1} | {:.1} |",
            r.streams,
            if *paced { "" } else { " (unpaced)" },
            r.sent as f64 / r.seconds,
            r.received as f64 / r.seconds,
            percentile(l, 0.5),
            percentile(l, 0.99),
            l.last().copied().unwrap_or(f64::NAN),
            counter("dropped"),
            counter("missed"),
            100.0 * r.cpu / r.seconds,
            per_sample(r.cpu),
            per_sample(r.generator_cpu),
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
