//! Plant-side models of the co-simulation, as safe FMI models: the paper's four-robot
//! formation and the attack source. The `cdylib` crates beside this one export them.
#![forbid(unsafe_code)]

pub mod attack_source;
pub mod noise;
pub mod robot_formation;

pub use attack_source::AttackSource;
pub use robot_formation::RobotFormation;
