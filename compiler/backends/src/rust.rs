//! The Rust backend: a [`ValidPlan`] and its [`World`] as a small Cargo project that runs the
//! plan on the runtime of `duet-stdlib`, its only Duet dependency.
//!
//! ```text
//!  <dir>/Cargo.toml      package duet-plan-<name>; duet-stdlib by path (or version); feature franka
//!  <dir>/src/main.rs     the world (arms, objects at their first poses, unities), the command
//!                        line, the dry run in simulation, the real arms with --features franka
//!  <dir>/src/plan.rs     one function per subtree; control nodes as Rust control flow, each leaf
//!                        a call of its runtime node method
//!  <dir>/src/support.rs  the execution semantics shared with `duet simulate` (this crate's
//!                        `support` module, copied verbatim)
//! ```
//!
//! Names come from recordings and are untrusted: every string literal is written with Rust's
//! `{:?}` escaping, comments escape control characters, and identifiers (the subtrees'
//! functions, the package name) keep ASCII letters and digits only, behind a fixed prefix (so
//! no keyword and no leading digit), made unique with a suffix. The same plan gives the same
//! bytes.
//!
//! A leaf whose ports the typed call cannot take (a blackboard key on an arm or a number port)
//! is handed to `Runtime::run_leaf` with its port texts, which behaves exactly as the
//! interpreter does.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use duet_ir::{PlanNode, PortValue};
use duet_stdlib::catalog;
use duet_stdlib::runtime::{Arm, pose_text};

use crate::ValidPlan;
use crate::support::World;

/// The execution semantics both runs share, copied into every project as `src/support.rs`.
const SUPPORT: &str = include_str!("support.rs");

/// How the generated project depends on `duet-stdlib`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StdlibDependency {
    /// A path dependency, written as given (absolute, or relative to the project's folder).
    Path(String),
    /// A registry dependency of this version requirement.
    Version(String),
}

/// What the backend needs besides the plan and its world.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RustOptions {
    /// The plan's name: the package is `duet-plan-<name>` (sanitised).
    pub name: String,
    /// Where the plan came from, for the generated code's comments.
    pub source: String,
    /// How the project depends on `duet-stdlib`.
    pub stdlib: StdlibDependency,
}

/// A generated project: its files, by path relative to its folder, in a fixed order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Project {
    /// (relative path, contents).
    pub files: Vec<(String, String)>,
}

/// The project for `plan` running in `world`.
pub fn emit(plan: &ValidPlan, world: &World, options: &RustOptions) -> Project {
    let package = package_name(&options.name);
    Project {
        files: vec![
            ("Cargo.toml".to_owned(), cargo_toml(&package, options)),
            ("src/main.rs".to_owned(), main_rs(world, options)),
            ("src/plan.rs".to_owned(), plan_rs(plan, options)),
            ("src/support.rs".to_owned(), SUPPORT.to_owned()),
        ],
    }
}

/// `duet-plan-` and the name's ASCII letters and digits, lowercased, other runs as `-`.
pub fn package_name(name: &str) -> String {
    let mut out = String::from("duet-plan");
    for c in name.chars() {
        if c.is_ascii_alphanumeric() {
            if !out.ends_with('-') && out.len() == "duet-plan".len() {
                out.push('-');
            }
            out.push(c.to_ascii_lowercase());
        } else if !out.ends_with('-') && out.len() > "duet-plan".len() {
            out.push('-');
        }
        if out.len() >= 64 {
            break;
        }
    }
    while out.ends_with('-') {
        out.pop();
    }
    out
}

/// A Rust identifier for a subtree: `tree_` and its ASCII letters and digits lowercased, every
/// other character `_`, made unique against `used` with `_2`, `_3`, ….
pub fn tree_ident(id: &str, used: &mut Vec<String>) -> String {
    let body: String = id
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect();
    let base = format!("tree_{body}");
    let mut ident = base.clone();
    let mut n = 2;
    while used.contains(&ident) {
        ident = format!("{base}_{n}");
        n += 1;
    }
    used.push(ident.clone());
    ident
}

/// Text for a `//` comment: control characters and the like escaped, so nothing leaves the
/// comment's line.
fn comment(text: &str) -> String {
    text.escape_debug().to_string()
}

fn cargo_toml(package: &str, options: &RustOptions) -> String {
    let dependency = match &options.stdlib {
        StdlibDependency::Path(path) => format!("{{ path = {} }}", toml_string(path)),
        StdlibDependency::Version(version) => format!("{{ version = {} }}", toml_string(version)),
    };
    format!(
        r#"# Generated by `duet compile --emit rust` from {source}. Do not edit: compile again.
[package]
name = "{package}"
version = "0.1.0"
edition = "2024"
rust-version = "1.89"
publish = false

[dependencies]
duet-stdlib = {dependency}

[features]
# The real arms through franka-rs (FCI): `cargo run --release --features franka -- --arm-x ADDR --arm-y ADDR`.
franka = ["duet-stdlib/franka"]

# Inverse kinematics and trajectory checks are fast even in a debug build.
[profile.dev.package."*"]
opt-level = 1

# A project of its own, not a member of any enclosing workspace.
[workspace]
"#,
        source = comment(&options.source),
    )
}

/// A TOML basic string.
fn toml_string(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => {
                let _ = write!(out, "\\u{:04X}", u32::from(c));
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn main_rs(world: &World, options: &RustOptions) -> String {
    let mut out = String::new();
    let source = comment(&options.source);
    let _ = write!(
        out,
        r#"//! A two-arm plan compiled by Duet from {source}.
//!
//! `cargo run` simulates it (a dry run: every node planned and checked on two simulated
//! Pandas) and prints what it left: the outcome, the robot time, every object's final pose.
//! Exit status 0 when the plan succeeds, 1 when it fails or a safety check stops it.
//!
//! With `--features franka` it drives two real Pandas:
//! `cargo run --release --features franka -- --arm-x ADDR --arm-y ADDR [--execute]
//! [--speed-scale S] [--realtime]`. It reads where the arms stand, simulates the whole plan
//! from there first, and moves them only with `--execute` and only when that dry run
//! succeeded; the speed scale is 0.2 unless given. The objects are assumed where the
//! demonstration had them at its start.
//!
//! Generated by `duet compile --emit rust`; do not edit, compile again.

mod plan;
// The semantics shared with `duet simulate`; a plan uses only part of them.
#[allow(dead_code)]
mod support;

use std::process::ExitCode;

use duet_stdlib::runtime::{{Config, HOME, Object, Pose, Robots, Status, parse_pose}};

use support::{{Cx, Run, World}};

/// A pose from its text form (the compiler wrote every one of them, so all parse).
fn pose(text: &str) -> Pose {{
    parse_pose(text).unwrap_or_else(|_| Pose::identity())
}}

/// The scene of the demonstration: the arms, every object at its first pose, the unities.
fn world() -> World {{
    World {{
        robots: Robots {{
            bases: [pose({base_x:?}), pose({base_y:?})],
            start: [HOME, HOME],
        }},
        objects: vec![
"#,
        base_x = pose_text(&world.robots.bases[0]),
        base_y = pose_text(&world.robots.bases[1]),
    );
    for (name, object) in &world.objects {
        let _ = write!(
            out,
            "            (\n                {name:?}.to_owned(),\n                Object {{\n                    pose: pose({:?}),\n                    width_m: {:?},\n                    orientation_known: {},\n                }},\n            ),\n",
            pose_text(&object.pose),
            object.width_m,
            object.orientation_known
        );
    }
    out.push_str("        ],\n        unities: vec![\n");
    for (name, members) in &world.unities {
        let members: Vec<String> = members
            .iter()
            .map(|member| format!("{member:?}.to_owned()"))
            .collect();
        let _ = writeln!(
            out,
            "            ({name:?}.to_owned(), vec![{}]),",
            members.join(", ")
        );
    }
    out.push_str(
        r#"        ],
    }
}

/// Runs the plan, prints what it left, and says whether it succeeded.
fn execute(mut cx: Cx) -> bool {
    let result = plan::run(&mut cx);
    let run: Run = cx.finish(result);
    print!("{}", support::report(&run));
    run.result == Ok(Status::Success)
}

fn exit_code(success: bool) -> ExitCode {
    if success {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match start(&args) {
        Ok(code) => code,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}

/// The simulation (the only mode without the `franka` feature).
#[cfg(not(feature = "franka"))]
fn start(args: &[String]) -> Result<ExitCode, String> {
    if let Some(arg) = args.first() {
        return Err(format!(
            "unknown argument {arg:?}: this build only simulates (build with --features franka to drive the arms)"
        ));
    }
    Ok(exit_code(execute(Cx::simulated(&world(), Config::default()))))
}

/// The real arms: connect, simulate from where they stand, then move them with `--execute`.
#[cfg(feature = "franka")]
fn start(args: &[String]) -> Result<ExitCode, String> {
    use duet_stdlib::runtime::franka::FrankaArm;
    use duet_stdlib::runtime::{ArmBackend, Runtime};

    let (mut address_x, mut address_y, mut execute_arms, mut realtime) = (None, None, false, false);
    let mut speed_scale = 0.2;
    let mut rest = args.iter();
    while let Some(arg) = rest.next() {
        match arg.as_str() {
            "--arm-x" => address_x = rest.next().cloned(),
            "--arm-y" => address_y = rest.next().cloned(),
            "--execute" => execute_arms = true,
            "--realtime" => realtime = true,
            "--speed-scale" => {
                speed_scale = rest
                    .next()
                    .and_then(|s| s.parse::<f64>().ok())
                    .filter(|s| *s > 0.0 && *s <= 1.0)
                    .ok_or("--speed-scale needs a number in (0, 1]")?;
            }
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    let (Some(address_x), Some(address_y)) = (address_x, address_y) else {
        return Err("give both arms' addresses: --arm-x ADDR --arm-y ADDR".into());
    };
    let mut arm_x = FrankaArm::connect(&address_x, realtime).map_err(|e| format!("arm_x: {e}"))?;
    let mut arm_y = FrankaArm::connect(&address_y, realtime).map_err(|e| format!("arm_y: {e}"))?;
    let mut world = world();
    world.robots.start = [
        arm_x.joints().map_err(|e| format!("arm_x: {e}"))?,
        arm_y.joints().map_err(|e| format!("arm_y: {e}"))?,
    ];
    let config = Config {
        speed_scale,
        ..Config::default()
    };
    println!("dry run from where the arms stand:");
    if !execute(Cx::simulated(&world, config)) {
        println!("the dry run failed: the arms do not move");
        return Ok(exit_code(false));
    }
    if !execute_arms {
        println!("the dry run succeeded; pass --execute to move the arms");
        return Ok(ExitCode::SUCCESS);
    }
    let backends: [Box<dyn ArmBackend>; 2] = [Box::new(arm_x), Box::new(arm_y)];
    let runtime = Runtime::new(
        world.robots,
        Config {
            dry_run: false,
            ..config
        },
        backends,
    )
    .map_err(|stop| stop.to_string())?;
    println!("on the arms:");
    Ok(exit_code(execute(Cx::new(runtime, &world))))
}
"#,
    );
    out
}

/// Writes the plan's trees.
struct Writer {
    out: String,
    indent: usize,
    labels: usize,
    idents: BTreeMap<String, String>,
    uses_arm: bool,
}

impl Writer {
    fn line(&mut self, text: &str) {
        if text.is_empty() {
            self.out.push('\n');
            return;
        }
        for _ in 0..self.indent {
            self.out.push_str("    ");
        }
        self.out.push_str(text);
        self.out.push('\n');
    }

    fn label(&mut self, kind: &str) -> String {
        self.labels += 1;
        format!("'{kind}{}", self.labels)
    }

    /// Writes `let status = …;` for `node`.
    fn node(&mut self, node: &PlanNode) {
        match node {
            PlanNode::Sequence(children) | PlanNode::Fallback(children) => {
                let sequence = matches!(node, PlanNode::Sequence(_));
                let (kind, stop, otherwise) = if sequence {
                    ("sequence", "Failure", "Success")
                } else {
                    ("fallback", "Success", "Failure")
                };
                let label = self.label(kind);
                self.line(&format!("let status = {label}: {{"));
                self.indent += 1;
                for child in children {
                    self.node(child);
                    self.line(&format!("if status == Status::{stop} {{"));
                    self.line(&format!("    break {label} Status::{stop};"));
                    self.line("}");
                }
                self.line(&format!("Status::{otherwise}"));
                self.indent -= 1;
                self.line("};");
            }
            PlanNode::Parallel { success, children } => {
                let label = self.label("parallel");
                let n = children.len();
                self.line("let status = {");
                self.indent += 1;
                self.line("cx.parallel_begin();");
                self.line("let mut counts = (0, 0);");
                self.line(&format!("let decided = {label}: {{"));
                self.indent += 1;
                for child in children {
                    self.node(child);
                    self.line(&format!(
                        "if let Some(decided) = cx.parallel_step(&mut counts, status, {success}, {n}) {{"
                    ));
                    self.line(&format!("    break {label} Some(decided);"));
                    self.line("}");
                }
                self.line("None");
                self.indent -= 1;
                self.line("};");
                self.line("cx.parallel_end();");
                self.line(&format!(
                    "decided.unwrap_or(if counts.0 >= {success} {{ Status::Success }} else {{ Status::Failure }})"
                ));
                self.indent -= 1;
                self.line("};");
            }
            PlanNode::Retry { attempts, child } => {
                let attempts = attempts.map_or_else(|| "None".to_owned(), |n| format!("Some({n})"));
                self.line("let status = {");
                self.indent += 1;
                self.line(&format!("let mut guard = cx.retry_begin({attempts});"));
                self.line("loop {");
                self.indent += 1;
                self.node(child);
                self.line("if status == Status::Success {");
                self.line("    break Status::Success;");
                self.line("}");
                self.line("if cx.retry_failed(&mut guard) {");
                self.line("    break Status::Failure;");
                self.line("}");
                self.indent -= 1;
                self.line("}");
                self.indent -= 1;
                self.line("};");
            }
            PlanNode::Timeout { msec, child } => {
                self.line("let status = {");
                self.indent += 1;
                self.line("let start = cx.timeout_begin();");
                self.node(child);
                self.line(&format!("cx.timeout_end(start, {msec}, status)"));
                self.indent -= 1;
                self.line("};");
            }
            PlanNode::SubTree(id) => match self.idents.get(id).cloned() {
                Some(ident) => self.line(&format!("let status = {ident}(cx)?;")),
                // `validate` refuses undefined subtrees, so a valid plan has none.
                None => self.line("let status = Status::Failure;"),
            },
            // `validate` refuses unexpanded calls, so a valid plan has none.
            PlanNode::Call { .. } => self.line("let status = Status::Failure;"),
            PlanNode::Leaf { id, name, ports } => self.leaf(id, name, ports),
        }
    }

    fn leaf(&mut self, id: &str, name: &str, ports: &[(String, PortValue)]) {
        let texts: BTreeMap<&str, String> = ports
            .iter()
            .map(|(port, value)| (port.as_str(), value.text()))
            .collect();
        match typed_call(id, &texts) {
            Some((lines, uses_arm)) => {
                self.uses_arm |= uses_arm;
                self.line("let status = cx.leaf(|rt| {");
                self.indent += 1;
                self.line(&format!("let node = {name:?};"));
                for line in lines {
                    self.line(&line);
                }
                self.indent -= 1;
                self.line("})?;");
            }
            None => {
                let pairs: Vec<String> = texts
                    .iter()
                    .map(|(port, text)| format!("({port:?}, {text:?})"))
                    .collect();
                self.line("let status = cx.leaf(|rt| {");
                self.indent += 1;
                self.line(&format!(
                    "let ports: std::collections::BTreeMap<String, String> = [{}]",
                    pairs.join(", ")
                ));
                self.line("    .iter()");
                self.line("    .map(|(port, text)| (port.to_string(), text.to_string()))");
                self.line("    .collect();");
                self.line(&format!("rt.run_leaf({id:?}, {name:?}, &ports)"));
                self.indent -= 1;
                self.line("})?;");
            }
        }
    }
}

/// The body of a typed node call (after `let node = …;`), and whether it names an arm; `None`
/// when a port's value cannot be typed here (the leaf then goes through `run_leaf`).
fn typed_call(id: &str, given: &BTreeMap<&str, String>) -> Option<(Vec<String>, bool)> {
    let entry = catalog::node(id)?;
    // Every port's text, the catalog's default where the plan gives none.
    let mut texts: BTreeMap<&str, String> = BTreeMap::new();
    for port in entry.ports {
        let text = given
            .get(port.name)
            .cloned()
            .or_else(|| port.default.map(str::to_owned))?;
        texts.insert(port.name, text);
    }
    if given.keys().any(|port| !texts.contains_key(port)) {
        return None;
    }
    let text = |port: &str| texts.get(port).cloned();
    let arm = |port: &str| -> Option<String> {
        let value = text(port)?;
        Some(match Arm::parse(value.trim())? {
            Arm::X => "Arm::X".to_owned(),
            Arm::Y => "Arm::Y".to_owned(),
        })
    };
    let number = |port: &str| -> Option<String> {
        let value = text(port)?;
        let number = value.trim().parse::<f64>().ok().filter(|x| x.is_finite())?;
        Some(format!("{number:?}"))
    };
    let string = |port: &str| -> Option<String> { Some(format!("{:?}", text(port)?)) };
    let pose = |port: &str, var: &str| -> Option<String> {
        Some(format!(
            "let {var} = rt.resolve_pose(node, {port:?}, {:?})?;",
            text(port)?
        ))
    };
    let lines = match id {
        "DetectObject" => {
            let output = text("pose")?;
            let key = output
                .trim()
                .strip_prefix('{')
                .and_then(|rest| rest.strip_suffix('}'))?
                .to_owned();
            (
                vec![format!(
                    "rt.detect_object(node, {}, {key:?})",
                    string("object")?
                )],
                false,
            )
        }
        "AtPose" => {
            let a = arm("arm")?;
            let tolerance = number("tolerance_m")?;
            (
                vec![
                    pose("target", "target")?,
                    pose("offset", "offset")?,
                    format!("rt.at_pose(node, {a}, &target, &offset, {tolerance})"),
                ],
                true,
            )
        }
        "ExecuteTrajectory" => {
            let a = arm("arm")?;
            (
                vec![
                    pose("target", "target")?,
                    pose("offset", "offset")?,
                    format!("rt.execute_trajectory(node, {a}, &target, &offset)"),
                ],
                true,
            )
        }
        "ExecCoordinatedTrajectory" => {
            let (a, b, object) = (arm("arm_a")?, arm("arm_b")?, string("object")?);
            (
                vec![
                    pose("target", "target")?,
                    pose("relative", "relative")?,
                    format!(
                        "rt.exec_coordinated_trajectory(node, {a}, {b}, {object}, &target, &relative)"
                    ),
                ],
                true,
            )
        }
        "Grasp" => {
            let (a, object, force) = (arm("arm")?, string("object")?, number("force_n")?);
            (
                vec![format!("rt.grasp(node, {a}, {object}, {force})")],
                true,
            )
        }
        "Release" | "KeepGrasp" => {
            let (a, object) = (arm("arm")?, string("object")?);
            let method = if id == "Release" {
                "release"
            } else {
                "keep_grasp"
            };
            (vec![format!("rt.{method}(node, {a}, {object})")], true)
        }
        "ObjectAt" => {
            let (object, reference) = (string("object")?, string("reference")?);
            let tolerance = number("tolerance_m")?;
            (
                vec![
                    pose("relative", "relative")?,
                    format!("rt.object_at(node, {object}, {reference}, &relative, {tolerance})"),
                ],
                false,
            )
        }
        "MotionPattern" => {
            let (a, object) = (arm("arm")?, string("object")?);
            let (pattern, reference) = (string("pattern")?, string("reference")?);
            (
                vec![format!(
                    "rt.motion_pattern(node, {a}, {object}, {pattern}, {reference})"
                )],
                true,
            )
        }
        _ => return None,
    };
    Some(lines)
}

fn plan_rs(plan: &ValidPlan, options: &RustOptions) -> String {
    let trees = &plan.plan().trees;
    let mut used = Vec::new();
    let idents: BTreeMap<String, String> = trees
        .iter()
        .map(|tree| (tree.id.clone(), tree_ident(&tree.id, &mut used)))
        .collect();
    let mut writer = Writer {
        out: String::new(),
        indent: 0,
        labels: 0,
        idents,
        uses_arm: false,
    };
    let mut body = String::new();
    match trees.first().and_then(|main| writer.idents.get(&main.id).cloned()) {
        Some(main) => {
            let _ = write!(
                body,
                "/// Runs the plan: its main tree.\npub fn run(cx: &mut Cx) -> Tick {{\n    {main}(cx)\n}}\n"
            );
        }
        None => body.push_str(
            "/// Runs the plan, which has no tree.\npub fn run(_cx: &mut Cx) -> Tick {\n    Ok(Status::Success)\n}\n",
        ),
    }
    for tree in trees {
        let Some(ident) = writer.idents.get(&tree.id).cloned() else {
            continue;
        };
        writer.out.clear();
        writer.labels = 0;
        writer.indent = 1;
        writer.line(&format!("cx.enter({:?});", tree.id));
        writer.node(&tree.root);
        writer.line("cx.leave();");
        writer.line("Ok(status)");
        let _ = write!(
            body,
            "\n/// The subtree `{}`.\nfn {ident}(cx: &mut Cx) -> Tick {{\n{}}}\n",
            comment(&tree.id).replace('`', "'"),
            writer.out
        );
    }
    let arm = if writer.uses_arm { "Arm, " } else { "" };
    format!(
        "//! The plan's trees, compiled by Duet from {}: one function per subtree, control nodes as\n//! Rust control flow, every leaf a call of its runtime node method.\n//!\n//! Generated by `duet compile --emit rust`; do not edit, compile again.\n\nuse duet_stdlib::runtime::{{{arm}Status}};\n\nuse crate::support::{{Cx, Tick}};\n\n{body}",
        comment(&options.source)
    )
}
