//! The bridge node: zenoh callbacks that only decode and queue, worker threads that own
//! the filters and publish.
//!
//! Every stream (the `*` chunk of the measured key) has a bounded queue; a zenoh callback
//! decodes the payload, takes the stream's latest rate and reference, queues the sample and wakes the
//! stream's worker. The worker runs the filter on the samples in order and publishes, so
//! no filter ever runs inside a zenoh callback. Each worker also keeps the staleness
//! watchdog of its streams.

use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicBool, AtomicI32, AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use fdi_models::filter::{Filter, Models, Output};
use serde_json::json;
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::Publisher;
use zenoh::qos::{CongestionControl, Priority};
use zenoh::sample::{Sample, SampleKind};
use zenoh::{Session, Wait};

use crate::config::{key_for, BridgeConfig, Format, Keys, StreamPattern};
use crate::payload::{self, Reading, Rejection, STALE};
use crate::ros2::{self, Attachment, EntityKind, GraphNode, History, Odometry, PointStamped};

/// The counters of one stream (and, summed, of the bridge).
#[derive(Default)]
pub struct Counters {
    /// Measurement payloads that arrived.
    pub received: AtomicU64,
    /// Corrected samples published.
    pub published: AtomicU64,
    /// Samples dropped from a full queue (the oldest first).
    pub dropped: AtomicU64,
    /// Payloads that could not be decoded or held a non-finite value.
    pub rejected: AtomicU64,
    /// Samples missing from the sequence (or, unsequenced, from the sample clock), fed to
    /// the filter as untrusted.
    pub missed: AtomicU64,
    /// Sequenced samples that came after a later one (or repeated one): not fed.
    pub late: AtomicU64,
    /// Gaps longer than `max_gap` after which the stream's filter started over.
    pub restarts: AtomicU64,
    /// Puts that zenoh refused.
    pub publish_errors: AtomicU64,
    /// Streams whose rate the filter's check found miscalibrated, so that they are
    /// mitigated signal only from then on (with the rate only; at most 1 per stream and
    /// filter, a restart starts a new check).
    pub rate_handovers: AtomicU64,
    /// With a reference key: samples that came before the stream's first reference, passed
    /// on as they are (status warming up) and not fed to the filter.
    pub unreferenced: AtomicU64,
}

const COUNTERS: usize = 10;

const COUNTER_NAMES: [&str; COUNTERS] = [
    "received",
    "published",
    "dropped",
    "rejected",
    "missed",
    "late",
    "restarts",
    "publish_errors",
    "rate_handovers",
    "unreferenced",
];

impl Counters {
    fn all(&self) -> [&AtomicU64; COUNTERS] {
        [
            &self.received,
            &self.published,
            &self.dropped,
            &self.rejected,
            &self.missed,
            &self.late,
            &self.restarts,
            &self.publish_errors,
            &self.rate_handovers,
            &self.unreferenced,
        ]
    }

    fn values(&self) -> [u64; COUNTERS] {
        self.all().map(|c| c.load(Ordering::Relaxed))
    }

    fn add(&self, v: &[u64; COUNTERS]) {
        for (c, x) in self.all().iter().zip(v) {
            c.fetch_add(*x, Ordering::Relaxed);
        }
    }

    fn json(v: &[u64; COUNTERS]) -> serde_json::Value {
        COUNTER_NAMES
            .iter()
            .zip(v)
            .map(|(n, x)| (n.to_string(), json!(x)))
            .collect()
    }
}

fn inc(c: &AtomicU64) {
    c.fetch_add(1, Ordering::Relaxed);
}

/// One queued sample.
struct Input {
    reading: Reading,
    /// ROS 2 mode: the message, which the correction repeats with its coordinate replaced.
    message: Option<Box<PointStamped>>,
    /// The stream's latest rate when the sample arrived (0 before any).
    aux: f64,
    /// The stream's latest reference when the sample arrived (NaN before any).
    reference: f64,
    arrived: Instant,
}

/// What the callbacks and the worker share of one stream.
pub struct Stream {
    pub id: Arc<str>,
    worker: usize,
    queue: Mutex<VecDeque<Input>>,
    scheduled: AtomicBool,
    /// The latest rate, as f64 bits (NaN: none yet).
    rate: AtomicU64,
    /// The latest finite reference, as f64 bits (NaN: none yet).
    reference: AtomicU64,
    pub counters: Counters,
    /// The last published status and alarm, for the counters' report.
    status: AtomicI32,
    alarm: AtomicBool,
    /// With the rate: the rate's gain as the filter's check fits it (f64 bits), and
    /// whether the check handed the stream over to signal only.
    rate_gain: AtomicU64,
    rate_miscalibrated: AtomicBool,
    /// Evicted and its counters moved to the retired ones: a sample still queued on it is
    /// counted as dropped there.
    retired: AtomicBool,
}

enum Job {
    Ready(Arc<Stream>),
    /// The stream is out of the map; its worker processes what is still queued, drops its
    /// state and moves its counters to the retired ones.
    Evict(Arc<Stream>),
}

/// One publisher of a stream, with what the ROS 2 mode's attachment needs.
struct Out {
    publisher: Publisher<'static>,
    gid: [u8; 16],
    /// Samples put so far.
    seq: i64,
}

/// What the worker owns of one stream.
struct StreamState {
    shared: Arc<Stream>,
    filter: Filter,
    /// The next sequence number expected (sequenced streams).
    next_seq: Option<u64>,
    /// Samples fed, the sequence number of unsequenced samples.
    count: u64,
    last_arrival: Instant,
    last_alarm: Option<bool>,
    last_status: Option<i32>,
    corrected: Out,
    record: Option<Out>,
    alarm: Out,
    status: Out,
    /// The stream's keys (measured, rate and the published ones), declared so that zenoh
    /// keeps their routes: a sample on an undeclared key is matched against every key the
    /// session knows, which made the bridge's cost per sample grow with the number of
    /// streams. Undeclared when the stream goes ([`Shared::retire`]).
    declared: Vec<zenoh::key_expr::KeyExpr<'static>>,
    /// ROS 2 mode: the graph tokens of the stream's subscriptions and publishers
    /// ([`Shared::graph_tokens`]), undeclared with its keys.
    tokens: Vec<LivelinessToken>,
}

/// The parts of the bridge every thread sees.
pub struct Shared {
    pub cfg: BridgeConfig,
    /// The keys on the wire (`cfg.keys`, or their `rmw_zenoh` form in the ROS 2 mode).
    pub keys: Keys,
    session: Session,
    models: Result<Arc<Models>, String>,
    measured: StreamPattern,
    rate: Option<StreamPattern>,
    reference: Option<StreamPattern>,
    alive: Option<StreamPattern>,
    streams: Mutex<HashMap<Arc<str>, Arc<Stream>>>,
    workers: Vec<mpsc::Sender<Job>>,
    /// Counters of evicted streams, and of payloads under no stream.
    retired: Counters,
    evicted: AtomicU64,
    next_worker: AtomicU64,
    /// ROS 2 mode: the bridge as a node of the ROS graph.
    graph: Option<GraphNode>,
    /// The id of the next graph entity (the node is 0).
    next_entity: AtomicU64,
}

/// The running bridge; dropping it undeclares everything.
pub struct Bridge {
    pub shared: Arc<Shared>,
    _subscribers: Vec<zenoh::pubsub::Subscriber<()>>,
    _alive: Option<zenoh::pubsub::Subscriber<()>>,
    _token: LivelinessToken,
    /// ROS 2 mode: the node's graph token.
    _graph_token: Option<LivelinessToken>,
    _threads: Vec<std::thread::JoinHandle<()>>,
}

impl Shared {
    /// The stream named `id`, created on its first sample.
    fn stream(&self, id: &str) -> Arc<Stream> {
        let mut map = self.streams.lock().expect("stream map");
        if let Some(s) = map.get(id) {
            return s.clone();
        }
        let worker = (self.next_worker.fetch_add(1, Ordering::Relaxed) % self.workers.len() as u64) as usize;
        let s = Arc::new(Stream {
            id: id.into(),
            worker,
            queue: Mutex::new(VecDeque::with_capacity(self.cfg.queue_depth)),
            scheduled: AtomicBool::new(false),
            rate: AtomicU64::new(f64::NAN.to_bits()),
            reference: AtomicU64::new(f64::NAN.to_bits()),
            counters: Counters::default(),
            status: AtomicI32::new(-1),
            alarm: AtomicBool::new(false),
            rate_gain: AtomicU64::new(1f64.to_bits()),
            rate_miscalibrated: AtomicBool::new(false),
            retired: AtomicBool::new(false),
        });
        map.insert(s.id.clone(), s.clone());
        s
    }

    fn on_measured(&self, sample: &Sample) {
        let Some(id) = self.measured.stream(sample.key_expr().as_str()) else {
            inc(&self.retired.rejected);
            return;
        };
        let s = self.stream(id);
        inc(&s.counters.received);
        let (decoded, message) = match self.cfg.format {
            Format::Native => (payload::decode(sample.payload()), None),
            Format::Ros2 => match self.decode_ros2(sample) {
                Ok((r, m)) if r.value.is_finite() => (Ok(r), Some(m)),
                Ok((r, m)) => (Err((Rejection::NotFinite, Some(r))), Some(m)),
                Err(()) => (Err((Rejection::Malformed, None)), None),
            },
        };
        let reading = match decoded {
            Ok(r) => r,
            Err((Rejection::NotFinite, Some(r))) => {
                // Its place in the sequence counts: it reaches the filter as a lost sample.
                inc(&s.counters.rejected);
                Reading { value: f64::NAN, ..r }
            }
            Err(_) => {
                inc(&s.counters.rejected);
                return;
            }
        };
        let rate = f64::from_bits(s.rate.load(Ordering::Acquire));
        let input = Input {
            reading,
            message,
            aux: if rate.is_nan() { 0.0 } else { rate },
            reference: f64::from_bits(s.reference.load(Ordering::Acquire)),
            arrived: Instant::now(),
        };
        {
            let mut q = s.queue.lock().expect("stream queue");
            if q.len() >= self.cfg.queue_depth {
                q.pop_front();
                inc(&s.counters.dropped);
            }
            q.push_back(input);
        }
        if !s.scheduled.swap(true, Ordering::AcqRel) {
            let _ = self.workers[s.worker].send(Job::Ready(s.clone()));
        }
    }

    fn on_rate(&self, sample: &Sample) {
        let rate = match self.cfg.format {
            Format::Native => payload::decode(sample.payload()).map(|r| r.value).ok(),
            Format::Ros2 => Odometry::decode(&sample.payload().to_bytes())
                .ok()
                .map(|o| o.rate(self.cfg.ros2.rate_from))
                .filter(|r| r.is_finite()),
        };
        self.store_latest(sample, self.rate.as_ref(), rate, |s| &s.rate);
    }

    fn on_reference(&self, sample: &Sample) {
        let reference = match self.cfg.format {
            Format::Native => payload::decode(sample.payload()).map(|r| r.value).ok(),
            Format::Ros2 => PointStamped::decode(&sample.payload().to_bytes())
                .ok()
                .map(|m| m.get(self.cfg.ros2.axis))
                .filter(|r| r.is_finite()),
        };
        self.store_latest(sample, self.reference.as_ref(), reference, |s| &s.reference);
    }

    /// Keeps a decoded latest-value input (the rate, the reference) of the stream the key
    /// names; one that did not decode to a finite value is counted `rejected`, and the last
    /// good one stays.
    fn store_latest(
        &self,
        sample: &Sample,
        pattern: Option<&StreamPattern>,
        value: Option<f64>,
        slot: fn(&Stream) -> &AtomicU64,
    ) {
        let Some(id) = pattern.and_then(|p| p.stream(sample.key_expr().as_str())) else {
            return;
        };
        let s = self.stream(id);
        match value {
            Some(v) => slot(&s).store(v.to_bits(), Ordering::Release),
            None => inc(&s.counters.rejected),
        }
    }

    /// A `PointStamped` with its attachment: the reading (sequence from the attachment,
    /// time from the header) and the message. No attachment: an unsequenced reading; one
    /// that is not `rmw_zenoh`'s 33 bytes, or a payload that is not the message: Err.
    fn decode_ros2(&self, sample: &Sample) -> Result<(Reading, Box<PointStamped>), ()> {
        let m = PointStamped::decode(&sample.payload().to_bytes()).map_err(|_| ())?;
        let seq = match sample.attachment() {
            None => None,
            Some(a) => {
                let a = Attachment::decode(&a.to_bytes()).ok_or(())?;
                Some(u64::try_from(a.sequence_number).map_err(|_| ())?)
            }
        };
        let r = Reading {
            seq,
            time: m.header.time(),
            value: m.get(self.cfg.ros2.axis),
        };
        Ok((r, Box::new(m)))
    }

    fn on_alive(&self, sample: &Sample) {
        if sample.kind() != SampleKind::Delete {
            return;
        }
        if let Some(id) = self.alive.as_ref().and_then(|p| p.stream(sample.key_expr().as_str())) {
            self.evict(id);
        }
    }

    /// Takes a stream out of the map (a sample after this creates a new one) and hands it
    /// to its worker to be dropped.
    fn evict(&self, id: &str) {
        let Some(s) = self.streams.lock().expect("stream map").remove(id) else {
            return;
        };
        let _ = self.workers[s.worker].send(Job::Evict(s));
    }

    /// On the stream's worker: the samples still queued are processed, the state is
    /// dropped, and the counters move to the retired ones once nothing can change them.
    fn finish(&self, states: &mut HashMap<Arc<str>, StreamState>, s: &Arc<Stream>) {
        let items: Vec<Input> = s.queue.lock().expect("stream queue").drain(..).collect();
        if states.get(&s.id).is_some_and(|st| !Arc::ptr_eq(&st.shared, s)) {
            // The stream came back on this worker already: the old one's last samples go.
            s.counters.dropped.fetch_add(items.len() as u64, Ordering::Relaxed);
        } else {
            self.run_queued(states, s, items);
        }
        if states.get(&s.id).is_some_and(|st| Arc::ptr_eq(&st.shared, s)) {
            if let Some(st) = states.remove(&s.id) {
                self.retire(st);
            }
        }
        s.retired.store(true, Ordering::Release);
        self.retired.add(&s.counters.values());
        inc(&self.evicted);
    }

    /// Feeds `items` of stream `s` to its filter, creating its state at the first of them
    /// (a stream evicted and back drops its old state first).
    fn run_queued(&self, states: &mut HashMap<Arc<str>, StreamState>, s: &Arc<Stream>, items: Vec<Input>) {
        let Some(first) = items.first() else {
            return;
        };
        if states.get(&s.id).is_some_and(|st| !Arc::ptr_eq(&st.shared, s)) {
            if let Some(old) = states.remove(&s.id) {
                self.retire(old);
            }
        }
        let st = match states.get_mut(&s.id) {
            Some(st) => st,
            None => match self.new_state(s, first.arrived) {
                Ok(st) => states.entry(s.id.clone()).insert_entry(st).into_mut(),
                Err(e) => {
                    eprintln!("fdi-bridge: stream {}: {e}", s.id);
                    s.counters.dropped.fetch_add(items.len() as u64, Ordering::Relaxed);
                    return;
                }
            },
        };
        for input in items {
            self.process(st, input);
        }
    }

    /// The counters as JSON: totals and per stream.
    pub fn stats(&self) -> serde_json::Value {
        let totals = Counters::default();
        totals.add(&self.retired.values());
        let mut per_stream = serde_json::Map::new();
        let map = self.streams.lock().expect("stream map");
        for (id, s) in map.iter() {
            let v = s.counters.values();
            totals.add(&v);
            let mut entry = Counters::json(&v);
            entry["status"] = json!(s.status.load(Ordering::Relaxed));
            entry["alarm"] = json!(s.alarm.load(Ordering::Relaxed));
            if self.cfg.filter.use_aux_rate {
                entry["rate_gain"] = json!(f64::from_bits(s.rate_gain.load(Ordering::Relaxed)));
                entry["rate_miscalibrated"] = json!(s.rate_miscalibrated.load(Ordering::Relaxed));
            }
            per_stream.insert(id.to_string(), entry);
        }
        json!({
            "name": self.cfg.name,
            "streams": map.len(),
            "evicted": self.evicted.load(Ordering::Relaxed),
            "totals": Counters::json(&totals.values()),
            "per_stream": per_stream,
        })
    }

    fn new_state(&self, s: &Arc<Stream>, now: Instant) -> Result<StreamState, String> {
        let zid = self.session.zid().to_string();
        let declared = std::cell::RefCell::new(Vec::new());
        let declare = |key: String| -> Result<zenoh::key_expr::KeyExpr<'static>, String> {
            let ke = self
                .session
                .declare_keyexpr(key.clone())
                .wait()
                .map_err(|e| format!("cannot declare the key {key}: {e}"))?;
            declared.borrow_mut().push(ke.clone());
            Ok(ke)
        };
        // In the ROS 2 graph, each publisher's GID is rmw_zenoh's: the hash of its token.
        let (tokens, gids) = match &self.graph {
            Some(g) => self.graph_tokens(g, &s.id)?,
            None => (Vec::new(), Vec::new()),
        };
        // A publisher of the graph (`in_graph`) takes its token's GID, and a key without
        // one is an error, not a silent fallback; the native record publisher has no token.
        let gid_of = |key: &str, in_graph: bool| -> Result<[u8; 16], String> {
            match gids.iter().find(|(k, _)| k == key) {
                Some(&(_, g)) => Ok(g),
                None if in_graph && self.graph.is_some() => {
                    Err(format!("no graph token declares the publisher key {key}"))
                }
                None => Ok(ros2::gid_for(&zid, key)),
            }
        };
        let publisher = |template: &str, urgent: bool, in_graph: bool| -> Result<Out, String> {
            let key = key_for(template, &s.id);
            let gid = gid_of(&key, in_graph)?;
            let b = self.session.declare_publisher(declare(key.clone())?);
            let b = if urgent {
                b.priority(Priority::InteractiveHigh)
                    .express(true)
                    .congestion_control(CongestionControl::Block)
            } else {
                b
            };
            let publisher = b
                .wait()
                .map_err(|e| format!("cannot declare a publisher on {key}: {e}"))?;
            Ok(Out { publisher, gid, seq: 0 })
        };
        let k = &self.keys;
        for pattern in [Some(&self.measured), self.rate.as_ref(), self.reference.as_ref()]
            .into_iter()
            .flatten()
        {
            declare(pattern.key_for(&s.id))?;
        }
        let (corrected, record) = (
            publisher(&k.corrected, false, true)?,
            k.record.as_deref().map(|t| publisher(t, false, false)).transpose()?,
        );
        let (alarm, status) = (publisher(&k.alarm, true, true)?, publisher(&k.status, true, true)?);
        Ok(StreamState {
            shared: s.clone(),
            filter: self.new_filter()?,
            next_seq: None,
            count: 0,
            last_arrival: now,
            last_alarm: None,
            last_status: None,
            corrected,
            record,
            alarm,
            status,
            declared: declared.into_inner(),
            tokens,
        })
    }

    /// The graph tokens of one stream, with new entity ids: a subscription to the measured
    /// topic (keep last `queue_depth`, the stream's queue) and to the rate's and the
    /// reference's (keep last 1: only the latest is kept), publishers of the corrected topic (keep last 10,
    /// rmw's usual depth; nothing is kept, as for any volatile publisher) and of the alarm
    /// and the status (keep all: they block rather than drop, which is what `rmw_zenoh`
    /// does for reliable keep-all publishers). All reliable and volatile. With the tokens,
    /// each publisher's data key and its GID (the hash of its token).
    #[allow(clippy::type_complexity)]
    fn graph_tokens(&self, g: &GraphNode, id: &str) -> Result<(Vec<LivelinessToken>, Vec<(String, [u8; 16])>), String> {
        use EntityKind::{Publisher as Pub, Subscription as Sub};
        let k = &self.cfg.keys;
        let topic = |t: &str| StreamPattern::new(t).map(|p| p.key_for(id));
        let gids = std::cell::RefCell::new(Vec::new());
        let token = |kind: EntityKind, topic: String, ty: ros2::RosType, history: History| {
            let n = self.next_entity.fetch_add(1, Ordering::Relaxed);
            let key = g.entity_token(n, kind, &topic, ty, history);
            if kind == EntityKind::Publisher {
                gids.borrow_mut().push((
                    ros2::data_key(self.cfg.ros2.domain, &topic, ty),
                    ros2::gid_of_token(&key),
                ));
            }
            self.session
                .liveliness()
                .declare_token(key.clone())
                .wait()
                .map_err(|e| format!("cannot declare the token {key}: {e}"))
        };
        let (queue, latest, usual) = (
            History::KeepLast(self.cfg.queue_depth),
            History::KeepLast(1),
            History::KeepLast(10),
        );
        let mut tokens = vec![token(Sub, topic(&k.measured)?, ros2::POINT_STAMPED, queue)?];
        if let Some(r) = &k.rate {
            tokens.push(token(Sub, topic(r)?, ros2::ODOMETRY, latest)?);
        }
        if let Some(r) = &k.reference {
            tokens.push(token(Sub, topic(r)?, ros2::POINT_STAMPED, latest)?);
        }
        tokens.push(token(Pub, key_for(&k.corrected, id), ros2::POINT_STAMPED, usual)?);
        tokens.push(token(Pub, key_for(&k.alarm, id), ros2::BOOL, History::KeepAll)?);
        tokens.push(token(Pub, key_for(&k.status, id), ros2::INT32, History::KeepAll)?);
        Ok((tokens, gids.into_inner()))
    }

    /// A filter for a new stream (or one that starts over).
    pub fn new_filter(&self) -> Result<Filter, String> {
        Filter::new(&self.cfg.filter, self.models.as_ref().map_err(String::as_str))
    }

    /// Puts on one of the stream's publishers; in the ROS 2 mode (`ros` true) with
    /// `rmw_zenoh`'s attachment.
    fn put(&self, s: &Stream, out: &mut Out, bytes: zenoh::bytes::ZBytes, ros: bool) -> bool {
        out.seq += 1;
        let put = out.publisher.put(bytes);
        let put = if ros {
            let stamp = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos() as i64);
            put.attachment(
                Attachment {
                    sequence_number: out.seq,
                    source_timestamp: stamp,
                    gid: out.gid,
                }
                .encode(),
            )
        } else {
            put
        };
        match put.wait() {
            Ok(()) => true,
            Err(_) => {
                inc(&s.counters.publish_errors);
                false
            }
        }
    }

    /// Runs one queued sample through the stream's filter and publishes the outcome.
    fn process(&self, st: &mut StreamState, input: Input) {
        let c = &st.shared.counters;
        let ts = self.cfg.filter.sample_period;
        let r = input.reading;
        // The samples between the last one and this one, fed as untrusted.
        let gap = match (r.seq, st.next_seq) {
            (Some(seq), Some(next)) if seq < next => {
                inc(&c.late);
                return;
            }
            (Some(seq), Some(next)) => seq - next,
            (Some(_), None) => 0,
            (None, _) if st.count == 0 => 0,
            (None, _) => {
                let periods = input.arrived.saturating_duration_since(st.last_arrival).as_secs_f64() / ts;
                if periods > 1.5 {
                    periods.round() as u64 - 1
                } else {
                    0
                }
            }
        };
        // With a reference key, the filter starts at the stream's first reference: what
        // comes before is passed on as it is.
        let referenced = self.reference.is_none() || input.reference.is_finite();
        if gap > 0 {
            c.missed.fetch_add(gap, Ordering::Relaxed);
            if gap as f64 * ts > self.cfg.max_gap {
                if let Ok(f) = self.new_filter() {
                    st.filter = f;
                    inc(&c.restarts);
                }
            } else if referenced {
                for _ in 0..gap {
                    st.filter.step(f64::NAN, input.aux);
                }
            }
        }
        st.count += 1 + gap;
        st.next_seq = r.seq.map(|s| s + 1);
        st.last_arrival = input.arrived;
        let o: Output = match self.reference {
            None => st.filter.step(r.value, input.aux),
            Some(_) if referenced => st.filter.step_relative(r.value, input.reference, input.aux),
            Some(_) => {
                inc(&c.unreferenced);
                if !r.value.is_finite() {
                    return;
                }
                Output::warming_up(r.value)
            }
        };
        self.note_rate_check(st);
        let seq = r.seq.unwrap_or(st.count - 1);
        let ros = self.cfg.format == Format::Ros2;
        let corrected = match &input.message {
            Some(m) if ros => m.with(self.cfg.ros2.axis, o.y_corrected).encode().into(),
            _ => payload::corrected(r.seq, r.time, o.y_corrected),
        };
        if self.put(&st.shared, &mut st.corrected, corrected, ros) {
            inc(&c.published);
        }
        if let Some(p) = st.record.as_mut() {
            self.put(&st.shared, p, payload::record(seq, r.time, r.value, &o), false);
        }
        if st.last_alarm != Some(o.alarm) {
            let b = if ros {
                ros2::encode_bool(o.alarm).into()
            } else {
                zenoh_ext::z_serialize(&o.alarm)
            };
            self.put(&st.shared, &mut st.alarm, b, ros);
            st.last_alarm = Some(o.alarm);
            st.shared.alarm.store(o.alarm, Ordering::Relaxed);
        }
        if st.last_status != Some(o.status) {
            self.put(&st.shared, &mut st.status, self.status_payload(o.status), ros);
            st.last_status = Some(o.status);
            st.shared.status.store(o.status, Ordering::Relaxed);
        }
    }

    /// With the rate: publishes the check's gain to the counters' report, and counts and
    /// reports the moment the check hands the stream over to signal only.
    fn note_rate_check(&self, st: &StreamState) {
        if !self.cfg.filter.use_aux_rate {
            return;
        }
        let s = &st.shared;
        s.rate_gain.store(st.filter.rate_gain().to_bits(), Ordering::Relaxed);
        let now = st.filter.rate_miscalibrated();
        if now && !s.rate_miscalibrated.swap(true, Ordering::Relaxed) {
            inc(&s.counters.rate_handovers);
            eprintln!(
                "fdi-bridge: stream {}: its rate disagrees with its measurement (a gain of {:.3} fits their motion, not 1); mitigated signal only from now on",
                s.id,
                st.filter.rate_gain()
            );
        } else if !now {
            s.rate_miscalibrated.store(false, Ordering::Relaxed);
        }
    }

    fn status_payload(&self, status: i32) -> zenoh::bytes::ZBytes {
        match self.cfg.format {
            Format::Native => zenoh_ext::z_serialize(&status),
            Format::Ros2 => ros2::encode_i32(status).into(),
        }
    }

    /// Drops a stream's state: its graph tokens and publishers go, and its keys are
    /// undeclared, so that a day of streams coming and going leaves nothing behind in the
    /// session.
    fn retire(&self, st: StreamState) {
        let StreamState { declared, tokens, .. } = st;
        for t in tokens {
            let _ = t.undeclare().wait();
        }
        for ke in declared {
            let _ = self.session.undeclare(ke).wait();
        }
    }

    /// The staleness watchdog and the eviction of silent streams.
    fn watch(&self, states: &mut HashMap<Arc<str>, StreamState>, now: Instant) {
        let stale = Duration::from_secs_f64(self.cfg.stale_after);
        let evict = Duration::from_secs_f64(self.cfg.evict_after);
        let mut gone = Vec::new();
        for (id, st) in states.iter_mut() {
            let silent = now.saturating_duration_since(st.last_arrival);
            if silent > evict {
                gone.push(id.clone());
            } else if silent > stale && st.last_status != Some(STALE) {
                let ros = self.cfg.format == Format::Ros2;
                self.put(&st.shared, &mut st.status, self.status_payload(STALE), ros);
                st.last_status = Some(STALE);
                st.shared.status.store(STALE, Ordering::Relaxed);
            }
        }
        for id in gone {
            let shared = states[&id].shared.clone();
            {
                let mut map = self.streams.lock().expect("stream map");
                if map.get(&id).is_some_and(|m| Arc::ptr_eq(m, &shared)) {
                    map.remove(&id);
                }
            }
            self.finish(states, &shared);
        }
    }

    fn work(&self, rx: mpsc::Receiver<Job>) {
        let mut states: HashMap<Arc<str>, StreamState> = HashMap::new();
        let period = Duration::from_secs_f64((self.cfg.stale_after / 4.0).clamp(0.005, 1.0));
        let mut next_watch = Instant::now() + period;
        loop {
            match rx.recv_timeout(next_watch.saturating_duration_since(Instant::now())) {
                Ok(Job::Ready(s)) => {
                    s.scheduled.store(false, Ordering::Release);
                    let items: Vec<Input> = s.queue.lock().expect("stream queue").drain(..).collect();
                    if items.is_empty() {
                        continue;
                    }
                    if s.retired.load(Ordering::Acquire) {
                        // Came in after the stream's eviction was finished: counted as
                        // dropped among the retired, so that the totals still add up.
                        self.retired.dropped.fetch_add(items.len() as u64, Ordering::Relaxed);
                        continue;
                    }
                    // Also a stream evicted but not yet finished: its eviction, queued
                    // behind, drops the state after these samples.
                    self.run_queued(&mut states, &s, items);
                }
                Ok(Job::Evict(s)) => self.finish(&mut states, &s),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return,
            }
            let now = Instant::now();
            if now >= next_watch {
                self.watch(&mut states, now);
                next_watch = now + period;
            }
        }
    }
}

impl Bridge {
    /// Declares the subscribers, the counters' queryable and the liveliness token (and, in
    /// the ROS 2 mode, the node's graph token), and starts the workers.
    ///
    /// # Errors
    /// A key the session refuses, filter settings or models that cannot make a filter.
    pub fn start(cfg: BridgeConfig, session: Session) -> Result<Bridge, String> {
        let models = match &cfg.models {
            Some(dir) => Models::read(dir),
            None => Err("the configuration names no models folder".into()),
        };
        let workers = if cfg.workers == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            cfg.workers
        };
        let (senders, receivers): (Vec<_>, Vec<_>) = (0..workers).map(|_| mpsc::channel()).unzip();
        let keys = cfg.wire_keys();
        let graph = (cfg.format == Format::Ros2).then(|| GraphNode {
            domain: cfg.ros2.domain,
            zid: session.zid().to_string(),
            id: 0,
            namespace: cfg.ros2.namespace_path(),
            name: cfg.ros2.node_name.clone(),
        });
        let shared = Arc::new(Shared {
            measured: StreamPattern::new(&keys.measured)?,
            rate: keys.rate.as_deref().map(StreamPattern::new).transpose()?,
            reference: keys.reference.as_deref().map(StreamPattern::new).transpose()?,
            alive: keys.alive.as_deref().map(StreamPattern::new).transpose()?,
            keys,
            cfg,
            session: session.clone(),
            models,
            streams: Mutex::new(HashMap::new()),
            workers: senders,
            retired: Counters::default(),
            evicted: AtomicU64::new(0),
            next_worker: AtomicU64::new(0),
            graph,
            next_entity: AtomicU64::new(1),
        });
        // Fails here, not at the first sample, when the settings or the models are unusable.
        shared.new_filter().map_err(|e| format!("filter: {e}"))?;

        let mut threads = Vec::new();
        for (i, rx) in receivers.into_iter().enumerate() {
            let sh = shared.clone();
            threads.push(
                std::thread::Builder::new()
                    .name(format!("fdi-worker-{i}"))
                    .spawn(move || sh.work(rx))
                    .map_err(|e| e.to_string())?,
            );
        }

        let graph_token = match &shared.graph {
            Some(g) => Some(
                session
                    .liveliness()
                    .declare_token(g.token())
                    .wait()
                    .map_err(|e| format!("ROS 2 node token: {e}"))?,
            ),
            None => None,
        };
        let mut subscribers = Vec::new();
        let sh = shared.clone();
        subscribers.push(
            session
                .declare_subscriber(shared.keys.measured.clone())
                .callback(move |s| sh.on_measured(&s))
                .wait()
                .map_err(|e| format!("keys.measured: {e}"))?,
        );
        if let Some(k) = shared.keys.rate.clone() {
            let sh = shared.clone();
            subscribers.push(
                session
                    .declare_subscriber(k)
                    .callback(move |s| sh.on_rate(&s))
                    .wait()
                    .map_err(|e| format!("keys.rate: {e}"))?,
            );
        }
        if let Some(k) = shared.keys.reference.clone() {
            let sh = shared.clone();
            subscribers.push(
                session
                    .declare_subscriber(k)
                    .callback(move |s| sh.on_reference(&s))
                    .wait()
                    .map_err(|e| format!("keys.reference: {e}"))?,
            );
        }
        let alive = match shared.keys.alive.clone() {
            Some(k) => {
                let sh = shared.clone();
                Some(
                    session
                        .liveliness()
                        .declare_subscriber(k)
                        .callback(move |s| sh.on_alive(&s))
                        .wait()
                        .map_err(|e| format!("keys.alive: {e}"))?,
                )
            }
            None => None,
        };

        let stats_key = format!("fdi/bridge/{}/stats", shared.cfg.name);
        let queryable = session
            .declare_queryable(stats_key.clone())
            .wait()
            .map_err(|e| format!("{stats_key}: {e}"))?;
        let sh = shared.clone();
        threads.push(
            std::thread::Builder::new()
                .name("fdi-stats".into())
                .spawn(move || {
                    while let Ok(q) = queryable.recv() {
                        // Not batched behind the corrections; the reply takes the query's
                        // priority, so an operator asks at interactive-high priority
                        // to be answered ahead of them under saturation.
                        let _ = q
                            .reply(q.key_expr().clone(), sh.stats().to_string())
                            .express(true)
                            .wait();
                    }
                })
                .map_err(|e| e.to_string())?,
        );
        let token = session
            .liveliness()
            .declare_token(format!("fdi/bridge/{}", shared.cfg.name))
            .wait()
            .map_err(|e| format!("liveliness token: {e}"))?;
        Ok(Bridge {
            shared,
            _subscribers: subscribers,
            _alive: alive,
            _token: token,
            _graph_token: graph_token,
            _threads: threads,
        })
    }
}
