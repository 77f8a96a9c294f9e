//! `duet simulate`: compiles a demonstration, runs its plan on two simulated Pandas in the world
//! seeded from the demonstration, and checks the replica (every manipulated object within 2 cm
//! and 10° of where the demonstration left it, no safety stop). Also `duet compile --emit
//! rust` (`emit_rust.rs`), which writes the same plan and world as a Cargo project.
//!
//! The simulation takes a plan and a demonstration to seed the world from: the demonstration's
//! own plan, or a DSL plan or a BehaviorTree.CPP document with the recording given by `--demo`.
//!
//! `--engine` picks the world that judges the replica: `mujoco` (physics; the default in a
//! build with the `mujoco` feature), `kinematic` (the runtime's own world; the default
//! otherwise), or `both`, side by side. `--json` prints the same as data.

use std::path::Path;

use duet_backends::simulate::{Engine, MUJOCO_SETUP, Replica, replica_text, simulate_with};
use duet_frontend::{Place, ReadError};
use duet_ir::Code;
use duet_ir::timeline::{fixed, pose_array};
use serde::Serialize;

use crate::RecordingArgs;
use crate::plan_file::demonstration_and_plan;

/// The engines `--engine` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineChoice {
    /// Two Pandas in MuJoCo: grasps hold by friction.
    Mujoco,
    /// The runtime's kinematic world.
    Kinematic,
    /// Both, side by side.
    Both,
}

impl EngineChoice {
    /// The engine without `--engine`.
    pub fn default_choice() -> EngineChoice {
        match Engine::default_engine() {
            Engine::Mujoco => EngineChoice::Mujoco,
            Engine::Kinematic => EngineChoice::Kinematic,
        }
    }

    fn engines(self) -> &'static [Engine] {
        match self {
            EngineChoice::Mujoco => &[Engine::Mujoco],
            EngineChoice::Kinematic => &[Engine::Kinematic],
            EngineChoice::Both => &[Engine::Kinematic, Engine::Mujoco],
        }
    }
}

/// Runs `duet simulate`: prints the replica; an error (exit status 1) when it fails.
pub fn run(
    args: &RecordingArgs,
    demo: Option<&Path>,
    engine: Option<EngineChoice>,
    json: bool,
) -> Result<(), ReadError> {
    let choice = engine.unwrap_or_else(EngineChoice::default_choice);
    // Say what is missing before compiling anything.
    if let Some(missing) = choice.engines().iter().find(|engine| !engine.available()) {
        return Err(ReadError::error(
            Code::EngineUnavailable,
            args.path.display().to_string(),
            Place::File,
            format!("--engine {}: {MUJOCO_SETUP}", missing.as_str()),
        ));
    }
    let (demonstration, plan) = demonstration_and_plan(args, demo)?;
    let source = demonstration.session.source().to_owned();
    let mut replicas = Vec::new();
    for &engine in choice.engines() {
        let replica = simulate_with(
            engine,
            &plan,
            &demonstration.sampled,
            &demonstration.scene,
            &demonstration.robots,
            demonstration.session.parameters().runtime,
            &duet_backends::simulate::Shapes::new(),
        )
        .map_err(|why| {
            ReadError::error(
                Code::EngineUnavailable,
                source.clone(),
                Place::File,
                format!("--engine {}: {why}", engine.as_str()),
            )
        })?;
        replicas.push(replica);
    }
    let text = if json {
        json_text(&source, &replicas)
    } else {
        match replicas.as_slice() {
            [one] => format!(
                "{source}: the plan simulated on two Pandas{}\n{}",
                match one.engine {
                    Engine::Kinematic => "",
                    Engine::Mujoco => " in MuJoCo",
                },
                replica_text(one)
            ),
            many => side_by_side(&source, many),
        }
    };
    {
        use std::io::Write as _;
        // A closed pipe is not an error of the simulation.
        let _ = std::io::stdout().write_all(text.as_bytes());
    }
    let failed: Vec<(Engine, &String)> = replicas
        .iter()
        .flat_map(|replica| {
            replica
                .failures
                .iter()
                .map(move |failure| (replica.engine, failure))
        })
        .collect();
    match failed.as_slice() {
        [] => Ok(()),
        [(engine, first), rest @ ..] => Err(ReadError::error(
            Code::ReplicaFailed,
            source,
            Place::File,
            format!(
                "the replica failed{}: {first}{}",
                if replicas.len() > 1 {
                    format!(" ({} engine)", engine.as_str())
                } else {
                    String::new()
                },
                if rest.is_empty() {
                    String::new()
                } else {
                    format!(" (and {} more causes above)", rest.len())
                }
            ),
        )),
    }
}

/// Two verdicts side by side: per object each engine's distance, angle and verdict, then each
/// engine's report.
fn side_by_side(source: &str, replicas: &[Replica]) -> String {
    use std::fmt::Write as _;
    let mut text = format!("{source}: the plan simulated on two Pandas, engines side by side\n");
    let _ = write!(text, "{:<24}", "object");
    for replica in replicas {
        let _ = write!(text, " | {:^28}", replica.engine.as_str());
    }
    let _ = writeln!(text);
    let names: Vec<&str> = replicas
        .first()
        .map(|replica| {
            replica
                .objects
                .iter()
                .map(|object| object.name.as_str())
                .collect()
        })
        .unwrap_or_default();
    for name in names {
        let _ = write!(text, "{:<24}", format!("{name:?}"));
        for replica in replicas {
            let cell = match replica.objects.iter().find(|object| object.name == name) {
                Some(object) => format!(
                    "{:>9} {:>8} {:>4}",
                    if object.distance_m.is_finite() {
                        format!("{:.4} m", object.distance_m)
                    } else {
                        "missing".to_owned()
                    },
                    object.angle_rad.map_or_else(
                        || "(none)".to_owned(),
                        |a| format!("{:.2}°", a.to_degrees())
                    ),
                    if object.ok { "ok" } else { "off" }
                ),
                None => "-".to_owned(),
            };
            let _ = write!(text, " | {cell:>28}");
        }
        let _ = writeln!(text);
    }
    let _ = write!(text, "{:<24}", "verdict");
    for replica in replicas {
        let verdict = if replica.success() {
            "succeeded".to_owned()
        } else {
            format!("failed ({} causes)", replica.failures.len())
        };
        let _ = write!(text, " | {verdict:^28}");
    }
    let _ = writeln!(text);
    for replica in replicas {
        let _ = writeln!(text, "\n[{}]", replica.engine.as_str());
        text.push_str(&replica_text(replica));
    }
    text
}

#[derive(Serialize)]
struct JsonFile<'a> {
    source: &'a str,
    replicas: Vec<JsonReplica>,
}

#[derive(Serialize)]
struct JsonReplica {
    engine: &'static str,
    success: bool,
    failures: Vec<String>,
    robot_time_s: f64,
    arm_time_s: [f64; 2],
    closest_arms_m: Option<f64>,
    nodes_run: usize,
    objects: Vec<JsonObject>,
    /// Physics only.
    physics: Option<JsonPhysics>,
}

#[derive(Serialize)]
struct JsonObject {
    name: String,
    ok: bool,
    distance_m: Option<f64>,
    angle_deg: Option<f64>,
    /// x, y, z (m), qx, qy, qz, qw.
    demonstrated: [f64; 7],
    simulated: Option<[f64; 7]>,
}

#[derive(Serialize)]
struct JsonPhysics {
    simulated_s: f64,
    steps: u64,
    estimated_shapes: usize,
    contacts: Vec<JsonContact>,
}

#[derive(Serialize)]
struct JsonContact {
    rule: &'static str,
    what: String,
    first_s: f64,
    last_s: f64,
    depth_m: f64,
    arm: Option<&'static str>,
    node: Option<String>,
}

fn json_text(source: &str, replicas: &[Replica]) -> String {
    let file = JsonFile {
        source,
        replicas: replicas
            .iter()
            .map(|replica| {
                let summary = &replica.run.summary;
                JsonReplica {
                    engine: replica.engine.as_str(),
                    success: replica.success(),
                    failures: replica.failures.clone(),
                    robot_time_s: fixed(summary.robot_time_s),
                    arm_time_s: summary.arm_time_s.map(fixed),
                    closest_arms_m: summary.closest_arms_m.map(fixed),
                    nodes_run: summary.log.len(),
                    objects: replica
                        .objects
                        .iter()
                        .map(|object| JsonObject {
                            name: object.name.clone(),
                            ok: object.ok,
                            distance_m: object
                                .distance_m
                                .is_finite()
                                .then(|| fixed(object.distance_m)),
                            angle_deg: object.angle_rad.map(|a| fixed(a.to_degrees())),
                            demonstrated: pose_array(&object.demonstrated),
                            simulated: object.simulated.as_ref().map(pose_array),
                        })
                        .collect(),
                    physics: replica.physics.as_ref().map(|physics| JsonPhysics {
                        simulated_s: fixed(physics.simulated_s),
                        steps: physics.steps,
                        estimated_shapes: physics.estimated_shapes,
                        contacts: replica
                            .contacts
                            .iter()
                            .map(|contact| JsonContact {
                                rule: contact.rule.as_str(),
                                what: contact.what.clone(),
                                first_s: fixed(contact.first_s),
                                last_s: fixed(contact.last_s),
                                depth_m: fixed(contact.depth_m),
                                arm: contact.arm.map(|arm| arm.as_str()),
                                node: contact.node.clone(),
                            })
                            .collect(),
                    }),
                }
            })
            .collect(),
    };
    match serde_json::to_string_pretty(&file) {
        Ok(text) => text + "\n",
        Err(error) => format!("{{\"error\": {:?}}}\n", error.to_string()),
    }
}
