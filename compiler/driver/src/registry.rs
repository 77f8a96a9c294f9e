//! The parameter registry: every tunable number of the pipeline, by stage, each declared once
//! (with `duet_stdlib::declare_parameters!`) beside the code that reads it.
//!
//! The manifest's `[analysis]` and `[runtime]` tables, the command line, the report's parameter table, the
//! evaluation's `--set` and the book all go through [`Parameters`]: a name the registry does
//! not list cannot be set, and a field the registry lists cannot be missed.

use duet_frontend::manifest::ManifestFile;
use duet_frontend::{Place, ReadError};
use duet_ir::Code;
use duet_passes::{AnalysisParams, ConditioningParams, PlanParams};
use duet_stdlib::parameters::Parameter;
use duet_stdlib::runtime::Config;

/// The pass a parameter tunes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Stage {
    /// Conditioning onto one clock (`duet_passes::condition`).
    Conditioning,
    /// Interaction detection (`duet_passes::detect_interactions`).
    Analysis,
    /// The passes after it: coordination, motion patterns, grasp retargeting.
    Coordination,
    /// The runtime that plans are simulated and run on.
    Runtime,
}

impl Stage {
    /// The stage's name, as the report's parameter table prints it.
    pub fn as_str(self) -> &'static str {
        match self {
            Stage::Conditioning => "conditioning",
            Stage::Analysis => "analysis",
            Stage::Coordination => "coordination",
            Stage::Runtime => "runtime",
        }
    }

    /// The manifest table that sets this stage's parameters: `analysis` for the compiler's,
    /// `runtime` for the runtime's.
    pub fn manifest_table(self) -> &'static str {
        match self {
            Stage::Conditioning | Stage::Analysis | Stage::Coordination => "analysis",
            Stage::Runtime => "runtime",
        }
    }

    /// The values this stage's parameters may take, as the manifest's error says it.
    /// Conditioning's and the runtime's sampling and speed scale must be positive (a zero
    /// window or time step would never end); every other one is a length, a time, a rate or
    /// an amount of information, ≥ 0.
    fn allows(self, name: &str, value: f64) -> Result<(), &'static str> {
        let positive = self == Stage::Conditioning || matches!(name, "sample_dt_s" | "speed_scale");
        if !value.is_finite() || value < 0.0 || (positive && value == 0.0) {
            return Err(if positive {
                "a positive number"
            } else {
                "a number ≥ 0"
            });
        }
        if name == "speed_scale" && value > 1.0 {
            return Err("a number in (0, 1]: a scale above 1 would plan beyond the Panda's limits");
        }
        Ok(())
    }
}

/// One parameter of the registry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entry {
    /// The stage it tunes.
    pub stage: Stage,
    /// Its name, unit, default and doc.
    pub parameter: Parameter,
}

/// The parameters of every stage in force for a session.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Parameters {
    /// Conditioning.
    pub conditioning: ConditioningParams,
    /// Interaction detection.
    pub analysis: AnalysisParams,
    /// Coordination, motion patterns and grasp retargeting.
    pub plan: PlanParams,
    /// The runtime: what the compiler assumes the arms do, and what the simulator does.
    pub runtime: Config,
}

impl Parameters {
    /// Every parameter, stage by stage in pipeline order, each stage's in declaration order.
    pub fn registry() -> Vec<Entry> {
        let stages = [
            (Stage::Conditioning, ConditioningParams::parameters()),
            (Stage::Analysis, AnalysisParams::parameters()),
            (Stage::Coordination, PlanParams::parameters()),
            (Stage::Runtime, Config::parameters()),
        ];
        stages
            .into_iter()
            .flat_map(|(stage, parameters)| {
                parameters
                    .into_iter()
                    .map(move |parameter| Entry { stage, parameter })
            })
            .collect()
    }

    /// The registry's entry for `name`.
    pub fn entry(name: &str) -> Option<Entry> {
        Parameters::registry()
            .into_iter()
            .find(|entry| entry.parameter.name == name)
    }

    /// Sets the parameter `name`; `false` when the registry has no such parameter.
    pub fn set(&mut self, name: &str, value: f64) -> bool {
        match Parameters::entry(name).map(|entry| entry.stage) {
            Some(Stage::Conditioning) => self.conditioning.set(name, value),
            Some(Stage::Analysis) => self.analysis.set(name, value),
            Some(Stage::Coordination) => self.plan.set(name, value),
            Some(Stage::Runtime) => self.runtime.set(name, value),
            None => false,
        }
    }

    /// The value of the parameter `name`; `None` when there is none or it is unset.
    pub fn get(&self, name: &str) -> Option<f64> {
        match Parameters::entry(name)?.stage {
            Stage::Conditioning => self.conditioning.get(name),
            Stage::Analysis => self.analysis.get(name),
            Stage::Coordination => self.plan.get(name),
            Stage::Runtime => self.runtime.get(name),
        }
    }

    /// The names the manifest's table `[table]` accepts, in registry order.
    pub fn manifest_names(table: &str) -> Vec<&'static str> {
        Parameters::registry()
            .into_iter()
            .filter(|entry| entry.stage.manifest_table() == table)
            .map(|entry| entry.parameter.name)
            .collect()
    }

    /// Applies the manifest's `[analysis]` and `[runtime]` tables: every value in its
    /// stage's range ([`Stage::allows`]), then every key known in its table, then set. A
    /// rejected manifest sets nothing.
    pub fn apply_manifest(&mut self, manifest: &ManifestFile) -> Result<(), ReadError> {
        let tables = [
            ("analysis", &manifest.manifest.analysis),
            ("runtime", &manifest.manifest.runtime),
        ];
        for (table, values) in tables {
            for (name, value) in &values.values {
                let value = *value.get_ref();
                let stage = Parameters::entry(name).map_or(Stage::Analysis, |entry| entry.stage);
                if Parameters::entry(name).is_some() && stage.manifest_table() != table {
                    return Err(manifest
                        .error_at(
                            &values.values[name].span(),
                            format!("'{name}' is not set in [{table}]"),
                        )
                        .or_code(Code::Manifest)
                        .expected(format!(
                            "it in [{}], the table of the {} parameters",
                            stage.manifest_table(),
                            stage.as_str()
                        )));
                }
                if let Err(expected) = stage.allows(name, value) {
                    return Err(ReadError::error(
                        Code::Manifest,
                        manifest.file.clone(),
                        Place::Key(format!("[{table}] {name}")),
                        format!("{value} is not allowed"),
                    )
                    .expected(expected));
                }
            }
            manifest
                .check_parameter_keys(table, values, &Parameters::manifest_names(table))
                .map_err(|error| error.or_code(Code::Manifest))?;
        }
        for (_, values) in tables {
            for (name, value) in &values.values {
                self.set(name, *value.get_ref());
            }
        }
        Ok(())
    }
}

impl Parameters {
    /// The book's chapter "Parameters": every parameter of the registry by stage, as
    /// `duet parameters` prints it.
    pub fn markdown() -> String {
        let mut text = String::from(
            "# Parameters\n\n\
             Every tunable number of Duet, as `duet parameters` prints it from the registry\n\
             (`compiler/driver/src/registry.rs`; each parameter is declared once, beside the pass\n\
             that reads it). The conditioning, analysis and coordination parameters can be set in\n\
             the manifest's `[analysis]` table, the runtime's in its `[runtime]` table (see \"The\n\
             scene manifest\"); the chapters on each stage give the measurements behind the\n\
             defaults.\n",
        );
        let registry = Parameters::registry();
        for stage in [
            Stage::Conditioning,
            Stage::Analysis,
            Stage::Coordination,
            Stage::Runtime,
        ] {
            text.push_str(&format!(
                "\n## {}\n\n| parameter | unit | default | meaning |\n|---|---|---|---|\n",
                stage.as_str()
            ));
            for entry in registry.iter().filter(|entry| entry.stage == stage) {
                let parameter = entry.parameter;
                text.push_str(&format!(
                    "| `{}` | {} | {} | {} |\n",
                    parameter.name,
                    parameter.unit,
                    parameter
                        .default
                        .map_or_else(|| "not set".to_owned(), |value| format!("`{value}`")),
                    parameter.description().replace('|', "\\|")
                ));
            }
        }
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_with_a_unit_is_listed_once_and_settable() {
        let registry = Parameters::registry();
        let mut names: Vec<&str> = registry.iter().map(|entry| entry.parameter.name).collect();
        let count = names.len();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), count, "a name is declared twice");
        let mut parameters = Parameters::default();
        for entry in &registry {
            let name = entry.parameter.name;
            assert!(!entry.parameter.unit.is_empty(), "{name} has no unit");
            assert!(
                !entry.parameter.description().is_empty(),
                "{name} has no doc"
            );
            assert_eq!(parameters.get(name), entry.parameter.default, "{name}");
            assert!(parameters.set(name, 1234.5), "{name} cannot be set");
            assert_eq!(parameters.get(name), Some(1234.5), "{name}");
        }
    }

    #[test]
    fn manifest_values_out_of_range_or_unknown_are_errors_at_their_key() {
        let manifest = |text: &str| duet_frontend::manifest::parse("s.toml", text).unwrap();
        let mut parameters = Parameters::default();
        let error = parameters
            .apply_manifest(&manifest("[analysis]\nmax_gap_s = -1\n"))
            .unwrap_err();
        assert_eq!(error.code, Code::Manifest);
        assert_eq!(
            error.to_string(),
            "s.toml: [analysis] max_gap_s: -1 is not allowed; expected a positive number"
        );
        let error = parameters
            .apply_manifest(&manifest("[analysis]\nwindow_s = -0.5\n"))
            .unwrap_err();
        assert_eq!(
            error.to_string(),
            "s.toml: [analysis] window_s: -0.5 is not allowed; expected a number ≥ 0"
        );
        let error = parameters
            .apply_manifest(&manifest("[analysis]\nwindow = 1.0\n"))
            .unwrap_err();
        assert_eq!(error.code, Code::Manifest);
        assert!(
            error.to_string().contains("did you mean 'window_s'?"),
            "{error}"
        );
        assert_eq!(
            parameters,
            Parameters::default(),
            "a rejected manifest sets nothing"
        );
        parameters
            .apply_manifest(&manifest("[analysis]\nwindow_s = 1.0\nclearance_m = 0.2\n"))
            .unwrap();
        assert_eq!(parameters.analysis.window_s, 1.0);
        assert_eq!(parameters.plan.grasps.clearance_m, 0.2);
    }

    #[test]
    fn the_runtime_table_sets_the_runtime_and_only_it() {
        let manifest = |text: &str| duet_frontend::manifest::parse("s.toml", text).unwrap();
        let mut parameters = Parameters::default();
        parameters
            .apply_manifest(&manifest(
                "[runtime]\nspeed_scale = 0.25\nmin_arm_distance_m = 0.08\n",
            ))
            .unwrap();
        assert_eq!(parameters.runtime.speed_scale, 0.25);
        assert_eq!(parameters.runtime.min_arm_distance_m, 0.08);

        let mut parameters = Parameters::default();
        let error = parameters
            .apply_manifest(&manifest("[runtime]\nspeed_scale = 2\n"))
            .unwrap_err();
        assert_eq!(error.code, Code::Manifest);
        assert!(error.to_string().contains("(0, 1]"), "{error}");
        let error = parameters
            .apply_manifest(&manifest("[runtime]\nsample_dt_s = 0\n"))
            .unwrap_err();
        assert!(error.to_string().contains("a positive number"), "{error}");
        let error = parameters
            .apply_manifest(&manifest("\n[analysis]\nspeed_scale = 0.5\n"))
            .unwrap_err();
        assert_eq!(
            error.to_string(),
            "s.toml:3: 'speed_scale' is not set in [analysis]; expected it in [runtime], the table of the runtime parameters"
        );
        let error = parameters
            .apply_manifest(&manifest("[runtime]\nwindow_s = 0.5\n"))
            .unwrap_err();
        assert!(error.to_string().contains("[analysis]"), "{error}");
        let error = parameters
            .apply_manifest(&manifest("[runtime]\nspeed = 0.5\n"))
            .unwrap_err();
        assert!(
            error
                .to_string()
                .contains("unknown key 'speed' in [runtime]")
                && error.to_string().contains("did you mean 'speed_scale'?"),
            "{error}"
        );
        assert_eq!(parameters, Parameters::default());
    }

    #[test]
    fn the_registry_covers_every_stage() {
        let registry = Parameters::registry();
        for (stage, name) in [
            (Stage::Conditioning, "max_gap_s"),
            (Stage::Analysis, "window_s"),
            (Stage::Coordination, "min_unit_s"),
            (Stage::Coordination, "clearance_m"),
            (Stage::Runtime, "min_arm_distance_m"),
        ] {
            assert!(
                registry
                    .iter()
                    .any(|entry| entry.stage == stage && entry.parameter.name == name),
                "{name} is not a {} parameter",
                stage.as_str()
            );
        }
        assert_eq!(
            Parameters::entry("rate_hz").map(|entry| entry.parameter.default),
            Some(None)
        );
        assert!(!Parameters::manifest_names("analysis").contains(&"min_arm_distance_m"));
        assert!(Parameters::manifest_names("runtime").contains(&"min_arm_distance_m"));
        assert!(!Parameters::default().set("no_such_parameter", 1.0));
    }
}
