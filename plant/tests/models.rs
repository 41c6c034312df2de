//! The plant models through their safe FMI trait, without the C ABI.

use fmi_export::variables::{guid, Table};
mod common;

use common::{start, vr_of, NoLog};
use fmi_export::FmuModel;
use plant::robot_formation::{link_vr, links, output_vr, FORMATION, N};
use plant::{AttackSource, RobotFormation};

#[test]
fn tables_are_well_formed_and_guids_differ() {
    // Table::of panics on duplicate references or names.
    Table::of::<RobotFormation>();
    Table::of::<AttackSource>();
    assert_ne!(guid::<RobotFormation>(), guid::<AttackSource>());
    assert_eq!(guid::<RobotFormation>(), guid::<RobotFormation>());
}

/// Closes the loop with every link wired directly; `perturb` runs before each sample.
fn formation_run(
    samples: usize,
    integral_gain: f64,
    mut perturb: impl FnMut(usize, &mut RobotFormation),
) -> Vec<[[f64; 2]; N]> {
    let vars = RobotFormation::variables();
    let mut m = start::<RobotFormation>(|m| {
        m.set_real(vr_of(&vars, "consensus_integral_gain"), integral_gain)
            .unwrap()
    });
    let mut path = Vec::new();
    for k in 0..samples {
        for (j, i) in links() {
            for axis in 0..2 {
                let meas = m.get_real(output_vr(j, if axis == 0 { "x_meas" } else { "y_meas" }));
                m.set_real(link_vr(j, i, axis), meas).unwrap();
            }
        }
        perturb(k, &mut m);
        m.do_step(k as f64 * 0.05, 0.05, &NoLog).unwrap();
        path.push(std::array::from_fn(|r| {
            [m.get_real(output_vr(r, "x")), m.get_real(output_vr(r, "y"))]
        }));
    }
    path
}

fn formation_error(p: &[[f64; 2]; N]) -> f64 {
    (1..N)
        .map(|i| ((p[i][0] - p[0][0] - FORMATION[i][0]).powi(2) + (p[i][1] - p[0][1] - FORMATION[i][1]).powi(2)).sqrt())
        .fold(0.0, f64::max)
}

#[test]
fn formation_converges_to_the_square_while_moving() {
    let path = formation_run(300, 0.25, |_, _| {});
    assert!(formation_error(&path[299]) < 0.05, "{}", formation_error(&path[299]));
    // Without the integral term the followers trail the moving leader by about V/k = 0.7 m.
    let plain = formation_run(300, 0.0, |_, _| {});
    let e = formation_error(&plain[299]);
    assert!((e - 0.7).abs() < 0.1, "lag {e}");
}

#[test]
fn a_one_step_perturbation_of_five_centimetres_decays() {
    let base = formation_run(300, 0.25, |_, _| {});
    // Robot 3's x reading, as every controller receives it, is 0.05 m off for one sample.
    let hit = formation_run(300, 0.25, |k, m| {
        if k == 100 {
            for (j, i) in links() {
                if j == 2 {
                    let v = m.get_real(link_vr(j, i, 0));
                    m.set_real(link_vr(j, i, 0), v + 0.05).unwrap();
                }
            }
        }
    });
    let diff = |k: usize| {
        (0..N)
            .map(|r| {
                (base[k][r][0] - hit[k][r][0])
                    .abs()
                    .max((base[k][r][1] - hit[k][r][1]).abs())
            })
            .fold(0.0, f64::max)
    };
    let peak = (100..300).map(diff).fold(0.0, f64::max);
    assert!(peak > 1e-3, "the perturbation reached the robots");
    assert!(diff(299) < 0.1 * peak, "decays: peak {peak}, end {}", diff(299));
}

#[test]
fn orientation_is_updated_before_the_position() {
    let mut m = start::<RobotFormation>(|_| {});
    let (x0, y0) = (m.get_real(output_vr(0, "x")), m.get_real(output_vr(0, "y")));
    for (j, i) in links() {
        for axis in 0..2 {
            m.set_real(
                link_vr(j, i, axis),
                m.get_real(output_vr(j, if axis == 0 { "x" } else { "y" })),
            )
            .unwrap();
        }
    }
    for k in 0..3 {
        m.do_step(k as f64 * 0.05, 0.05, &NoLog).unwrap();
    }
    let (x1, y1) = (m.get_real(output_vr(0, "x")), m.get_real(output_vr(0, "y")));
    assert!(x1 < x0 && y1 < y0, "moves towards the destination");
    // eq 4.1: the last step is along the new heading θ_{t+1}, and odometry reports it.
    let theta = m.get_real(output_vr(0, "theta"));
    let (vx, vy) = (m.get_real(output_vr(0, "vx_odom")), m.get_real(output_vr(0, "vy_odom")));
    assert!((vy.atan2(vx) - theta).abs() < 1e-12);
}

#[test]
fn sensor_noise_is_seeded_and_has_the_set_spread() {
    let vars = RobotFormation::variables();
    let noisy = |seed: i32| {
        let mut m = start::<RobotFormation>(|m| {
            m.set_real(vr_of(&vars, "noise_std"), 0.02).unwrap();
            m.set_integer(vr_of(&vars, "seed"), seed).unwrap();
        });
        let mut errs = Vec::new();
        for k in 0..400 {
            errs.push(m.get_real(output_vr(1, "x_meas")) - m.get_real(output_vr(1, "x")));
            m.do_step(k as f64 * 0.05, 0.05, &NoLog).unwrap();
        }
        errs
    };
    let a = noisy(1);
    assert_eq!(a, noisy(1));
    assert_ne!(a, noisy(2));
    let sd = (a.iter().map(|e| e * e).sum::<f64>() / a.len() as f64).sqrt();
    assert!((sd - 0.02).abs() < 0.003, "{sd}");
}

fn attack_series(kind: i32) -> Vec<f64> {
    let vars = AttackSource::variables();
    let mut m = start::<AttackSource>(|m| m.set_integer(vr_of(&vars, "kind"), kind).unwrap());
    let (y, a) = (vr_of(&vars, "y"), vr_of(&vars, "a"));
    (0..300)
        .map(|k| {
            let t = k as f64 * 0.05;
            m.set_real(y, (0.5 * t).sin()).unwrap();
            let out = m.get_real(a);
            m.do_step(t, 0.05, &NoLog).unwrap();
            out
        })
        .collect()
}

#[test]
fn every_attack_kind_is_active_only_in_its_window_and_deterministic() {
    for kind in 1..=7 {
        let a = attack_series(kind);
        assert_eq!(a, attack_series(kind), "kind {kind} is deterministic");
        assert!(a[..60].iter().all(|&x| x == 0.0), "kind {kind} before t_start");
        assert!(a[200..].iter().all(|&x| x == 0.0), "kind {kind} after t_stop");
        assert!(
            a[61..200].iter().any(|&x| x.abs() > 0.05),
            "kind {kind} injects something"
        );
    }
    assert!(attack_series(0).iter().all(|&x| x == 0.0));
}

#[test]
fn chirp_sweeps_from_f0_to_f1_and_replay_replays() {
    let a = attack_series(3);
    // Zero crossings are far apart at the start of the sweep and close at its end.
    let crossings: Vec<usize> = (61..200).filter(|&k| a[k - 1].signum() != a[k].signum()).collect();
    let first_gap = crossings[1] - crossings[0];
    let last_gap = crossings[crossings.len() - 1] - crossings[crossings.len() - 2];
    assert!(
        first_gap >= 3 * last_gap && last_gap <= 6,
        "gaps {first_gap} vs {last_gap}"
    );
    // replay: y_attacked(t) = y(t − 2 s), so a(t) = y(t − 2) − y(t).
    let r = attack_series(7);
    let t: f64 = 120.0 * 0.05;
    assert!(
        (r[120] - ((0.5 * (t - 2.0)).sin() - (0.5 * t).sin())).abs() < 1e-12,
        "{}",
        r[120]
    );
}
