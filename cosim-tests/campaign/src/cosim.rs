//! The master of one closed-loop run: RobotFormation, AttackSource and FdiMitigation
//! coupled exactly as `cosim-tests/cosim/scenario.py` couples the FMUs in fmpy, but
//! through the models' safe `FmuModel` trait (the code the FMUs export), so that a
//! 10-minute route costs milliseconds. At each communication point the master reads the
//! robots' sensors, routes the attacked link through AttackSource and (optionally)
//! FdiMitigation, whose outputs answer the inputs set at the same instant, wires every
//! other link directly, then steps all three.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use fdi_mitigation::FdiMitigation;
use fdi_models::filter::Models;
use fmi_export::{Experiment, FmuModel, InstantiateContext, Log, VarType};
use plant::robot_formation::{link_vr, links, output_vr, LeaderReference, N};
use plant::{AttackSource, RobotFormation};

pub const STEP: f64 = 0.05;

struct NoLog;
impl Log for NoLog {
    fn event(&self, _: std::fmt::Arguments<'_>) {}
    fn warning(&self, _: std::fmt::Arguments<'_>) {}
}

/// A parameter value as an importer would set it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Int(i32),
    Bool(bool),
}

/// A model addressed by variable names, as the fmpy wrapper does.
struct Named<M: FmuModel> {
    model: M,
    vrs: HashMap<String, (u32, VarType)>,
}

impl<M: FmuModel> Named<M> {
    fn new(parameters: &[(&str, Value)]) -> Result<Self, String> {
        let model = M::new(&InstantiateContext::default()).map_err(|e| e.to_string())?;
        Self::initialised(model, parameters)
    }

    fn initialised(model: M, parameters: &[(&str, Value)]) -> Result<Self, String> {
        let vrs = M::variables()
            .into_iter()
            .map(|v| (v.name.clone(), (v.vr, v.var_type.clone())))
            .collect();
        let mut m = Named { model, vrs };
        for &(name, value) in parameters {
            m.set(name, value)?;
        }
        m.model
            .exit_initialization_mode(&Experiment {
                start_time: 0.0,
                stop_time: None,
                tolerance: None,
            })
            .map_err(|e| format!("{}: {e}", M::info().model_name))?;
        Ok(m)
    }

    fn vr(&self, name: &str) -> Result<u32, String> {
        self.vrs
            .get(name)
            .map(|(vr, _)| *vr)
            .ok_or_else(|| format!("{} has no variable {name}", M::info().model_name))
    }

    fn set(&mut self, name: &str, value: Value) -> Result<(), String> {
        let vr = self.vr(name)?;
        let real = matches!(self.vrs.get(name), Some((_, VarType::Real { .. })));
        let r = match value {
            Value::Real(x) => self.model.set_real(vr, x),
            // A whole number given for a Real (`--set accel_limit=2`).
            Value::Int(x) if real => self.model.set_real(vr, f64::from(x)),
            Value::Int(x) => self.model.set_integer(vr, x),
            Value::Bool(x) => self.model.set_boolean(vr, x),
        };
        r.map_err(|e| format!("{name}: {e}"))
    }

    fn has(&self, name: &str) -> bool {
        self.vrs.contains_key(name)
    }
}

/// Which link is attacked: robot `from`'s position `axis` as robot `to`'s controller
/// receives it (1-based, as in the variable names).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Link {
    pub from: usize,
    pub to: usize,
    /// 0 = x, 1 = y.
    pub axis: usize,
}

impl Link {
    pub fn name(&self) -> String {
        format!("link[{},{}].{}", self.from, self.to, ["x", "y"][self.axis])
    }

    /// The robot (0-based) whose controller reads the link.
    pub fn attacked_robot(&self) -> usize {
        self.to - 1
    }
}

/// One co-simulation: the plant's parameters, the attacked link, and what sits in it.
#[derive(Clone, Debug, PartialEq)]
pub struct Setup {
    pub plant: Vec<(&'static str, Value)>,
    pub link: Link,
    /// AttackSource parameters, one set per AttackSource; the link passes through them in
    /// turn (episodes at different times: a working day). Empty = no AttackSource.
    pub attack: Vec<Vec<(&'static str, Value)>>,
    /// FdiMitigation parameters; None = no mitigation in the link.
    pub mitigation: Option<Vec<(&'static str, Value)>>,
    /// The folder of the learned models (`selection.json` and its ONNX files) FdiMitigation
    /// is given, as the FMU's `resources/models/`; None = none (`least_squares` only).
    pub models: Option<PathBuf>,
    pub stop_time: f64,
    /// The link carries the sending robot's true position instead of its sensor's reading
    /// (a reference: what a noise-free sensor in this link alone changes).
    pub noise_free: bool,
    /// FdiMitigation works on the link relative to the receiving robot: its `y_reference` is
    /// the receiver's own position sensor (same axis), and `aux_rate` the difference of the
    /// two odometries.
    pub relative: bool,
}

impl Setup {
    /// The plant alone: no attack, no mitigation, the measurements as they are (the link
    /// is only where the trace's `y` is read).
    pub fn plant_only(plant: Vec<(&'static str, Value)>, stop_time: f64) -> Self {
        Setup {
            plant,
            link: Link {
                from: 1,
                to: 1,
                axis: 0,
            },
            attack: Vec::new(),
            mitigation: None,
            models: None,
            stop_time,
            noise_free: false,
            relative: false,
        }
    }
}

/// The learned models of a folder, read once per process and shared by every run (as one
/// FMU instance shares them across resets): reading checks every sha256, and tract plans
/// each model once.
fn shared_models(dir: &Path) -> Result<Arc<Models>, String> {
    static READ: Mutex<Vec<(PathBuf, Result<Arc<Models>, String>)>> = Mutex::new(Vec::new());
    let mut read = READ
        .lock()
        .map_err(|_| "a run panicked while reading the models".to_string())?;
    if let Some((_, m)) = read.iter().find(|(d, _)| d == dir) {
        return m.clone();
    }
    let m = Models::read(dir);
    read.push((dir.to_path_buf(), m.clone()));
    m
}

/// What one run recorded, one entry per communication point.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trace {
    /// True position of every robot.
    pub pose: Vec<[[f64; 2]; N]>,
    /// Every robot's position sensor (x, y), as sent.
    pub meas: Vec<[[f64; 2]; N]>,
    /// The genuine measurement on the link, as sent.
    pub y: Vec<f64>,
    pub y_attacked: Vec<f64>,
    pub y_corrected: Vec<f64>,
    /// The injected signal (ground truth).
    pub a: Vec<f64>,
    pub alarm: Vec<bool>,
    /// FdiMitigation's `status` (0 when it has none or is absent).
    pub status: Vec<i32>,
    /// The rate FdiMitigation's `aux_rate` was given (NaN without mitigation).
    pub aux: Vec<f64>,
    /// FdiMitigation's `y_reference` (0 unless [`Setup::relative`]).
    pub reference: Vec<f64>,
}

impl Trace {
    /// Appends the samples of `more`.
    pub fn extend(&mut self, more: Trace) {
        self.pose.extend(more.pose);
        self.meas.extend(more.meas);
        self.y.extend(more.y);
        self.y_attacked.extend(more.y_attacked);
        self.y_corrected.extend(more.y_corrected);
        self.a.extend(more.a);
        self.alarm.extend(more.alarm);
        self.status.extend(more.status);
        self.aux.extend(more.aux);
        self.reference.extend(more.reference);
    }
}

/// FdiMitigation's variable references the master reads and writes.
#[derive(Clone, Copy)]
struct MitigationVrs {
    y: u32,
    aux: u32,
    corrected: u32,
    alarm: u32,
    status: Option<u32>,
    reference: u32,
}

/// The three models of one run, coupled: one [`Loop::step`] per communication point.
struct Loop {
    plant: Named<RobotFormation>,
    attack: Vec<Named<AttackSource>>,
    mitigation: Option<(Named<FdiMitigation>, MitigationVrs)>,
    /// AttackSource's `y`, `y_attacked`, `a`.
    attack_vrs: (u32, u32, u32),
    /// The attacked link: sending robot, receiving robot (0-based), axis.
    link: (usize, usize, usize),
    odom: &'static str,
    all_links: Vec<(usize, usize)>,
    noise_free: bool,
    relative: bool,
}

impl Loop {
    fn new(setup: &Setup) -> Result<Self, String> {
        let plant = Named::<RobotFormation>::new(&setup.plant)?;
        let attack = setup
            .attack
            .iter()
            .map(|p| Named::<AttackSource>::new(p))
            .collect::<Result<Vec<_>, _>>()?;
        let mitigation = match (&setup.mitigation, &setup.models) {
            (Some(p), Some(dir)) => Some(Named::initialised(FdiMitigation::with_models(shared_models(dir)), p)?),
            (Some(p), None) => Some(Named::<FdiMitigation>::new(p)?),
            (None, _) => None,
        };
        let all_links = links();
        let link = (setup.link.from - 1, setup.link.to - 1, setup.link.axis);
        if !all_links.contains(&(link.0, link.1)) {
            return Err(format!("{} does not exist", setup.link.name()));
        }
        let attack_vrs = match attack.first() {
            Some(m) => (m.vr("y")?, m.vr("y_attacked")?, m.vr("a")?),
            None => (0, 0, 0),
        };
        let mitigation = match mitigation {
            Some(m) => {
                let vrs = MitigationVrs {
                    y: m.vr("y_measured")?,
                    aux: m.vr("aux_rate")?,
                    corrected: m.vr("y_corrected")?,
                    alarm: m.vr("alarm")?,
                    status: m.has("status").then(|| m.vr("status")).transpose()?,
                    reference: m.vr("y_reference")?,
                };
                Some((m, vrs))
            }
            None => None,
        };
        Ok(Loop {
            plant,
            attack,
            mitigation,
            attack_vrs,
            link,
            odom: ["vx_odom", "vy_odom"][link.2],
            all_links,
            noise_free: setup.noise_free,
            relative: setup.relative,
        })
    }

    /// Communication point `k`: reads the sensors, routes the attacked link through the
    /// attack and the mitigation, wires every link, records, then steps the three models.
    fn step(&mut self, k: usize, tr: &mut Trace) -> Result<(), String> {
        let t = k as f64 * STEP;
        let (j, i, axis) = self.link;
        let p = &self.plant.model;
        let pose: [[f64; 2]; N] =
            std::array::from_fn(|r| [p.get_real(output_vr(r, "x")), p.get_real(output_vr(r, "y"))]);
        tr.pose.push(pose);
        let meas: [[f64; 2]; N] =
            std::array::from_fn(|r| [p.get_real(output_vr(r, "x_meas")), p.get_real(output_vr(r, "y_meas"))]);
        tr.meas.push(meas);
        let y = if self.noise_free { pose[j][axis] } else { meas[j][axis] };
        let (mut y_att, mut a) = (y, 0.0);
        for (n, m) in self.attack.iter_mut().enumerate() {
            let (ay, ay_att, aa) = self.attack_vrs;
            m.model.set_real(ay, y_att).map_err(|e| e.to_string())?;
            y_att = m.model.get_real(ay_att);
            a = if n == 0 {
                m.model.get_real(aa)
            } else {
                a + m.model.get_real(aa)
            };
        }
        let (mut y_cor, mut alarm, mut status, mut aux, mut reference) = (y_att, false, 0, f64::NAN, 0.0);
        if let Some((m, v)) = self.mitigation.as_mut() {
            aux = self.plant.model.get_real(output_vr(j, self.odom));
            if self.relative {
                // The receiver's own position sensor, and its odometry off the rate.
                reference = meas[i][axis];
                aux -= self.plant.model.get_real(output_vr(i, self.odom));
                m.model.set_real(v.reference, reference).map_err(|e| e.to_string())?;
            }
            m.model.set_real(v.y, y_att).map_err(|e| e.to_string())?;
            m.model.set_real(v.aux, aux).map_err(|e| e.to_string())?;
            y_cor = m.model.get_real(v.corrected);
            alarm = m.model.get_boolean(v.alarm);
            status = v.status.map_or(0, |s| m.model.get_integer(s));
        }
        for &(from, to) in &self.all_links {
            for ax in 0..2 {
                let v = if (from, to, ax) == (j, i, axis) {
                    y_cor
                } else {
                    meas[from][ax]
                };
                self.plant
                    .model
                    .set_real(link_vr(from, to, ax), v)
                    .map_err(|e| e.to_string())?;
            }
        }
        tr.y.push(y);
        tr.y_attacked.push(y_att);
        tr.y_corrected.push(y_cor);
        tr.a.push(a);
        tr.alarm.push(alarm);
        tr.status.push(status);
        tr.aux.push(aux);
        tr.reference.push(reference);
        self.plant.model.do_step(t, STEP, &NoLog).map_err(|e| e.to_string())?;
        for m in &mut self.attack {
            m.model.do_step(t, STEP, &NoLog).map_err(|e| e.to_string())?;
        }
        if let Some((m, _)) = self.mitigation.as_mut() {
            m.model.do_step(t, STEP, &NoLog).map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// Takes over `other`'s state: what each model computed, through the models' own FMU
    /// state (the inputs are set again at every step, the parameters are this loop's).
    fn copy_from(&mut self, other: &Loop) -> Result<(), String> {
        fn copy<M: FmuModel>(to: &mut M, from: &M) -> Result<(), String> {
            match from.dynamic() {
                Some(d) => to.restore(d).map_err(|e| format!("{}: {e}", M::info().model_name)),
                None => Ok(()),
            }
        }
        copy(&mut self.plant.model, &other.plant.model)?;
        for (to, from) in self.attack.iter_mut().zip(&other.attack) {
            copy(&mut to.model, &from.model)?;
        }
        if let (Some((to, _)), Some((from, _))) = (self.mitigation.as_mut(), other.mitigation.as_ref()) {
            copy(&mut to.model, &from.model)?;
        }
        Ok(())
    }
}

pub fn run(setup: &Setup) -> Result<Trace, String> {
    let mut l = Loop::new(setup)?;
    let mut tr = Trace::default();
    for k in 0..steps(setup) {
        l.step(k, &mut tr)?;
    }
    Ok(tr)
}

/// The leader's reference at every communication point of a run of the plant alone with
/// these parameters, for `stop_time` seconds.
pub fn leader_references(plant: Vec<(&'static str, Value)>, stop_time: f64) -> Result<Vec<LeaderReference>, String> {
    let setup = Setup::plant_only(plant, stop_time);
    let mut l = Loop::new(&setup)?;
    let mut tr = Trace::default();
    let mut out = Vec::with_capacity(steps(&setup));
    for k in 0..steps(&setup) {
        out.push(l.plant.model.leader_reference_now());
        l.step(k, &mut tr)?;
    }
    Ok(out)
}

fn steps(setup: &Setup) -> usize {
    (setup.stop_time / STEP).round() as usize
}

/// The per-hop oracle: FdiMitigation's `forecaster` chosen again every `hop` samples
/// among `candidates`, in hindsight.
#[derive(Clone, Debug, PartialEq)]
pub struct Oracle {
    /// `forecaster` values (e.g. the base models 2..=9).
    pub candidates: Vec<i32>,
    /// Samples between two choices (Stage I's hop, `M − L`, is where the stack can switch).
    pub hop: usize,
    /// Samples past the hop over which each candidate is also judged, going on alone (the
    /// alarm's bound, `max_mitigation`, is how far a free run's choice reaches).
    pub lookahead: usize,
    pub judge: Judge,
}

/// What the oracle keeps a hop for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Judge {
    /// The output nearest the genuine measurement (the forecaster's own measure).
    Output,
    /// The attacked robot nearest its path in the no-attack twin (the loop's measure).
    Deviation,
}

impl Judge {
    /// Sum of squares over `t`, whose first sample is communication point `k0`: of
    /// `y_corrected − y`, or of the attacked robot's distance from its place in `twin`.
    fn score(self, t: &Trace, k0: usize, twin: Option<(&Trace, usize)>) -> f64 {
        match (self, twin) {
            (Judge::Output, _) => output_error(t),
            (Judge::Deviation, Some((twin, robot))) => t
                .pose
                .iter()
                .zip(&twin.pose[k0..])
                .map(|(p, q)| (p[robot][0] - q[robot][0]).powi(2) + (p[robot][1] - q[robot][1]).powi(2))
                .sum(),
            (Judge::Deviation, None) => f64::NAN,
        }
    }
}

/// One hop of an oracle run: the candidate taken (its `forecaster` value) and whether the
/// candidates' hops differed at all (when nothing is mitigated they are all the same).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Choice {
    pub forecaster: i32,
    pub decisive: bool,
}

/// Sum of squares of `y_corrected − y`: how far the output was from the genuine measurement.
pub fn output_error(t: &Trace) -> f64 {
    t.y_corrected.iter().zip(&t.y).map(|(c, y)| (c - y).powi(2)).sum()
}

/// A greedy per-hop oracle in closed loop. At the start of each hop every candidate takes
/// over the state of the loop so far (plant, attack, and the mitigation through its FMU
/// state) and runs the hop with its own forecaster. Where the hops differ, each candidate
/// also runs on alone for `lookahead` samples from its hop's end, and the candidate whose
/// output lies nearest the genuine measurement over its hop and lookahead (least squares;
/// with [`Judge::Deviation`], whose robot lies nearest its path in `twin`, the no-attack
/// run of the same plant: the twin's trace and the attacked robot, 0-based) is kept for
/// the hop; where they do not, and on ties, the candidate of the previous hop stays (the
/// first one at the start). So each hop's model is the one that wins the next `hop +
/// lookahead` samples in hindsight (on the output: the label the plant's Stage I learns),
/// but chosen in the loop. Greedy: a choice knows its own future alone, not the choices to
/// come, so it bounds what a per-hop selector of that label reaches, not what any sequence
/// of choices could. The setup's own `forecaster` is replaced by each candidate's. Returns
/// the run's trace, as [`run`] gives it, and the choice made at each hop.
pub fn run_oracle(
    setup: &Setup,
    oracle: &Oracle,
    twin: Option<(&Trace, usize)>,
) -> Result<(Trace, Vec<Choice>), String> {
    if oracle.candidates.is_empty() || oracle.hop == 0 {
        return Err("an oracle needs candidates and a hop of at least one sample".into());
    }
    if oracle.judge == Judge::Deviation && twin.is_none_or(|(t, r)| t.pose.len() < steps(setup) || r >= N) {
        return Err("an oracle judged on the deviation needs the no-attack twin's whole run and a robot".into());
    }
    let base = setup
        .mitigation
        .as_ref()
        .ok_or("an oracle needs FdiMitigation in the link")?;
    let loops_of = |c: i32| {
        let mut p: Vec<_> = base.iter().copied().filter(|&(n, _)| n != "forecaster").collect();
        p.push(("forecaster", Value::Int(c)));
        Loop::new(&Setup {
            mitigation: Some(p),
            ..setup.clone()
        })
    };
    let mut loops = oracle
        .candidates
        .iter()
        .map(|&c| loops_of(c))
        .collect::<Result<Vec<_>, _>>()?;
    // Where each candidate looks ahead, leaving its hop's end as it is.
    let mut scouts = match oracle.lookahead {
        0 => Vec::new(),
        _ => oracle
            .candidates
            .iter()
            .map(|&c| loops_of(c))
            .collect::<Result<Vec<_>, _>>()?,
    };
    let (steps, mut chosen) = (steps(setup), 0);
    let mut tr = Trace::default();
    let mut choices = Vec::new();
    for k0 in (0..steps).step_by(oracle.hop) {
        let end = (k0 + oracle.hop).min(steps);
        for c in (0..loops.len()).filter(|&c| c != chosen) {
            let (to, from) = pair(&mut loops, c, chosen);
            to.copy_from(from)?;
        }
        let mut hops = Vec::with_capacity(loops.len());
        for l in &mut loops {
            let mut hop = Trace::default();
            for k in k0..end {
                l.step(k, &mut hop)?;
            }
            hops.push((oracle.judge.score(&hop, k0, twin), hop));
        }
        let first = &hops[0].1.y_corrected;
        let decisive = hops.iter().any(|(_, h)| h.y_corrected != *first);
        let mut scores: Vec<f64> = hops.iter().map(|(e, _)| *e).collect();
        if decisive {
            for (c, scout) in scouts.iter_mut().enumerate() {
                scout.copy_from(&loops[c])?;
                let mut ahead = Trace::default();
                for k in end..(end + oracle.lookahead).min(steps) {
                    scout.step(k, &mut ahead)?;
                }
                scores[c] += oracle.judge.score(&ahead, end, twin);
            }
        }
        let least = scores.iter().copied().fold(f64::INFINITY, f64::min);
        if scores[chosen] != least {
            chosen = scores.iter().position(|&e| e == least).unwrap_or(0);
        }
        tr.extend(hops.swap_remove(chosen).1);
        choices.push(Choice {
            forecaster: oracle.candidates[chosen],
            decisive,
        });
    }
    Ok((tr, choices))
}

/// `loops[a]` mutably and `loops[b]` shared, `a ≠ b`.
fn pair(loops: &mut [Loop], a: usize, b: usize) -> (&mut Loop, &Loop) {
    if a < b {
        let (lo, hi) = loops.split_at_mut(b);
        (&mut lo[a], &hi[0])
    } else {
        let (lo, hi) = loops.split_at_mut(a);
        (&mut hi[0], &lo[b])
    }
}

/// Distance between one robot's true paths in two runs, per sample.
pub fn deviation(a: &Trace, b: &Trace, robot: usize) -> Vec<f64> {
    a.pose
        .iter()
        .zip(&b.pose)
        .map(|(p, q)| (p[robot][0] - q[robot][0]).hypot(p[robot][1] - q[robot][1]))
        .collect()
}
