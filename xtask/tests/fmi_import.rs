//! The packaged FMUs loaded and stepped through a second importer: the `fmi` crate
//! (rust-fmi). Needs `dist/` from `cargo xtask package` (scripts/test.sh runs it first).

use std::path::PathBuf;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;

fn fmu(name: &str) -> Fmi2Import {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../dist")
        .join(format!("{name}.fmu"));
    assert!(
        path.is_file(),
        "{} is missing: run `cargo xtask package` first",
        path.display()
    );
    fmi::import::from_path::<Fmi2Import>(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn vr(import: &Fmi2Import, name: &str) -> u32 {
    import
        .model_description()
        .model_variables
        .variables
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

#[test]
fn attack_source_steps_and_injects_the_chirp() {
    let import = fmu("AttackSource");
    let mut inst = import.instantiate_cs("attack", false, false).expect("instantiate");
    assert_eq!(Common::get_version(&inst), "2.0");
    assert_eq!(inst.get_types_platform(), "default");
    inst.setup_experiment(None, 0.0, None).unwrap();
    Common::enter_initialization_mode(&mut inst).unwrap();
    Common::exit_initialization_mode(&mut inst).unwrap();
    let (y, a) = (vr(&import, "y"), vr(&import, "a"));
    let mut peak: f64 = 0.0;
    for k in 0..240 {
        let t = k as f64 * 0.05;
        inst.set_real(&[y], &[1.0]).unwrap();
        let mut out = [0.0];
        inst.get_real(&[a], &mut out).unwrap();
        if t < 3.0 {
            assert_eq!(out[0], 0.0);
        }
        peak = peak.max(out[0].abs());
        inst.do_step(t, 0.05, true).unwrap();
    }
    assert!(peak > 3.9 && peak <= 4.0, "peak {peak}");
    let mut time = [0.0];
    inst.get_real(&[0], &mut time).unwrap();
    assert!((time[0] - 12.0).abs() < 1e-9);
}

#[test]
fn robot_formation_and_mitigation_step_through_the_fmi_crate() {
    let robots = fmu("RobotFormation");
    let mitigation = fmu("FdiMitigation");
    let mut r = robots.instantiate_cs("robots", false, false).unwrap();
    let mut m = mitigation.instantiate_cs("mitigation", false, false).unwrap();
    for inst in [&mut r, &mut m] {
        inst.setup_experiment(None, 0.0, Some(5.0)).unwrap();
        Common::enter_initialization_mode(inst).unwrap();
        Common::exit_initialization_mode(inst).unwrap();
    }
    let x = vr(&robots, "robot[1].x_meas");
    let (ym, yc) = (vr(&mitigation, "y_measured"), vr(&mitigation, "y_corrected"));
    for k in 0..100 {
        let t = k as f64 * 0.05;
        let mut meas = [0.0];
        r.get_real(&[x], &mut meas).unwrap();
        m.set_real(&[ym], &[meas[0]]).unwrap();
        let mut corrected = [0.0];
        m.get_real(&[yc], &mut corrected).unwrap();
        assert_eq!(corrected[0], meas[0], "a clean signal passes unchanged");
        r.do_step(t, 0.05, true).unwrap();
        m.do_step(t, 0.05, true).unwrap();
    }
    let mut end = [0.0];
    r.get_real(&[vr(&robots, "robot[1].x")], &mut end).unwrap();
    assert!(
        end[0] < 39.0,
        "the leader moved towards the destination: x = {}",
        end[0]
    );
    // Past the stop time the FMU refuses the step.
    assert!(m.do_step(5.0, 0.05, true).is_err());
}

#[test]
fn the_learned_stack_loads_from_the_resources_this_importer_gives() {
    let mitigation = fmu("FdiMitigation");
    let mut m = mitigation.instantiate_cs("stack", false, false).unwrap();
    m.setup_experiment(None, 0.0, None).unwrap();
    m.set_integer(&[vr(&mitigation, "forecaster")], &[1]).unwrap();
    m.set_real(&[vr(&mitigation, "sample_period")], &[0.01]).unwrap();
    Common::enter_initialization_mode(&mut m).unwrap();
    Common::exit_initialization_mode(&mut m).unwrap();
    let ym = vr(&mitigation, "y_measured");
    let (level, model) = (vr(&mitigation, "complexity_level"), vr(&mitigation, "selected_model"));
    let mut out = [0];
    for k in 0..110 {
        let t = k as f64 * 0.01;
        let y = 3.0 * (std::f64::consts::TAU * 1.1 * t).sin() + 2.0 * (std::f64::consts::TAU * 0.6 * t + 0.4).sin();
        m.set_real(&[ym], &[y]).unwrap();
        m.do_step(t, 0.01, true).unwrap();
    }
    m.get_integer(&[level], &mut out).unwrap();
    assert!((1..=3).contains(&out[0]), "Stage I classified: level {}", out[0]);
    m.get_integer(&[model], &mut out).unwrap();
    assert!(
        out[0] == 0 || (2..=9).contains(&out[0]),
        "a base model of the stack or the eq 3.13 fallback serves: {}",
        out[0]
    );
}
