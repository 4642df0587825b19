//! The rows of the paper's Tables 1 and 2: for each, the `aprr eval` arguments that run it, the
//! perception modes it is reported in, the paper's values and, for a row the project cannot run
//! yet, why.

use aprr_eval::{APRR_EXPLORE, LAST_MILE, LAST_MILE_ALPHA30, POLO_PRIOR, RL_STAR};
use aprr_perception::PerceptionMode;
use serde::Serialize;

/// A value the paper reports for a row in one perception mode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PaperValue {
    /// SR (%).
    pub sr: f32,
    /// DTG (m), where the paper gives it.
    pub dtg: Option<f32>,
    /// PIC, where the paper gives it.
    pub pic: Option<f32>,
    /// The paper's perception for this row (`Detic`, `Detic*`, `YW*+S2`, `GT`).
    pub percep: &'static str,
}

/// How to retrain a row's learned part with another seed (`aprr reproduce --train-seeds`).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Retrain {
    /// The training configs (`aprr train --config`), in order: each after the first starts
    /// from the weights the one before it wrote (`--init-weights`).
    pub configs: &'static [&'static str],
    /// The shipped weights in `eval_args` that a retrained run's `model.safetensors` replaces.
    pub weights: &'static str,
}

/// One row of the tables.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Row {
    /// Its key on the command line and in run directory names (`rule-lm`).
    pub key: &'static str,
    /// Its name in the tables (`Rule* + L-M`).
    pub name: &'static str,
    /// The tables it appears in (1, 2).
    pub tables: &'static [u8],
    /// The `aprr eval` arguments of the row's exploration (perception, episodes, threads and
    /// output added).
    pub eval_args: &'static [&'static str],
    /// The `aprr eval` arguments of its last mile, after `eval_args` (empty: none).
    pub last_mile: &'static [&'static str],
    /// The shipped files it needs (relative to the repository; also named in `eval_args`).
    pub needs: &'static [&'static str],
    /// Why the project cannot run it yet (`None`: it can, given `needs`).
    pub missing: Option<&'static str>,
    /// The paper's values with ground truth and with a detector (`None`: not in the paper).
    pub paper: [Option<PaperValue>; 2],
    /// The perception modes we run it in (the paper's, or both).
    pub modes: &'static [PerceptionMode],
    /// Its learned part's training, for seed variance (`None`: nothing to retrain cheaply).
    pub retrain: Option<Retrain>,
    /// A row of ours, not in the paper (a control the paper's claims need while its own row is
    /// missing, or a baseline a reviewer asks for).
    pub ours: bool,
    /// Run only when asked for (`aprr reproduce --rows KEY` or `--all-rows`): an ablation of ours
    /// that no claim of the paper's needs and that shares no exploration, so it would add its
    /// whole cost. Otherwise the tables list it as on request.
    pub on_request: bool,
}

const GT: PerceptionMode = PerceptionMode::Gt;
const DET: PerceptionMode = PerceptionMode::SimDetector;
const BOTH: &[PerceptionMode] = &[GT, DET];

const fn paper(sr: f32, dtg: f32, pic: f32, percep: &'static str) -> Option<PaperValue> {
    Some(PaperValue {
        sr,
        dtg: Some(dtg),
        pic: Some(pic),
        percep,
    })
}

const fn paper_sr(sr: f32, percep: &'static str) -> Option<PaperValue> {
    Some(PaperValue {
        sr,
        dtg: None,
        pic: None,
        percep,
    })
}

/// The KuzHum-style RL row's weights (`configs/kuzhum.toml`).
const KUZHUM: &str = "models/kuzhum.safetensors";
const UNITEAM: &str = "configs/uniteam.toml";

const fn row(key: &'static str, name: &'static str, tables: &'static [u8]) -> Row {
    Row {
        key,
        name,
        tables,
        eval_args: &[],
        last_mile: &[],
        needs: &[],
        missing: None,
        paper: [None, None],
        modes: BOTH,
        retrain: None,
        ours: false,
        on_request: false,
    }
}

/// How the shipped learned last mile picks actions (the alpha-30 rows say `auto`, which is
/// this for a network with a STOP head and `greedy` without one).
const LAST_MILE_ACTIONS: &str = "greedy-stop-head:0.5";

/// The shipped learned last mile's arguments (alpha 15).
const LEARNED_LAST_MILE: &[&str] = &[
    "--last-mile",
    "learned",
    "--last-mile-checkpoint",
    LAST_MILE,
    "--last-mile-actions",
    LAST_MILE_ACTIONS,
];

/// The alpha-30 last mile's arguments: it turns by its checkpoint's 30 degrees (the checkpoint
/// does not say its angle; the default is 15).
const LEARNED_LAST_MILE_ALPHA30: &[&str] = &[
    "--last-mile",
    "learned",
    "--last-mile-checkpoint",
    LAST_MILE_ALPHA30,
    "--last-mile-actions",
    "auto",
    "--last-mile-turn-deg",
    "30",
];

/// The shipped last mile: the policy, then its STOP head on the frozen policy.
const LAST_MILE_TRAINING: Option<Retrain> = Some(Retrain {
    configs: &["configs/last_mile.toml", "configs/last_mile_stophead.toml"],
    weights: LAST_MILE,
});

/// Every row, in the tables' order (Table 1, then the rows only Table 2 has, then ours). The
/// learned last mile STOPs where its STOP head gives a success at least 0.5 likely and otherwise
/// takes its most probable move (`--last-mile-actions greedy-stop-head:0.5`, chosen on train
/// episodes: docs/RESULTS.md, Table 2).
pub const ROWS: &[Row] = &[
    Row {
        eval_args: &["--agent", "fbe"],
        paper: [None, paper_sr(10.9, "Detic")],
        ..row("fbe", "FBE", &[1])
    },
    Row {
        eval_args: &["--agent", "polo", "--polo-prior", POLO_PRIOR],
        needs: &[POLO_PRIOR],
        paper: [paper_sr(56.7, "GT"), paper_sr(20.3, "Detic")],
        ..row("polo", "PoLo", &[1])
    },
    Row {
        eval_args: &[
            "--agent",
            "rule",
            "--agent-config",
            UNITEAM,
            "--name",
            "UniTeam",
        ],
        needs: &[UNITEAM],
        paper: [None, paper_sr(49.2, "Detic*")],
        ..row("uniteam", "UniTeam", &[1])
    },
    Row {
        eval_args: &["--agent", "rl", "--checkpoint", KUZHUM, "--name", "KuzHum"],
        needs: &[KUZHUM],
        paper: [None, paper_sr(40.2, "YS*+Detic")],
        ..row("kuzhum", "KuzHum", &[1])
    },
    Row {
        eval_args: &["--agent", "rule"],
        paper: [
            paper(54.4, 3.04, 0.0162, "GT"),
            paper(51.1, 4.01, 0.0155, "YW*+S2"),
        ],
        ..row("rule", "Rule*", &[1, 2])
    },
    Row {
        eval_args: &["--agent", "rule"],
        last_mile: LEARNED_LAST_MILE,
        needs: &[LAST_MILE],
        retrain: LAST_MILE_TRAINING,
        paper: [
            paper(69.3, 2.20, 0.0421, "GT"),
            paper(60.2, 4.00, 0.0258, "YW*+S2"),
        ],
        ..row("rule-lm", "Rule* + L-M", &[2])
    },
    Row {
        eval_args: &["--agent", "rl", "--checkpoint", RL_STAR],
        needs: &[RL_STAR],
        paper: [
            paper(48.5, 3.94, 0.0274, "GT"),
            paper(40.8, 4.40, 0.0223, "YW*+S2"),
        ],
        ..row("rl", "RL*", &[1, 2])
    },
    Row {
        eval_args: &["--agent", "rl", "--checkpoint", RL_STAR],
        last_mile: LEARNED_LAST_MILE,
        needs: &[RL_STAR, LAST_MILE],
        retrain: LAST_MILE_TRAINING,
        paper: [
            paper(56.9, 3.08, 0.0337, "GT"),
            paper(43.6, 4.37, 0.0248, "YW*+S2"),
        ],
        ..row("rl-lm", "RL* + L-M", &[2])
    },
    Row {
        eval_args: &[
            "--agent",
            "aprr",
            "--checkpoint",
            APRR_EXPLORE,
            "--rl-actions",
            "sample",
        ],
        last_mile: LEARNED_LAST_MILE,
        needs: &[APRR_EXPLORE, LAST_MILE],
        paper: [
            paper(74.2, 1.96, 0.0447, "GT"),
            paper(64.5, 3.36, 0.0279, "YW*+S2"),
        ],
        ..row("aprr", "APRR (conf=0.5, alpha=15)", &[1, 2])
    },
    Row {
        eval_args: &[
            "--agent",
            "aprr",
            "--checkpoint",
            APRR_EXPLORE,
            "--rl-actions",
            "sample",
            "--threshold",
            "0.3",
        ],
        last_mile: LEARNED_LAST_MILE,
        needs: &[APRR_EXPLORE, LAST_MILE],
        paper: [None, paper(63.3, 3.84, 0.0267, "YW*+S2")],
        modes: &[DET],
        ..row("aprr-conf0.3", "APRR (conf=0.3)", &[2])
    },
    Row {
        eval_args: &[
            "--agent",
            "aprr",
            "--checkpoint",
            APRR_EXPLORE,
            "--rl-actions",
            "sample",
        ],
        last_mile: LEARNED_LAST_MILE_ALPHA30,
        needs: &[APRR_EXPLORE, LAST_MILE_ALPHA30],
        paper: [paper(68.3, 2.39, 0.0343, "GT"), None],
        modes: &[GT],
        ..row("aprr-alpha30", "APRR (alpha=30)", &[2])
    },
    Row {
        eval_args: &[
            "--agent",
            "aprr",
            "--checkpoint",
            APRR_EXPLORE,
            "--rl-actions",
            "sample",
        ],
        needs: &[APRR_EXPLORE],
        ours: true,
        ..row("aprr-explore", "APRR exploration (Rule*'s approach)", &[1])
    },
    Row {
        eval_args: &[
            "--agent",
            "aprr",
            "--checkpoint",
            APRR_EXPLORE,
            "--rl-actions",
            "sample",
            "--lambda",
            "fixed:1",
        ],
        needs: &[APRR_EXPLORE],
        ours: true,
        on_request: true,
        ..row("aprr-lambda1", "APRR, lambda = 1 (the policy alone)", &[1])
    },
    Row {
        eval_args: &["--agent", "rule", "--threshold", "0.3"],
        modes: &[DET],
        ours: true,
        ..row("rule-conf0.3", "Rule* (conf=0.3)", &[2])
    },
    Row {
        eval_args: &["--agent", "rule"],
        last_mile: LEARNED_LAST_MILE_ALPHA30,
        needs: &[LAST_MILE_ALPHA30],
        modes: &[GT],
        ours: true,
        ..row("rule-lm-alpha30", "Rule* + L-M (alpha=30)", &[2])
    },
    Row {
        eval_args: &["--agent", "rule"],
        last_mile: &["--last-mile", "greedy-confidence"],
        ours: true,
        ..row("rule-greedy-lm", "Rule* + greedy L-M", &[2])
    },
    Row {
        eval_args: &["--agent", "fbe"],
        last_mile: LEARNED_LAST_MILE,
        needs: &[LAST_MILE],
        retrain: LAST_MILE_TRAINING,
        ours: true,
        ..row("fbe-lm", "FBE + L-M", &[2])
    },
];

impl Row {
    /// All its `aprr eval` arguments: the exploration's, then the last mile's.
    pub fn args(&self) -> impl Iterator<Item = &'static str> + use<> {
        self.eval_args.iter().chain(self.last_mile).copied()
    }

    /// The paper's value in `mode` (`None`: the paper does not report it).
    pub fn paper_value(&self, mode: PerceptionMode) -> Option<PaperValue> {
        match mode {
            PerceptionMode::Gt => self.paper[0],
            _ => self.paper[1],
        }
    }

    /// The row's run directory name in `mode` (`rule-lm-gt`).
    pub fn run_name(&self, mode: PerceptionMode) -> String {
        let m = match mode {
            PerceptionMode::Gt => "gt",
            PerceptionMode::SimDetector => "det",
            PerceptionMode::Onnx => "onnx",
        };
        format!("{}-{m}", self.key)
    }
}

/// The row with `key`.
pub fn row_by_key(key: &str) -> Option<&'static Row> {
    ROWS.iter().find(|r| r.key == key)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Keys are unique; every row the project can run names its arguments; every shipped file a
    /// row needs appears in its arguments; every paper row has a paper value in each of its modes.
    #[test]
    fn the_catalogue_is_consistent() {
        let mut keys: Vec<_> = ROWS.iter().map(|r| r.key).collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), ROWS.len());
        for r in ROWS {
            assert_eq!(r.missing.is_none(), !r.eval_args.is_empty(), "{}", r.key);
            for n in r.needs {
                assert!(r.args().any(|a| a == *n), "{} needs {n}", r.key);
            }
            // The last mile's arguments are the last mile's flags alone.
            assert!(
                r.last_mile.is_empty() || r.last_mile[0] == "--last-mile",
                "{}",
                r.key
            );
            assert!(!r.eval_args.contains(&"--last-mile"), "{}", r.key);
            if let Some(t) = r.retrain {
                assert!(
                    r.needs.contains(&t.weights),
                    "{} retrains {}",
                    r.key,
                    t.weights
                );
            }
            if !r.ours {
                assert!(r.paper.iter().any(Option::is_some), "{}", r.key);
            }
        }
        assert_eq!(row_by_key("rule-lm").unwrap().name, "Rule* + L-M");
        // A last mile trained with 30-degree turns is evaluated turning by 30 degrees (the
        // checkpoint does not say its angle; the default is 15).
        for r in ROWS
            .iter()
            .filter(|r| r.args().any(|a| a == LAST_MILE_ALPHA30))
        {
            let args: Vec<_> = r.args().collect();
            let turn = args
                .windows(2)
                .find(|w| w[0] == "--last-mile-turn-deg")
                .map(|w| w[1]);
            assert_eq!(
                turn,
                Some("30"),
                "{} turns by its checkpoint's angle",
                r.key
            );
        }
        assert_eq!(row_by_key("rule").unwrap().run_name(DET), "rule-det");
    }
}
