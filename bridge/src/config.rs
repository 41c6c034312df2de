//! The bridge's configuration: one JSON5 file, zenoh's own configuration under `zenoh`.

use std::path::{Path, PathBuf};

use fdi_models::FilterConfig;
use serde::{Deserialize, Serialize};

use crate::ros2::{self, Ros2Config};

/// The key expressions of the bridge. A subscribed key has exactly one `*` chunk, which
/// names the stream; a published key has `{id}` where the stream's name goes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Keys {
    /// The measurements, possibly compromised.
    pub measured: String,
    /// The independent rate of each stream (e.g. odometry), optional.
    pub rate: Option<String>,
    /// The trusted reading each stream is taken relative to, optional: the receiving
    /// robot's own position where the stream is a neighbour's (README, "Relative links").
    pub reference: Option<String>,
    /// Liveliness tokens of the publishers: a token that ends evicts its stream, optional.
    pub alive: Option<String>,
    /// The corrected measurement, one per sample.
    pub corrected: String,
    /// The full record of each sample, optional.
    pub record: Option<String>,
    /// The alarm, at each change, high priority and express.
    pub alarm: String,
    /// The status, at each change (and the bridge's own `stale`), with the alarm's QoS.
    pub status: String,
}

impl Default for Keys {
    fn default() -> Self {
        Keys {
            measured: "robot/*/pose/measured".into(),
            rate: None,
            reference: None,
            alive: Some("robot/*/alive".into()),
            corrected: "robot/{id}/pose/corrected".into(),
            record: Some("robot/{id}/pose/record".into()),
            alarm: "robot/{id}/pose/alarm".into(),
            status: "robot/{id}/pose/status".into(),
        }
    }
}

/// How payloads are encoded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Format {
    /// zenoh's native serialisation (`zenoh_ext::z_serialize`): an `f64`, or the tuple
    /// `(u64 sequence, f64 time, f64 value)`.
    Native,
    /// What `rmw_zenoh` puts on the wire ([`crate::ros2`]): the measured, rate, reference,
    /// corrected, alarm and status keys are ROS 2 topics (`PointStamped`, `Odometry`,
    /// `PointStamped`, `PointStamped`, `Bool`, `Int32`); the record stays native.
    Ros2,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BridgeConfig {
    /// The bridge's name: its liveliness token is `fdi/bridge/<name>`, its counters are
    /// served at `fdi/bridge/<name>/stats`.
    pub name: String,
    pub format: Format,
    /// The ROS 2 mode's settings (used with `format: "ros2"`).
    pub ros2: Ros2Config,
    pub keys: Keys,
    /// The settings of every stream's filter (the FMU's parameters, same names and units).
    pub filter: FilterConfig,
    /// A folder with `selection.json` and the ONNX files it names, for the learned
    /// forecasters; none: the least-squares forecaster only.
    pub models: Option<PathBuf>,
    /// Samples waiting per stream; a full queue drops its oldest sample (counted).
    pub queue_depth: usize,
    /// Threads that run the filters (0: one per core).
    pub workers: usize,
    /// Seconds without a sample after which a stream's status becomes `stale`.
    pub stale_after: f64,
    /// Seconds without a sample after which a stream is evicted (its filter dropped).
    pub evict_after: f64,
    /// Seconds of missing samples that are fed to the filter as untrusted ones; a longer
    /// gap starts the stream's filter over (counted as a restart).
    pub max_gap: f64,
    /// zenoh's own configuration (its JSON5 schema). Left out: a peer on loopback that
    /// listens on `tcp/127.0.0.1:7447`; multicast scouting is off unless this section
    /// turns it on.
    pub zenoh: serde_json::Value,
}

impl Default for BridgeConfig {
    fn default() -> Self {
        BridgeConfig {
            name: "fdi-bridge".into(),
            format: Format::Native,
            ros2: Ros2Config::default(),
            keys: Keys::default(),
            filter: FilterConfig::default(),
            models: None,
            queue_depth: 64,
            workers: 0,
            stale_after: 0.5,
            evict_after: 30.0,
            max_gap: 5.0,
            zenoh: serde_json::json!({
                "mode": "peer",
                "listen": { "endpoints": ["tcp/127.0.0.1:7447"] },
            }),
        }
    }
}

impl BridgeConfig {
    /// Reads a JSON5 file; relative `models` paths are taken from the file's folder.
    ///
    /// # Errors
    /// An unreadable file, bad JSON5, an unknown key, a value out of range.
    pub fn read(path: &Path) -> Result<BridgeConfig, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut c: BridgeConfig = json5::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        if let (Some(m), Some(dir)) = (c.models.as_mut(), path.parent()) {
            if m.is_relative() {
                *m = dir.join(&*m);
            }
        }
        c.validate()?;
        Ok(c)
    }

    /// # Errors
    /// A key expression without its one `*` (or `{id}`), a bound out of range, a ROS 2
    /// node name or namespace that is not a ROS name, filter settings the filter refuses.
    pub fn validate(&self) -> Result<(), String> {
        for (name, key) in [
            ("measured", Some(&self.keys.measured)),
            ("rate", self.keys.rate.as_ref()),
            ("reference", self.keys.reference.as_ref()),
            ("alive", self.keys.alive.as_ref()),
        ] {
            if let Some(k) = key {
                StreamPattern::new(k).map_err(|e| format!("keys.{name}: {e}"))?;
            }
        }
        for (name, key) in [
            ("corrected", Some(&self.keys.corrected)),
            ("record", self.keys.record.as_ref()),
            ("alarm", Some(&self.keys.alarm)),
            ("status", Some(&self.keys.status)),
        ] {
            if let Some(k) = key {
                if k.matches("{id}").count() != 1 {
                    return Err(format!("keys.{name}: expected one {{id}} in {k:?}"));
                }
            }
        }
        if self.queue_depth == 0 {
            return Err("queue_depth: expected >= 1".into());
        }
        for (name, v) in [
            ("stale_after", self.stale_after),
            ("evict_after", self.evict_after),
            ("max_gap", self.max_gap),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name}: expected > 0, got {v}"));
            }
        }
        self.ros2.validate()?;
        self.filter.mitigator_config().map_err(|e| format!("filter: {e}"))?;
        if !self.zenoh.is_object() {
            return Err("zenoh: expected an object (zenoh's configuration)".into());
        }
        Ok(())
    }

    /// The keys on the wire: in the ROS 2 mode the topics of `keys` become `rmw_zenoh` keys
    /// (domain first, message type and hash last); the record key stays as it is.
    pub fn wire_keys(&self) -> Keys {
        let k = &self.keys;
        match self.format {
            Format::Native => k.clone(),
            Format::Ros2 => {
                let d = self.ros2.domain;
                Keys {
                    measured: ros2::data_key(d, &k.measured, ros2::POINT_STAMPED),
                    rate: k.rate.as_deref().map(|t| ros2::data_key(d, t, ros2::ODOMETRY)),
                    reference: k
                        .reference
                        .as_deref()
                        .map(|t| ros2::data_key(d, t, ros2::POINT_STAMPED)),
                    alive: k.alive.clone(),
                    corrected: ros2::data_key(d, &k.corrected, ros2::POINT_STAMPED),
                    record: k.record.clone(),
                    alarm: ros2::data_key(d, &k.alarm, ros2::BOOL),
                    status: ros2::data_key(d, &k.status, ros2::INT32),
                }
            }
        }
    }

    /// zenoh's configuration, with multicast scouting off unless the file turns it on, and
    /// `transport.link.tx.queue.batching.time_limit` [`BATCHING_TIME_LIMIT_MS`] unless the
    /// file sets it.
    ///
    /// # Errors
    /// What zenoh says of its section.
    pub fn zenoh_config(&self) -> Result<zenoh::Config, String> {
        let mut z = self.zenoh.clone();
        if z.pointer("/transport/link/tx/queue/batching/time_limit").is_none() {
            let mut at = &mut z;
            for key in ["transport", "link", "tx", "queue", "batching"] {
                let obj = at
                    .as_object_mut()
                    .ok_or_else(|| format!("zenoh: expected {key}'s parent to be an object"))?;
                at = obj.entry(key).or_insert_with(|| serde_json::json!({}));
            }
            at.as_object_mut()
                .ok_or("zenoh: expected transport.link.tx.queue.batching to be an object")?
                .insert("time_limit".into(), BATCHING_TIME_LIMIT_MS.into());
        }
        let multicast = z
            .pointer("/scouting/multicast/enabled")
            .cloned()
            .unwrap_or(serde_json::Value::Bool(false));
        let obj = z.as_object_mut().expect("validated");
        let scouting = obj.entry("scouting").or_insert_with(|| serde_json::json!({}));
        if let Some(s) = scouting.as_object_mut() {
            let m = s.entry("multicast").or_insert_with(|| serde_json::json!({}));
            if let Some(m) = m.as_object_mut() {
                m.insert("enabled".into(), multicast);
            }
        }
        zenoh::Config::from_json5(&z.to_string()).map_err(|e| format!("zenoh: {e}"))
    }
}

/// The bridge's default for zenoh's `transport.link.tx.queue.batching.time_limit` [ms]:
/// how long a batch that is still being written may be held back under load (zenoh's own
/// default is 1). Held back, a correction waits up to that long on top of its filter step;
/// the benchmark's tail at 100–1000 streams was 0.4–1 ms lower at 0, with the same
/// saturation point (README, "The zenoh field bridge", benchmark).
pub const BATCHING_TIME_LIMIT_MS: u64 = 0;

/// A subscribed key expression and the position of the chunk that names the stream.
#[derive(Clone, Debug)]
pub struct StreamPattern {
    pub key: String,
    chunk: usize,
}

impl StreamPattern {
    /// # Errors
    /// Not exactly one chunk `*`, or a `**`.
    pub fn new(key: &str) -> Result<StreamPattern, String> {
        let chunks: Vec<&str> = key.split('/').collect();
        let stars: Vec<usize> = chunks
            .iter()
            .enumerate()
            .filter(|(_, c)| **c == "*")
            .map(|(i, _)| i)
            .collect();
        if stars.len() != 1 || key.contains("**") || chunks.iter().any(|c| c.contains('*') && *c != "*") {
            return Err(format!(
                "expected exactly one chunk \"*\" (the stream's name) in {key:?}"
            ));
        }
        Ok(StreamPattern {
            key: key.into(),
            chunk: stars[0],
        })
    }

    /// The pattern's key for one stream.
    pub fn key_for(&self, id: &str) -> String {
        let mut chunks: Vec<&str> = self.key.split('/').collect();
        chunks[self.chunk] = id;
        chunks.join("/")
    }

    /// The stream's name in a key that matches the pattern.
    pub fn stream<'k>(&self, key: &'k str) -> Option<&'k str> {
        key.split('/').nth(self.chunk).filter(|c| !c.is_empty())
    }
}

/// A published key for one stream.
pub fn key_for(template: &str, id: &str) -> String {
    template.replace("{id}", id)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_with_comments_sets_the_filter_by_the_fmu_parameter_names() {
        let dir = std::env::temp_dir().join(format!("fdi-bridge-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("bridge.json5");
        std::fs::write(
            &path,
            r#"{
                // one stream per robot
                name: "b1",
                keys: { measured: "fleet/*/x", rate: "fleet/*/v" },
                filter: { use_aux_rate: true, sample_period: 0.1 },
                models: "models",
                zenoh: { mode: "client", connect: { endpoints: ["tcp/127.0.0.1:9"] } },
            }"#,
        )
        .unwrap();
        let c = BridgeConfig::read(&path).unwrap();
        assert_eq!(c.name, "b1");
        assert!(c.filter.use_aux_rate);
        assert_eq!(c.filter.sample_period, 0.1);
        assert_eq!(c.models.as_deref(), Some(dir.join("models").as_path()));
        assert_eq!(c.keys.corrected, "robot/{id}/pose/corrected");
        let z = c.zenoh_config().unwrap();
        assert_eq!(z.get_json("scouting/multicast/enabled").unwrap(), "false");
        let limit = "transport/link/tx/queue/batching/time_limit";
        assert_eq!(z.get_json(limit).unwrap(), BATCHING_TIME_LIMIT_MS.to_string());
        // A file that sets the limit keeps it, and its other transport settings.
        std::fs::write(
            &path,
            "{ zenoh: { transport: { link: { tx: { lease: 5000, queue: { batching: { time_limit: 3 } } } } } } }",
        )
        .unwrap();
        let z = BridgeConfig::read(&path).unwrap().zenoh_config().unwrap();
        assert_eq!(z.get_json(limit).unwrap(), "3");
        assert_eq!(z.get_json("transport/link/tx/lease").unwrap(), "5000");
        std::fs::write(&path, "{ zenoh: { transport: { link: { tx: { lease: 5000 } } } } }").unwrap();
        let z = BridgeConfig::read(&path).unwrap().zenoh_config().unwrap();
        assert_eq!(z.get_json(limit).unwrap(), "0");
        assert_eq!(z.get_json("transport/link/tx/lease").unwrap(), "5000");
        std::fs::write(&path, "{ filter: { sample_perod: 1 } }").unwrap();
        assert!(BridgeConfig::read(&path).unwrap_err().contains("sample_perod"));
        std::fs::write(&path, "{ keys: { measured: \"robot/**\" } }").unwrap();
        assert!(BridgeConfig::read(&path).unwrap_err().contains("keys.measured"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_star_chunk_names_the_stream() {
        let p = StreamPattern::new("robot/*/pose/measured").unwrap();
        assert_eq!(p.stream("robot/r7/pose/measured"), Some("r7"));
        assert_eq!(p.key_for("r7"), "robot/r7/pose/measured");
        assert!(StreamPattern::new("robot/a*/x").is_err());
        assert!(StreamPattern::new("robot/x").is_err());
        assert!(StreamPattern::new("*/*/x").is_err());
        assert_eq!(key_for("robot/{id}/pose/corrected", "r7"), "robot/r7/pose/corrected");
    }
}
