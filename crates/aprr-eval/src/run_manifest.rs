//! A run's identity (`run.json`): what was evaluated, with what and by which binary. A resume
//! into a directory whose manifest differs is refused, naming the fields that differ, so one
//! directory never mixes results of two agents, splits or configs.

use crate::error::{EvalError, EvalResult};
use crate::evaluation::EvalConfig;
use aprr_agent::{AgentKind, LastMileKind, RuleConfig};
use aprr_perception::PerceptionMode;
use aprr_run_dir::{sha256_file, sha256_hex};
use aprr_sim::APPEARANCE_VERSION;
use aprr_sim_perception::SIM_DETECTOR_VERSION;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Version of the manifest layout.
pub const RUN_MANIFEST_VERSION: u32 = 1;

/// The manifest of an evaluation run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunManifest {
    /// Layout version ([`RUN_MANIFEST_VERSION`]).
    pub format_version: u32,
    /// The agent (`fbe`, `rule`, `rl`).
    pub agent: String,
    /// The perception mode.
    pub perception: String,
    /// The split.
    pub split: String,
    /// Where the episodes come from (`val`, `train from seed S`, or an episode file and its
    /// SHA-256); a run may later evaluate more or fewer of them.
    pub episode_source: String,
    /// Step limit of an episode.
    pub max_steps: u32,
    /// The resolved simulator config.
    pub sim_config: Value,
    /// SHA-256 of `sim_config` (its JSON).
    pub sim_config_sha256: String,
    /// The resolved Rule* / FBE config (`null` for RL*).
    pub agent_config: Value,
    /// SHA-256 of `agent_config`.
    pub agent_config_sha256: String,
    /// The simulated detector's resolved config (`null` in the other modes).
    pub detector_config: Value,
    /// SHA-256 of `detector_config`.
    pub detector_config_sha256: String,
    /// The detector's confidence threshold (`sim-detector`).
    pub threshold: Option<f32>,
    /// Version of the simulated detector's model (`sim-detector` only; absent in runs written
    /// before it was recorded, which were version 1).
    #[serde(default)]
    pub sim_detector_version: Option<u32>,
    /// Version of the homes' appearance, which only image detectors see (`onnx` only; absent in
    /// runs written before it was recorded).
    #[serde(default)]
    pub appearance_version: Option<u32>,
    /// The RL checkpoint and its SHA-256 (RL* only).
    pub checkpoint: Option<(String, String)>,
    /// RL*'s action selection.
    pub rl_actions: Option<String>,
    /// The ONNX model and class files with their SHA-256 (`onnx` only).
    pub onnx_model: Option<Vec<(String, String)>>,
    /// The last mile (`greedy-confidence`, `learned`; absent without one, and in runs written
    /// before it existed).
    #[serde(default)]
    pub last_mile: Option<String>,
    /// Its resolved parameters (turn angle, step budget, and the kind's own: the greedy one's
    /// config, the learned one's checkpoint with its SHA-256 and action selection).
    #[serde(default)]
    pub last_mile_config: Value,
    /// PoLo's prior file and its SHA-256 (PoLo only; absent in runs written before it existed).
    #[serde(default)]
    pub polo_prior: Option<(String, String)>,
    /// APRR's lambda (`learned`, or fixed for an ablation; absent for the other agents).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lambda: Option<String>,
    /// The action seed of a replicate (RL*, APRR; absent for seed 0, the default, and in runs
    /// written before it existed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub action_seed: Option<u64>,
    /// The binary that wrote the run (`aprr 0.1.0, git <commit>`); recorded, not compared.
    pub binary: String,
}

/// Fields recorded but not part of a run's identity.
const NOT_COMPARED: [&str; 1] = ["binary"];

fn hashed(v: &Value) -> String {
    sha256_hex(v.to_string().as_bytes())
}

fn json<T: Serialize>(t: &T) -> Value {
    serde_json::to_value(t).expect("configs serialise")
}

impl RunManifest {
    /// The manifest of `config` evaluated on `split` episodes from `episode_source`.
    pub fn of(
        config: &EvalConfig,
        split: &str,
        agent_config: Option<&RuleConfig>,
    ) -> EvalResult<Self> {
        let sim_config = json(&config.sim);
        let agent_config = agent_config.map_or(Value::Null, json);
        let sim_detector = config.perception.mode == PerceptionMode::SimDetector;
        let detector_config = if sim_detector {
            json(&config.perception.sim_detector)
        } else {
            Value::Null
        };
        let rl = matches!(config.agent, AgentKind::Rl | AgentKind::Aprr);
        let checkpoint = if rl {
            let hash =
                sha256_file(&config.checkpoint).map_err(|e| EvalError::Invalid(e.to_string()))?;
            Some((config.checkpoint.display().to_string(), hash))
        } else {
            None
        };
        let polo_prior = if config.agent == AgentKind::Polo {
            let hash =
                sha256_file(&config.polo_prior).map_err(|e| EvalError::Invalid(e.to_string()))?;
            Some((config.polo_prior.display().to_string(), hash))
        } else {
            None
        };
        let onnx_model = match (&config.perception.onnx_model, config.perception.mode) {
            (Some((model, classes, _)), PerceptionMode::Onnx) => Some(
                [model, classes]
                    .iter()
                    .map(|p| {
                        let h = sha256_file(p).map_err(|e| EvalError::Invalid(e.to_string()))?;
                        Ok((p.display().to_string(), h))
                    })
                    .collect::<EvalResult<Vec<_>>>()?,
            ),
            _ => None,
        };
        Ok(Self {
            format_version: RUN_MANIFEST_VERSION,
            agent: match &config.external {
                Some(e) => format!("external:{}", e.name),
                None => config.agent.name().into(),
            },
            perception: config.perception.mode.name().into(),
            split: split.into(),
            episode_source: config.episode_source.clone(),
            max_steps: config.sim.episode.max_steps,
            sim_config_sha256: hashed(&sim_config),
            sim_config,
            agent_config_sha256: hashed(&agent_config),
            agent_config,
            detector_config_sha256: hashed(&detector_config),
            detector_config,
            threshold: sim_detector.then_some(config.perception.sim_detector.threshold),
            sim_detector_version: sim_detector.then_some(SIM_DETECTOR_VERSION),
            appearance_version: (config.perception.mode == PerceptionMode::Onnx)
                .then_some(APPEARANCE_VERSION),
            checkpoint,
            rl_actions: rl.then(|| format!("{:?}", config.rl_actions)),
            onnx_model,
            polo_prior,
            last_mile: (config.last_mile != LastMileKind::None)
                .then(|| config.last_mile.name().to_string()),
            last_mile_config: match config.last_mile {
                LastMileKind::None => Value::Null,
                LastMileKind::GreedyConfidence => {
                    serde_json::json!({"last_mile": json(&config.last_mile_config), "greedy": json(&config.greedy)})
                }
                LastMileKind::Learned => {
                    let hash = sha256_file(&config.last_mile_checkpoint)
                        .map_err(|e| EvalError::Invalid(e.to_string()))?;
                    serde_json::json!({
                        "last_mile": json(&config.last_mile_config),
                        "checkpoint": [config.last_mile_checkpoint.display().to_string(), hash],
                        "actions": format!("{:?}", config.last_mile_actions),
                    })
                }
            },
            lambda: (config.agent == AgentKind::Aprr).then(|| match config.lambda {
                aprr_policy::LambdaMode::Learned => "learned".to_string(),
                aprr_policy::LambdaMode::Fixed(v) => format!("fixed:{v}"),
                aprr_policy::LambdaMode::VisitSwitch(k) => format!("visits:{k}"),
            }),
            action_seed: (config.action_seed != 0).then_some(config.action_seed),
            binary: config.binary.clone(),
        })
    }

    /// The fields (top-level, and inside the configs as `config.field`) where `other` differs,
    /// `binary` aside.
    pub fn differences(&self, other: &Self) -> Vec<String> {
        let (a, b) = (json(self), json(other));
        let (Value::Object(a), Value::Object(b)) = (a, b) else {
            return vec!["manifest".into()];
        };
        let mut out = Vec::new();
        // Every key of either: a field one of them leaves out (`lambda`, `action_seed`) reads
        // as null.
        let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
        for key in keys {
            if NOT_COMPARED.contains(&key.as_str()) || key.ends_with("_sha256") {
                continue;
            }
            let va = a.get(key).unwrap_or(&Value::Null);
            let vb = b.get(key).unwrap_or(&Value::Null);
            if va == vb {
                continue;
            }
            match (va, vb) {
                (Value::Object(x), Value::Object(y)) => {
                    for leaf in differing_leaves(x, y, key) {
                        out.push(leaf);
                    }
                }
                _ => out.push(format!("{key} ({} vs {})", short(va), short(vb))),
            }
        }
        out
    }
}

/// `v` as JSON text with every number that is exactly an f32 written as that f32.
fn as_f32_text(v: &Value) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(x) if n.is_f64() && (x as f32) as f64 == x => format!("{}", x as f32),
            _ => n.to_string(),
        },
        Value::Array(a) => {
            let items: Vec<String> = a.iter().map(as_f32_text).collect();
            format!("[{}]", items.join(","))
        }
        Value::Object(o) => {
            let items: Vec<String> = o
                .iter()
                .map(|(k, x)| format!("{}:{}", Value::String(k.clone()), as_f32_text(x)))
                .collect();
            format!("{{{}}}", items.join(","))
        }
        other => other.to_string(),
    }
}

/// The dotted paths of the leaves where two JSON objects differ.
fn differing_leaves(
    a: &serde_json::Map<String, Value>,
    b: &serde_json::Map<String, Value>,
    prefix: &str,
) -> Vec<String> {
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    let mut out = Vec::new();
    for k in keys {
        let (x, y) = (
            a.get(k).unwrap_or(&Value::Null),
            b.get(k).unwrap_or(&Value::Null),
        );
        let path = format!("{prefix}.{k}");
        match (x, y) {
            _ if x == y => {}
            (Value::Object(x), Value::Object(y)) => out.extend(differing_leaves(x, y, &path)),
            _ => out.push(format!("{path} ({} vs {})", short(x), short(y))),
        }
    }
    out
}

/// `v` for a message: numbers that are f32 values (configs hold f32) in their shortest f32 form
/// (0.3, not 0.30000001192092896), cut at 60 characters.
fn short(v: &Value) -> String {
    let s = as_f32_text(v);
    if s.chars().count() > 60 {
        format!("{}...", s.chars().take(57).collect::<String>())
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_show_f32_config_values_in_their_short_form() {
        let v = serde_json::json!({"a": 0.3f32, "b": [1, 2.5f32, 0.1f64], "c": "x"});
        assert_eq!(short(&v), r#"{"a":0.3,"b":[1,2.5,0.1],"c":"x"}"#);
    }

    #[test]
    fn configs_read_back_from_json_compare_equal() {
        // serde_json's default float parsing is not exact (0.12f32 came back one ulp off, and a
        // resume was refused); the workspace enables `float_roundtrip`.
        let v = json(&aprr_sim_perception::SimDetectorConfig::default());
        let back: Value = serde_json::from_str(&v.to_string()).unwrap();
        assert_eq!(v, back);
    }

    #[test]
    fn long_values_are_cut() {
        let long = serde_json::json!({"k": "y".repeat(80)});
        assert!(short(&long).ends_with("...") && short(&long).chars().count() == 60);
    }
}
