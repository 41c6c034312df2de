//! The example deployment (`bridge/deploy/`) on loopback: a router with mutual TLS and
//! access control, the bridge and the robots as its clients. A certificate from another CA
//! cannot connect; a node with a valid certificate that the access control does not name,
//! and a robot putting where only the bridge may, reach nobody; the robots' own traffic
//! goes through. Certificates are made at test time. The same with user and password
//! instead of certificates.

#[path = "../examples/make_certs.rs"]
mod make_certs;

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use fdi_bridge::payload;
use fdi_bridge::{Bridge, BridgeConfig};
use serde_json::{json, Value};
use zenoh::{Session, Wait};

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port()
}

fn deploy(file: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("deploy").join(file);
    json5::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap()
}

fn path(dir: &Path, file: &str) -> String {
    dir.join(file).to_string_lossy().into_owned()
}

/// A client's TLS section: trusts `ca.pem`, presents `name`'s certificate.
fn client_tls(dir: &Path, name: &str) -> Value {
    json!({
        "root_ca_certificate": path(dir, "ca.pem"),
        "connect_certificate": path(dir, &format!("{name}.pem")),
        "connect_private_key": path(dir, &format!("{name}-key.pem")),
        "enable_mtls": true,
    })
}

fn client(endpoint: &str, tls: Value) -> zenoh::Result<Session> {
    let mut c = deploy("robot.json5");
    c["connect"] = json!({ "endpoints": [endpoint], "timeout_ms": 3000, "exit_on_failure": true });
    c["transport"]["link"]["tls"] = tls;
    zenoh::open(zenoh::Config::from_json5(&c.to_string()).unwrap()).wait()
}

struct Certs {
    dir: PathBuf,
}

impl Certs {
    fn make() -> Certs {
        let dir = std::env::temp_dir().join(format!("fdi-bridge-security-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let ca = make_certs::make_ca(&dir, "ca.pem", "fdi test CA").unwrap();
        for name in ["router", "fdi-bridge", "robot-1", "robot-2", "intruder"] {
            make_certs::make_cert(&dir, name, &ca).unwrap();
        }
        // The rogue: a certificate that claims to be the bridge, from a CA of its own.
        let rogue_dir = dir.join("rogue");
        let rogue_ca = make_certs::make_ca(&rogue_dir, "ca.pem", "rogue CA").unwrap();
        make_certs::make_cert(&rogue_dir, "fdi-bridge", &rogue_ca).unwrap();
        Certs { dir }
    }
}

impl Drop for Certs {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn wait_until(timeout: Duration, mut done: impl FnMut() -> bool) -> bool {
    let end = Instant::now() + timeout;
    while Instant::now() < end {
        if done() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    done()
}

#[test]
fn under_the_example_router_only_the_robots_and_the_bridge_get_through() {
    let certs = Certs::make();
    let dir = &certs.dir;
    let endpoint = format!("tls/127.0.0.1:{}", free_port());

    let mut r = deploy("router.json5");
    r["listen"]["endpoints"] = json!([endpoint]);
    let tls = &mut r["transport"]["link"]["tls"];
    tls["root_ca_certificate"] = json!(path(dir, "ca.pem"));
    tls["listen_certificate"] = json!(path(dir, "router.pem"));
    tls["listen_private_key"] = json!(path(dir, "router-key.pem"));

    let mut b: BridgeConfig = serde_json::from_value(deploy("bridge.json5")).unwrap();
    b.zenoh["connect"]["endpoints"] = json!([endpoint]);
    b.zenoh["transport"]["link"]["tls"] = client_tls(dir, "fdi-bridge");

    let rogue_tls = json!({
        "root_ca_certificate": path(dir, "ca.pem"),
        "connect_certificate": path(&dir.join("rogue"), "fdi-bridge.pem"),
        "connect_private_key": path(&dir.join("rogue"), "fdi-bridge-key.pem"),
        "enable_mtls": true,
    });
    check_traffic(r, b, &|name| client(&endpoint, client_tls(dir, name)), &|| {
        client(&endpoint, rogue_tls.clone())
    });
}

/// The documented alternative: user and password instead of certificates (plain TCP here),
/// the access control's subjects named by user.
#[test]
fn with_user_and_password_only_the_robots_and_the_bridge_get_through() {
    let dir = std::env::temp_dir().join(format!("fdi-bridge-usrpwd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let dictionary = dir.join("users.txt");
    let users = ["fdi-bridge", "robot-1", "robot-2", "intruder"];
    let password = |u: &str| format!("{u}-secret");
    let lines: Vec<String> = users.iter().map(|u| format!("{u}:{}", password(u))).collect();
    std::fs::write(&dictionary, lines.join("\n") + "\n").unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());

    let mut r = deploy("router.json5");
    r["listen"]["endpoints"] = json!([endpoint]);
    r["transport"] = json!({ "auth": { "usrpwd": { "dictionary_file": dictionary.to_string_lossy() } } });
    for subject in r["access_control"]["subjects"].as_array_mut().unwrap() {
        let names = subject["cert_common_names"].take();
        subject.as_object_mut().unwrap().remove("cert_common_names");
        subject["usernames"] = names;
    }
    let usrpwd = |user: &str, pass: &str| json!({ "auth": { "usrpwd": { "user": user, "password": pass } } });
    let connect = |user: &str, pass: &str| -> zenoh::Result<Session> {
        let mut c = deploy("robot.json5");
        c["connect"] = json!({ "endpoints": [endpoint], "timeout_ms": 3000, "exit_on_failure": true });
        c["transport"] = usrpwd(user, pass);
        zenoh::open(zenoh::Config::from_json5(&c.to_string()).unwrap()).wait()
    };

    let mut b: BridgeConfig = serde_json::from_value(deploy("bridge.json5")).unwrap();
    b.zenoh["connect"]["endpoints"] = json!([endpoint]);
    b.zenoh["transport"] = usrpwd("fdi-bridge", &password("fdi-bridge"));

    check_traffic(r, b, &|user| connect(user, &password(user)), &|| {
        connect("fdi-bridge", "guessed")
    });
    let _ = std::fs::remove_dir_all(&dir);
}

/// Under `router`: the bridge and the robots `robot-1` and `robot-2`, a node the access
/// control does not name (`intruder`) and one that must not get in at all (`rogue`).
fn check_traffic(
    router: Value,
    mut b: BridgeConfig,
    connect: &dyn Fn(&str) -> zenoh::Result<Session>,
    rogue: &dyn Fn() -> zenoh::Result<Session>,
) {
    let router = zenoh::open(zenoh::Config::from_json5(&router.to_string()).unwrap())
        .wait()
        .unwrap();
    b.filter.use_aux_rate = false;
    let bridge_session = zenoh::open(b.zenoh_config().unwrap()).wait().unwrap();
    let bridge = Bridge::start(b, bridge_session.clone()).unwrap();

    let robot = connect("robot-1").unwrap();
    let other_robot = connect("robot-2").unwrap();
    let intruder = connect("intruder").unwrap();
    assert!(rogue().is_err(), "the rogue must not connect");

    let corrected = Arc::new(Mutex::new(Vec::new()));
    let seen = corrected.clone();
    let _sub = robot
        .declare_subscriber("robot/r1/pose/corrected")
        .callback(move |s| seen.lock().unwrap().push(payload::decode(s.payload()).map(|r| r.value)))
        .wait()
        .unwrap();
    // What the intruder would read if it could: the robots' measurements and the bridge's
    // corrections (its own puts, 999, come back to it locally and are not counted).
    let stolen = Arc::new(Mutex::new(0usize));
    let count = stolen.clone();
    let _spy = intruder
        .declare_subscriber("robot/**")
        .callback(move |s| {
            if payload::decode(s.payload()).map_or(true, |r| r.value != 999.0) {
                *count.lock().unwrap() += 1
            }
        })
        .wait()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1000));

    for k in 0..40u64 {
        let y = 0.035 * k as f64;
        robot
            .put(
                "robot/r1/pose/measured",
                payload::corrected(Some(k), 0.05 * k as f64, y),
            )
            .wait()
            .unwrap();
        if k % 4 == 0 {
            // Fakes: a measurement and a correction from the intruder, a correction from a
            // robot; each would show as 999 or 777 at the robot or in the bridge's counters.
            let fake = payload::corrected(Some(k), 0.05 * k as f64, 999.0);
            intruder.put("robot/r1/pose/measured", fake.clone()).wait().unwrap();
            intruder.put("robot/r1/pose/corrected", fake).wait().unwrap();
            intruder
                .put("robot/r9/pose/measured", payload::corrected(None, f64::NAN, 999.0))
                .wait()
                .unwrap();
            let fake = payload::corrected(Some(k), 0.05 * k as f64, 777.0);
            other_robot.put("robot/r1/pose/corrected", fake).wait().unwrap();
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(
        wait_until(Duration::from_secs(10), || corrected.lock().unwrap().len() >= 40),
        "the robot's own corrections arrive: {:?}",
        corrected.lock().unwrap()
    );
    std::thread::sleep(Duration::from_millis(500));
    let got: Vec<f64> = corrected.lock().unwrap().iter().map(|r| *r.as_ref().unwrap()).collect();
    assert_eq!(
        got.len(),
        40,
        "only the bridge's 40 corrections reach the robot: {got:?}"
    );
    for (k, y) in got.iter().enumerate() {
        assert!((y - 0.035 * k as f64).abs() < 1e-12, "sample {k}: {y}");
    }
    let stats = bridge.shared.stats();
    assert_eq!(
        stats["streams"], 1,
        "the intruder's stream r9 never reached the bridge: {stats}"
    );
    assert_eq!(stats["per_stream"]["r1"]["received"], 40, "{stats}");
    assert_eq!(stats["per_stream"]["r1"]["late"], 0, "{stats}");
    assert_eq!(*stolen.lock().unwrap(), 0, "the intruder reads nothing");

    drop(bridge);
    for s in [robot, other_robot, intruder, bridge_session, router] {
        s.close().wait().unwrap();
    }
}
