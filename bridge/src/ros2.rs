//! The ROS 2 mode: what `rmw_zenoh` puts on the wire, for the few message types the bridge
//! speaks.
//!
//! - key: `<domain>/<topic without its leading "/">/<DDS type name>/<type hash>`;
//! - payload: CDR (XCDR1) after a 4-byte encapsulation header (`00 01 00 00`, little
//!   endian; big-endian input, `00 00 00 00`, is read too);
//! - attachment (33 bytes, required by `rmw_zenoh` subscribers): `i64` sequence number,
//!   `i64` source timestamp [ns], the GID as a length byte (16) and 16 bytes, little endian.
//!
//! In: `geometry_msgs/msg/PointStamped` (the measured coordinate is one of x, y, z) and
//! `nav_msgs/msg/Odometry` (the rate). Out: `PointStamped` (the input with that coordinate
//! corrected, its header kept), `std_msgs/msg/Bool` (alarm), `std_msgs/msg/Int32` (status).
//! The type hashes are RIHS01 (REP 2011), recomputed from the type definitions by
//! `cosim-tests/test_bridge_ros2.py`.
//!
//! The ROS graph ([`GraphNode`]): `rmw_zenoh` learns of nodes, publishers and subscriptions
//! from liveliness tokens, one per entity, while it exists:
//!
//! `@ros2_lv/<domain>/<zid>/<node id>/<entity id>/<kind>/<enclave>/<namespace>/<node name>`
//! and, for a publisher or subscription, `/<topic>/<DDS type>/<type hash>/<QoS>` after it.
//!
//! - `zid`: the session's zenoh id as zenoh prints it (lowercase hex of the little-endian
//!   u128, no leading zeros);
//! - ids: decimal, one counter per session; a node's own token has its id twice;
//! - kind: `NN` node, `MP` publisher, `MS` subscription (`SS` service, `SC` client);
//! - names are absolute with every `/` written `%`: the enclave `/` and the root namespace
//!   are `%`, the topic `/robot/r1/pose/corrected` is `%robot%r1%pose%corrected`;
//! - QoS: [`qos_string`].
//!
//! This is the layout of `rmw_zenoh_cpp` on zenoh 1.x (its Jazzy, Kilted and Rolling
//! releases since early 2025), as read from its `liveliness_utils.cpp` and `qos.cpp`. The
//! Rolling sources of 2024, on zenoh-c 0.11, printed the zid byte by byte (each in hex
//! without padding); the default durability was transient local until rmw_zenoh PR 521
//! (March 2025, backported to Jazzy), which is why [`qos_string`] writes it out.

use serde::{Deserialize, Serialize};

/// A message type as `rmw_zenoh` names it in keys.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RosType {
    pub dds_name: &'static str,
    pub hash: &'static str,
}

pub const POINT_STAMPED: RosType = RosType {
    dds_name: "geometry_msgs::msg::dds_::PointStamped_",
    hash: "RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897",
};
pub const ODOMETRY: RosType = RosType {
    dds_name: "nav_msgs::msg::dds_::Odometry_",
    hash: "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0",
};
pub const BOOL: RosType = RosType {
    dds_name: "std_msgs::msg::dds_::Bool_",
    hash: "RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9",
};
pub const INT32: RosType = RosType {
    dds_name: "std_msgs::msg::dds_::Int32_",
    hash: "RIHS01_b6578ded3c58c626cfe8d1a6fb6e04f706f97e9f03d2727c9ff4e74b1cef0deb",
};

/// The zenoh key of a topic (given without the domain and the type, as in the bridge's
/// `keys`) for one message type.
pub fn data_key(domain: u32, topic: &str, ty: RosType) -> String {
    format!("{domain}/{}/{}/{}", topic.trim_matches('/'), ty.dds_name, ty.hash)
}

/// Which coordinate of a `PointStamped` is the measured quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Axis {
    X,
    Y,
    Z,
}

/// What of an `Odometry` is the rate of the measured quantity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum RateFrom {
    /// The twist's linear x as it is (in the child frame).
    #[serde(rename = "twist.linear.x")]
    TwistX,
    #[serde(rename = "twist.linear.y")]
    TwistY,
    /// The twist's linear velocity turned into the pose's frame by the pose's yaw: the rate
    /// of the pose's x (for a robot on a plane).
    #[serde(rename = "world.x")]
    WorldX,
    #[serde(rename = "world.y")]
    WorldY,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Ros2Config {
    /// `ROS_DOMAIN_ID`.
    pub domain: u32,
    pub axis: Axis,
    pub rate_from: RateFrom,
    /// The node the bridge appears as in the ROS graph.
    pub node_name: String,
    /// The node's namespace: `""` (the root), or segments such as `/fleet/a`.
    pub namespace: String,
}

impl Default for Ros2Config {
    fn default() -> Self {
        Ros2Config {
            domain: 0,
            axis: Axis::X,
            rate_from: RateFrom::WorldX,
            node_name: "fdi_bridge".into(),
            namespace: String::new(),
        }
    }
}

/// A ROS name token: letters, digits and underscores, not starting with a digit.
fn valid_ros_token(s: &str) -> bool {
    !s.is_empty()
        && !s.starts_with(|c: char| c.is_ascii_digit())
        && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

impl Ros2Config {
    /// # Errors
    /// A node name or a namespace segment that is not a ROS name.
    pub fn validate(&self) -> Result<(), String> {
        if !valid_ros_token(&self.node_name) {
            return Err(format!(
                "ros2.node_name: expected letters, digits and '_', not starting with a digit, got {:?}",
                self.node_name
            ));
        }
        let ns = self.namespace.strip_prefix('/').unwrap_or(&self.namespace);
        if !ns.is_empty() && !ns.split('/').all(valid_ros_token) {
            return Err(format!(
                "ros2.namespace: expected \"\" or segments of letters, digits and '_' (not starting with a digit) such as \"/fleet/a\", got {:?}",
                self.namespace
            ));
        }
        Ok(())
    }

    /// The namespace as ROS writes it: `/`, or `/a/b`.
    pub fn namespace_path(&self) -> String {
        format!("/{}", self.namespace.trim_start_matches('/'))
    }
}

/// An endpoint's history.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum History {
    KeepLast(usize),
    KeepAll,
}

/// `rmw_zenoh`'s default depth: a token leaves out a depth equal to it (as 0, "the
/// middleware's default", which it becomes).
pub const RMW_ZENOH_DEFAULT_DEPTH: usize = 42;

/// The QoS field of a token for a reliable, volatile endpoint with infinite deadline,
/// lifespan and lease and automatic liveliness:
/// `<reliability>:<durability>:<history>,<depth>:<deadline s>,<ns>:<lifespan s>,<ns>:<liveliness>,<lease s>,<ns>`
/// with the `rmw_qos_*_policy_t` values in decimal. `rmw_zenoh` leaves a field empty where
/// it is its default (reliable, volatile, keep last, depth 42, infinite, automatic); the
/// durability is written all the same (`2`, volatile), so that the releases whose default
/// was transient local read it right too. Keep last 10: `:2:,10:,:,:,,`; keep all:
/// `:2:2,:,:,:,,`.
pub fn qos_string(history: History) -> String {
    let kind = if history == History::KeepAll { "2" } else { "" };
    let depth = match history {
        History::KeepLast(d) if d != 0 && d != RMW_ZENOH_DEFAULT_DEPTH => d.to_string(),
        _ => String::new(),
    };
    format!(":2:{kind},{depth}:,:,:,,")
}

/// The kind of a graph entity, as its token names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EntityKind {
    Node,
    Publisher,
    Subscription,
    Service,
    Client,
}

impl EntityKind {
    pub fn code(self) -> &'static str {
        match self {
            EntityKind::Node => "NN",
            EntityKind::Publisher => "MP",
            EntityKind::Subscription => "MS",
            EntityKind::Service => "SS",
            EntityKind::Client => "SC",
        }
    }
}

/// A ROS name with its `/` written `%` (absolute: a leading `/` is added where missing).
fn mangle(name: &str) -> String {
    format!("/{}", name.trim_matches('/')).replace('/', "%")
}

/// The bridge as a node of the ROS graph: what every token of its session starts with.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GraphNode {
    pub domain: u32,
    /// The session's zenoh id, as zenoh prints it.
    pub zid: String,
    pub id: u64,
    /// `/` or `/a/b`.
    pub namespace: String,
    pub name: String,
}

impl GraphNode {
    fn prefix(&self, id: u64, kind: EntityKind) -> String {
        // The enclave: rcl's default, `/`.
        format!(
            "@ros2_lv/{}/{}/{}/{id}/{}/%/{}/{}",
            self.domain,
            self.zid,
            self.id,
            kind.code(),
            mangle(&self.namespace),
            self.name
        )
    }

    /// The node's own token.
    pub fn token(&self) -> String {
        self.prefix(self.id, EntityKind::Node)
    }

    /// The token of one of the node's publishers or subscriptions (`topic` with or without
    /// its leading `/`).
    pub fn entity_token(&self, id: u64, kind: EntityKind, topic: &str, ty: RosType, history: History) -> String {
        format!(
            "{}/{}/{}/{}/{}",
            self.prefix(id, kind),
            mangle(topic),
            ty.dds_name,
            ty.hash,
            qos_string(history)
        )
    }
}

/// A CDR payload that does not hold the expected message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BadCdr;

struct Reader<'a> {
    body: &'a [u8],
    pos: usize,
    little: bool,
}

impl<'a> Reader<'a> {
    fn new(bytes: &'a [u8]) -> Result<Reader<'a>, BadCdr> {
        let little = match bytes.get(..4) {
            Some([0, 1, _, _]) => true,
            Some([0, 0, _, _]) => false,
            _ => return Err(BadCdr),
        };
        Ok(Reader {
            body: &bytes[4..],
            pos: 0,
            little,
        })
    }

    fn take<const N: usize>(&mut self) -> Result<[u8; N], BadCdr> {
        self.pos = self.pos.next_multiple_of(N);
        let b = self.body.get(self.pos..self.pos + N).ok_or(BadCdr)?;
        self.pos += N;
        let mut a: [u8; N] = b.try_into().map_err(|_| BadCdr)?;
        if !self.little {
            a.reverse();
        }
        Ok(a)
    }

    fn u32(&mut self) -> Result<u32, BadCdr> {
        self.take::<4>().map(u32::from_le_bytes)
    }

    fn i32(&mut self) -> Result<i32, BadCdr> {
        self.take::<4>().map(i32::from_le_bytes)
    }

    fn f64(&mut self) -> Result<f64, BadCdr> {
        self.take::<8>().map(f64::from_le_bytes)
    }

    /// A CDR string: length with the terminating NUL, the bytes, the NUL.
    fn string(&mut self) -> Result<String, BadCdr> {
        let n = self.u32()? as usize;
        if n == 0 {
            return Err(BadCdr);
        }
        let b = self.body.get(self.pos..self.pos + n).ok_or(BadCdr)?;
        self.pos += n;
        if b[n - 1] != 0 {
            return Err(BadCdr);
        }
        String::from_utf8(b[..n - 1].to_vec()).map_err(|_| BadCdr)
    }

    fn skip_f64s(&mut self, n: usize) -> Result<(), BadCdr> {
        for _ in 0..n {
            self.f64()?;
        }
        Ok(())
    }
}

struct Writer {
    out: Vec<u8>,
}

impl Writer {
    fn new() -> Writer {
        Writer { out: vec![0, 1, 0, 0] }
    }

    fn align(&mut self, n: usize) {
        while !(self.out.len() - 4).is_multiple_of(n) {
            self.out.push(0);
        }
    }

    fn u32(&mut self, x: u32) {
        self.align(4);
        self.out.extend_from_slice(&x.to_le_bytes());
    }

    fn i32(&mut self, x: i32) {
        self.align(4);
        self.out.extend_from_slice(&x.to_le_bytes());
    }

    fn f64(&mut self, x: f64) {
        self.align(8);
        self.out.extend_from_slice(&x.to_le_bytes());
    }

    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.out.extend_from_slice(s.as_bytes());
        self.out.push(0);
    }
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    pub sec: i32,
    pub nanosec: u32,
    pub frame_id: String,
}

impl Header {
    fn read(r: &mut Reader) -> Result<Header, BadCdr> {
        Ok(Header {
            sec: r.i32()?,
            nanosec: r.u32()?,
            frame_id: r.string()?,
        })
    }

    fn write(&self, w: &mut Writer) {
        w.i32(self.sec);
        w.u32(self.nanosec);
        w.string(&self.frame_id);
    }

    /// Seconds.
    pub fn time(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}

/// `geometry_msgs/msg/PointStamped`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointStamped {
    pub header: Header,
    pub point: [f64; 3],
}

impl PointStamped {
    pub fn decode(bytes: &[u8]) -> Result<PointStamped, BadCdr> {
        let mut r = Reader::new(bytes)?;
        Ok(PointStamped {
            header: Header::read(&mut r)?,
            point: [r.f64()?, r.f64()?, r.f64()?],
        })
    }

    pub fn encode(&self) -> Vec<u8> {
        let mut w = Writer::new();
        self.header.write(&mut w);
        for x in self.point {
            w.f64(x);
        }
        w.out
    }

    pub fn get(&self, axis: Axis) -> f64 {
        self.point[axis as usize]
    }

    pub fn with(&self, axis: Axis, value: f64) -> PointStamped {
        let mut p = self.clone();
        p.point[axis as usize] = value;
        p
    }
}

/// What the bridge reads of a `nav_msgs/msg/Odometry`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Odometry {
    pub header: Header,
    /// Orientation quaternion x, y, z, w.
    pub orientation: [f64; 4],
    /// Linear velocity in the child frame.
    pub linear: [f64; 3],
}

impl Odometry {
    pub fn decode(bytes: &[u8]) -> Result<Odometry, BadCdr> {
        let mut r = Reader::new(bytes)?;
        let header = Header::read(&mut r)?;
        let _child_frame_id = r.string()?;
        r.skip_f64s(3)?; // position
        let orientation = [r.f64()?, r.f64()?, r.f64()?, r.f64()?];
        r.skip_f64s(36)?; // pose covariance
        let linear = [r.f64()?, r.f64()?, r.f64()?];
        r.skip_f64s(3 + 36)?; // angular, twist covariance
        Ok(Odometry {
            header,
            orientation,
            linear,
        })
    }

    /// The rate the configuration names.
    pub fn rate(&self, from: RateFrom) -> f64 {
        let [qx, qy, qz, qw] = self.orientation;
        let [vx, vy, _] = self.linear;
        match from {
            RateFrom::TwistX => vx,
            RateFrom::TwistY => vy,
            RateFrom::WorldX | RateFrom::WorldY => {
                let yaw = (2.0 * (qw * qz + qx * qy)).atan2(1.0 - 2.0 * (qy * qy + qz * qz));
                let (s, c) = yaw.sin_cos();
                if from == RateFrom::WorldX {
                    vx * c - vy * s
                } else {
                    vx * s + vy * c
                }
            }
        }
    }

    /// For tests and simulators: an odometry message with these fields and the rest zero.
    pub fn encode(&self, child_frame_id: &str) -> Vec<u8> {
        let mut w = Writer::new();
        self.header.write(&mut w);
        w.string(child_frame_id);
        for _ in 0..3 {
            w.f64(0.0);
        }
        for q in self.orientation {
            w.f64(q);
        }
        for _ in 0..36 {
            w.f64(0.0);
        }
        for v in self.linear {
            w.f64(v);
        }
        for _ in 0..(3 + 36) {
            w.f64(0.0);
        }
        w.out
    }
}

/// `std_msgs/msg/Bool`.
pub fn encode_bool(b: bool) -> Vec<u8> {
    vec![0, 1, 0, 0, b as u8]
}

/// `std_msgs/msg/Int32`.
pub fn encode_i32(x: i32) -> Vec<u8> {
    let mut w = Writer::new();
    w.i32(x);
    w.out
}

/// The attachment `rmw_zenoh` puts on every sample.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Attachment {
    pub sequence_number: i64,
    /// Nanoseconds since the epoch.
    pub source_timestamp: i64,
    pub gid: [u8; 16],
}

impl Attachment {
    pub const LEN: usize = 33;

    pub fn encode(&self) -> Vec<u8> {
        let mut v = Vec::with_capacity(Self::LEN);
        v.extend_from_slice(&self.sequence_number.to_le_bytes());
        v.extend_from_slice(&self.source_timestamp.to_le_bytes());
        v.push(16);
        v.extend_from_slice(&self.gid);
        v
    }

    pub fn decode(b: &[u8]) -> Option<Attachment> {
        if b.len() != Self::LEN || b[16] != 16 {
            return None;
        }
        Some(Attachment {
            sequence_number: i64::from_le_bytes(b[0..8].try_into().ok()?),
            source_timestamp: i64::from_le_bytes(b[8..16].try_into().ok()?),
            gid: b[17..33].try_into().ok()?,
        })
    }
}

/// `rmw_zenoh`'s GID of a graph entity: the XXH3 128-bit hash of its liveliness token's
/// key, the low 64 bits first, each half in the byte order of the machine (little endian on
/// the platforms the bridge is built for), as rmw_zenoh_cpp copies them.
pub fn gid_of_token(token: &str) -> [u8; 16] {
    let h = xxhash_rust::xxh3::xxh3_128(token.as_bytes());
    let mut g = [0u8; 16];
    g[..8].copy_from_slice(&(h as u64).to_ne_bytes());
    g[8..].copy_from_slice(&((h >> 64) as u64).to_ne_bytes());
    g
}

/// A GID for a publisher without a graph token (no graph node configured): 16 bytes of a
/// hash of the bridge's zenoh id and the key (FNV-1a, 64 bits, twice with different
/// offsets).
pub fn gid_for(zid: &str, key: &str) -> [u8; 16] {
    let fnv = |seed: u64| {
        let mut h = 0xcbf2_9ce4_8422_2325u64 ^ seed;
        for b in zid.bytes().chain([0]).chain(key.bytes()) {
            h = (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3);
        }
        h
    };
    let mut g = [0u8; 16];
    g[..8].copy_from_slice(&fnv(0).to_le_bytes());
    g[8..].copy_from_slice(&fnv(0x9e37_79b9_7f4a_7c15).to_le_bytes());
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_stamped_round_trips_with_cdr_alignment() {
        let p = PointStamped {
            header: Header {
                sec: 12,
                nanosec: 500_000_000,
                frame_id: "map".into(),
            },
            point: [1.5, -2.0, 0.25],
        };
        let b = p.encode();
        // Encapsulation 4, then sec 0..4, nanosec 4..8, length 8..12, "map\0" 12..16 of the
        // body: x starts at body offset 16, already 8-aligned.
        assert_eq!(&b[..4], &[0, 1, 0, 0]);
        assert_eq!(b.len(), 4 + 16 + 24);
        assert_eq!(&b[16..20], b"map\0");
        assert_eq!(&b[20..28], &1.5f64.to_le_bytes());
        // "odom\0" ends at body offset 17: seven bytes of padding before x at 24.
        let q = PointStamped {
            header: Header {
                frame_id: "odom".into(),
                ..p.header.clone()
            },
            ..p.clone()
        };
        let c = q.encode();
        assert_eq!((c.len(), &c[21..28]), (4 + 24 + 24, &[0u8; 7][..]));
        assert_eq!(&c[28..36], &1.5f64.to_le_bytes());
        assert_eq!(PointStamped::decode(&c).unwrap(), q);
        assert_eq!(PointStamped::decode(&b).unwrap(), p);
        assert_eq!(p.header.time(), 12.5);
        assert_eq!(p.with(Axis::Y, 7.0).get(Axis::Y), 7.0);
    }

    #[test]
    fn big_endian_input_is_read() {
        let mut b = vec![0u8, 0, 0, 0];
        b.extend_from_slice(&3i32.to_be_bytes());
        b.extend_from_slice(&0u32.to_be_bytes());
        b.extend_from_slice(&1u32.to_be_bytes());
        b.push(0);
        b.extend_from_slice(&[0; 3]);
        for x in [1.0f64, 2.0, 3.0] {
            b.extend_from_slice(&x.to_be_bytes());
        }
        let p = PointStamped::decode(&b).unwrap();
        assert_eq!(
            (p.header.sec, p.header.frame_id.as_str(), p.point),
            (3, "", [1.0, 2.0, 3.0])
        );
    }

    #[test]
    fn garbage_is_bad_cdr_not_a_panic() {
        let good = PointStamped::default().encode();
        for n in 0..good.len() {
            assert_eq!(PointStamped::decode(&good[..n]), Err(BadCdr), "{n} bytes");
        }
        let mut huge = good.clone();
        huge[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        assert_eq!(PointStamped::decode(&huge), Err(BadCdr));
        assert_eq!(PointStamped::decode(&[9, 9, 9, 9, 1, 2, 3]), Err(BadCdr));
        assert_eq!(Odometry::decode(&good), Err(BadCdr));
    }

    #[test]
    fn odometry_gives_the_rate_in_the_pose_frame() {
        let yaw = std::f64::consts::FRAC_PI_2;
        let o = Odometry {
            header: Header::default(),
            orientation: [0.0, 0.0, (yaw / 2.0).sin(), (yaw / 2.0).cos()],
            linear: [0.7, 0.0, 0.0],
        };
        let d = Odometry::decode(&o.encode("base_link")).unwrap();
        assert_eq!(d, o);
        assert_eq!(d.rate(RateFrom::TwistX), 0.7);
        assert!(d.rate(RateFrom::WorldX).abs() < 1e-12);
        assert!((d.rate(RateFrom::WorldY) - 0.7).abs() < 1e-12);
    }

    #[test]
    fn graph_tokens_follow_rmw_zenoh() {
        let root = GraphNode {
            domain: 0,
            zid: "f1e2d3c4b5a69788".into(),
            id: 0,
            namespace: "/".into(),
            name: "fdi_bridge".into(),
        };
        assert_eq!(root.token(), "@ros2_lv/0/f1e2d3c4b5a69788/0/0/NN/%/%/fdi_bridge");
        assert_eq!(
            root.entity_token(4, EntityKind::Subscription, "robot/r1/pose/measured", POINT_STAMPED, History::KeepLast(64)),
            "@ros2_lv/0/f1e2d3c4b5a69788/0/4/MS/%/%/fdi_bridge/%robot%r1%pose%measured/geometry_msgs::msg::dds_::PointStamped_/RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897/:2:,64:,:,:,,"
        );
        let fleet = GraphNode {
            domain: 7,
            namespace: "/fleet/a".into(),
            id: 3,
            ..root
        };
        assert_eq!(
            fleet.token(),
            "@ros2_lv/7/f1e2d3c4b5a69788/3/3/NN/%/%fleet%a/fdi_bridge"
        );
        assert_eq!(
            fleet.entity_token(9, EntityKind::Publisher, "/robot/r1/pose/alarm", BOOL, History::KeepAll),
            "@ros2_lv/7/f1e2d3c4b5a69788/3/9/MP/%/%fleet%a/fdi_bridge/%robot%r1%pose%alarm/std_msgs::msg::dds_::Bool_/RIHS01_feb91e995ff9ebd09c0cb3d2aed18b11077585839fb5db80193b62d74528f6c9/:2:2,:,:,:,,"
        );
        assert_eq!(qos_string(History::KeepLast(10)), ":2:,10:,:,:,,");
        assert_eq!(qos_string(History::KeepLast(42)), ":2:,:,:,:,,");
        assert_eq!(qos_string(History::KeepLast(0)), ":2:,:,:,:,,");
    }

    #[test]
    fn node_names_and_namespaces_are_ros_names() {
        let ok = |name: &str, namespace: &str| {
            Ros2Config {
                node_name: name.into(),
                namespace: namespace.into(),
                ..Ros2Config::default()
            }
            .validate()
        };
        assert_eq!(ok("fdi_bridge", ""), Ok(()));
        assert_eq!(ok("b2", "/fleet/a_1"), Ok(()));
        assert_eq!(ok("b2", "fleet"), Ok(()));
        assert_eq!(ok("b2", "/"), Ok(()));
        for (name, ns, says) in [
            ("", "", "ros2.node_name"),
            ("fdi-bridge", "", "ros2.node_name"),
            ("2b", "", "ros2.node_name"),
            ("b/c", "", "ros2.node_name"),
            ("b", "/fleet/", "ros2.namespace"),
            ("b", "//fleet", "ros2.namespace"),
            ("b", "/fleet/1a", "ros2.namespace"),
            ("b", "/fleet a", "ros2.namespace"),
        ] {
            assert!(ok(name, ns).unwrap_err().contains(says), "{name:?} {ns:?}");
        }
        let c = Ros2Config {
            namespace: "fleet/a".into(),
            ..Ros2Config::default()
        };
        assert_eq!(
            (c.namespace_path(), Ros2Config::default().namespace_path()),
            ("/fleet/a".into(), "/".into())
        );
    }

    #[test]
    fn the_attachment_is_33_bytes() {
        let a = Attachment {
            sequence_number: 5,
            source_timestamp: 1_700_000_000_000_000_000,
            gid: gid_for("zid", "0/robot/r1/pose/corrected"),
        };
        let b = a.encode();
        assert_eq!(b.len(), 33);
        assert_eq!(b[16], 16);
        assert_eq!(Attachment::decode(&b), Some(a));
        assert_eq!(Attachment::decode(&b[..32]), None);
        assert_ne!(gid_for("zid", "a"), gid_for("zid", "b"));
    }

    #[test]
    fn the_gid_of_a_token_is_its_xxh3_128_low_half_first() {
        // XXH3-128 of the empty input is 0x99aa06d3014798d8_6001c324468d497f (the
        // algorithm's published test value).
        let g = gid_of_token("");
        assert_eq!(g[..8], 0x6001_c324_468d_497fu64.to_ne_bytes());
        assert_eq!(g[8..], 0x99aa_06d3_0147_98d8u64.to_ne_bytes());
        assert_ne!(gid_of_token("@ros2_lv/0/a/0/1/MP"), gid_of_token("@ros2_lv/0/a/0/2/MP"));
        assert_eq!(
            data_key(0, "/robot/*/pose/measured", POINT_STAMPED),
            "0/robot/*/pose/measured/geometry_msgs::msg::dds_::PointStamped_/RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897"
        );
    }
}
