//! Project tasks: `cargo xtask model-description` writes `modelDescription/*.xml` from the
//! variable tables; `cargo xtask package [--out DIR]` builds the release libraries and
//! writes `DIR/{RobotFormation,AttackSource,FdiMitigation}.fmu` and `DIR/AttackMitigation.ssp`
//! (default `DIR` = `dist`); `cargo xtask bench-steps` prints the cost of one `fmi2DoStep`
//! of each FMU; `cargo xtask campaign` runs the no-harm campaign (`cosim-tests/campaign`);
//! `cargo xtask plant-data` writes the plant's training data for `models/train`.
//!
//! `FdiMitigation.fmu` carries the learned models in `resources/models/`: `selection.json`
//! and the ONNX files of its default classifier and of its learned forecasters (the other
//! classifiers the config lists stay out; the FMU loads only the default one).

mod bench;
mod campaign;
mod plant_data;
mod zip;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use clap::{Parser, Subcommand};

use fdi_mitigation::{FdiMitigation, MODELS_DIR};
use fmi_export::{xml::model_description, FmuModel};
use plant::{AttackSource, RobotFormation};

/// Every FMU: (modelIdentifier, cargo package, modelDescription.xml).
fn fmus() -> Vec<(&'static str, &'static str, String)> {
    vec![
        (
            RobotFormation::info().model_identifier,
            "robot-formation-fmu",
            model_description::<RobotFormation>(),
        ),
        (
            AttackSource::info().model_identifier,
            "attack-source-fmu",
            model_description::<AttackSource>(),
        ),
        (
            FdiMitigation::info().model_identifier,
            "fdi-mitigation-fmu",
            model_description::<FdiMitigation>(),
        ),
    ]
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask sits in the workspace")
        .to_path_buf()
}

fn write_model_descriptions() -> Result<(), String> {
    let dir = root().join("modelDescription");
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for (id, _, xml) in fmus() {
        let path = dir.join(format!("{id}.xml"));
        std::fs::write(&path, xml).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn read(path: &Path) -> Result<Vec<u8>, String> {
    std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))
}

/// The model set `FdiMitigation.fmu` carries: the one trained on the plant's own signals
/// (`python -m models.train plant`); the benchmark-trained set in `models/` serves the
/// paper's tables (`models/REPORT.md`).
pub const FMU_MODELS: &str = "models/plant";

/// `resources/models/` of the set in `dir`: the selection config and the ONNX files the FMU
/// loads, as (path in the archive, bytes); a folder's path ends in `/`.
pub(crate) fn model_resources(dir: &Path) -> Result<Vec<(String, Vec<u8>)>, String> {
    let text = read(&dir.join(fdi_models::stack::CONFIG_FILE))?;
    let config = fdi_models::SelectionConfig::from_json(&String::from_utf8_lossy(&text)).map_err(|e| e.to_string())?;
    let mut entries = vec![
        (format!("resources/{MODELS_DIR}/"), Vec::new()),
        (
            format!("resources/{MODELS_DIR}/{}", fdi_models::stack::CONFIG_FILE),
            text,
        ),
    ];
    let mut folders = std::collections::BTreeSet::new();
    for (name, file) in config.onnx_files() {
        if config.classifiers.iter().any(|c| c.name == name) && name != config.classifier {
            continue;
        }
        // Verified here too: a stale file fails the packaging, not the importer.
        let bytes = fdi_models::stack::verified_bytes(&dir, file).map_err(|e| e.to_string())?;
        if let Some(parent) = Path::new(&file.file).parent().filter(|p| !p.as_os_str().is_empty()) {
            if folders.insert(parent.to_path_buf()) {
                entries.push((format!("resources/{MODELS_DIR}/{}/", parent.display()), Vec::new()));
            }
        }
        entries.push((format!("resources/{MODELS_DIR}/{}", file.file), bytes));
    }
    Ok(entries)
}

/// The shared library at `lib` without its symbol table and debug sections (binutils'
/// `strip --strip-unneeded`, which keeps the exported `fmi2*` functions): the copy that
/// goes into the `.fmu`.
fn stripped(lib: &Path) -> Result<Vec<u8>, String> {
    let copy = lib.with_extension("stripped.so");
    std::fs::copy(lib, &copy).map_err(|e| format!("{}: {e}", lib.display()))?;
    let status = Command::new("strip")
        .arg("--strip-unneeded")
        .arg(&copy)
        .status()
        .map_err(|e| format!("strip (binutils, needed to package the FMUs): {e}"))?;
    if !status.success() {
        return Err(format!("strip --strip-unneeded {} failed: {status}", copy.display()));
    }
    read(&copy)
}

fn package(out: &Path) -> Result<(), String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(root()).args(["build", "--release", "--quiet"]);
    for (_, pkg, _) in fmus() {
        cmd.args(["-p", pkg]);
    }
    let status = cmd.status().map_err(|e| format!("cargo build: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build failed: {status}"));
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target"));
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut built = Vec::new();
    for (id, _, xml) in fmus() {
        let lib = stripped(&target.join("release").join(format!("lib{id}.so")))?;
        let mut entries = vec![
            ("modelDescription.xml".to_string(), xml.into_bytes()),
            ("binaries/".to_string(), Vec::new()),
            ("binaries/linux64/".to_string(), Vec::new()),
            (format!("binaries/linux64/{id}.so"), lib),
            ("resources/".to_string(), Vec::new()),
        ];
        if id == FdiMitigation::info().model_identifier {
            entries.extend(model_resources(&root().join(FMU_MODELS))?);
        }
        let path = out.join(format!("{id}.fmu"));
        let bytes = zip::write_zip(&entries).map_err(|e| e.to_string())?;
        std::fs::write(&path, &bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {} ({} KiB)", path.display(), bytes.len() / 1024);
        built.push((id, bytes));
    }
    // The two-FMU system of cosim-tests/ssp: the committed SSD plus the FMUs it names.
    let ssd = read(&root().join("cosim-tests/ssp/SystemStructure.ssd"))?;
    let mut entries = vec![
        ("SystemStructure.ssd".to_string(), ssd),
        ("resources/".to_string(), Vec::new()),
    ];
    for (id, bytes) in &built {
        if *id != "RobotFormation" {
            entries.push((format!("resources/{id}.fmu"), bytes.clone()));
        }
    }
    let path = out.join("AttackMitigation.ssp");
    let bytes = zip::write_zip(&entries).map_err(|e| e.to_string())?;
    std::fs::write(&path, &bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {}", path.display());
    Ok(())
}

/// Project tasks: model descriptions, packaging, benchmarks, the no-harm campaign.
#[derive(Parser)]
#[command(name = "cargo xtask")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Writes modelDescription/*.xml from the variable tables.
    ModelDescription,
    /// Builds the release libraries and writes the FMUs and the SSP.
    Package {
        /// Output folder (default: dist in the repository).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Prints the cost of one fmi2DoStep of each FMU.
    BenchSteps {
        /// The learned models' folder (`selection.json` and its ONNX files), as the FMU's
        /// `resources/models/`; default: the set the FMU carries.
        #[arg(long)]
        models: Option<PathBuf>,
        /// The learned stack's `classifier_steps` (default: the FMU's).
        #[arg(long)]
        classifier_steps: Option<i32>,
    },
    /// Runs the no-harm campaign (cosim-tests/campaign).
    Campaign(campaign::CampaignArgs),
    /// Runs the working day: the patrol for hours, without attack and with an attack
    /// every 20 minutes, on every link of the campaign (cosim-tests/campaign, `day`).
    WorkingDay(campaign::DayArgs),
    /// Writes the plant's operational training data (npy + manifest.json) for
    /// `python -m models.train`: trusted series and attacked ones with ground truth.
    PlantData {
        /// Output folder (default out/plant-data).
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let result = match Cli::parse().task {
        Task::ModelDescription => write_model_descriptions(),
        Task::BenchSteps {
            models,
            classifier_steps,
        } => bench::run(&models.unwrap_or_else(|| root().join(FMU_MODELS)), classifier_steps),
        Task::Campaign(args) => campaign::main(args, &root()),
        Task::WorkingDay(args) => campaign::day_main(args, &root()),
        Task::PlantData { out } => plant_data::main(
            &out.unwrap_or_else(|| root().join("out/plant-data")),
            std::thread::available_parallelism().map_or(2, |n| n.get()),
        ),
        Task::Package { out } => package(&out.unwrap_or_else(|| root().join("dist"))),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed XML files are what the variable tables generate.
    #[test]
    fn committed_model_descriptions_match_the_code() {
        for (id, _, xml) in fmus() {
            let path = root().join("modelDescription").join(format!("{id}.xml"));
            let committed = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(
                committed == xml,
                "{} differs from the code's variable table: run `cargo xtask model-description` and commit",
                path.display()
            );
        }
    }
}
