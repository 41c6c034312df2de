//! The command line: the effective configuration, and a bad configuration refused with a
//! message before any zenoh session opens.

use std::process::Command;

fn bridge() -> Command {
    Command::new(env!("CARGO_BIN_EXE_fdi-bridge"))
}

fn write(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("fdi-bridge-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn the_defaults_are_loopback_without_multicast_and_the_fmus_filter() {
    let out = bridge().args(["--print-config"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["zenoh"]["listen"]["endpoints"][0], "tcp/127.0.0.1:7447");
    assert_eq!(v["keys"]["measured"], "robot/*/pose/measured");
    assert_eq!(v["filter"]["max_mitigation"], 5.0);
    assert_eq!(v["filter"]["forecaster"], "least_squares");
    let out = bridge()
        .args(["--print-config", "-m", "client", "-e", "tcp/127.0.0.1:7000"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        (
            v["zenoh"]["mode"].as_str(),
            v["zenoh"]["connect"]["endpoints"][0].as_str()
        ),
        (Some("client"), Some("tcp/127.0.0.1:7000"))
    );
}

#[test]
fn a_bad_configuration_is_refused_with_a_message() {
    for (text, says) in [
        ("{ filter: { window: 1 } }", "window"),
        (
            "{ filter: { forecaster: \"learned_stack\" } }",
            "needs the learned models",
        ),
        ("{ keys: { measured: \"robot/x\" } }", "keys.measured"),
        ("{ keys: { reference: \"robot/own\" } }", "keys.reference"),
        ("{ queue_depth: 0 }", "queue_depth"),
        ("{ unknown: 1 }", "unknown"),
        ("{ not json5", "bad.json5"),
    ] {
        let path = write("bad.json5", text);
        let out = bridge()
            .args(["-c"])
            .arg(&path)
            .args(["--duration", "0"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{text}: {err}");
        assert!(err.contains(says), "{text}: expected {says:?} in {err:?}");
    }
}
