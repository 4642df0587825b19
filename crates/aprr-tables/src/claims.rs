//! The relations the paper claims between rows (SPEC section 8, issue 19), each checked on our
//! runs with the paired bootstrap interval of the difference over the same episodes.

use aprr_perception::PerceptionMode;
use serde::Serialize;

/// The metric a claim compares.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ClaimMetric {
    /// Success rate.
    Sr,
    /// Pick-goal IoU coverage.
    Pic,
}

/// `better` beats `worse` (strictly, or at least matches it).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Claim {
    /// What the paper says, in words.
    pub text: &'static str,
    /// The row (key) and mode said to be better.
    pub better: (&'static str, PerceptionMode),
    /// The row and mode said to be worse.
    pub worse: (&'static str, PerceptionMode),
    /// The metric.
    pub metric: ClaimMetric,
    /// `>` (true) or `>=` (false).
    pub strict: bool,
    /// A check of ours on our own rows: standing in for a paper row we lack, or the paper's
    /// relation on another agent of ours (the last mile after FBE).
    pub ours: bool,
}

/// What our data says of a claim at 95%.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// `>`: the interval lies above 0; `>=`: it does not lie below 0.
    Supported,
    /// The interval lies below 0.
    Contradicted,
    /// `>` only: the interval holds 0.
    Inconclusive,
    /// A row it needs was not run.
    Unavailable,
}

/// The verdict on a claim from the paired interval [low, high] of better - worse.
pub fn verdict(strict: bool, low: f64, high: f64) -> Verdict {
    if high < 0.0 {
        Verdict::Contradicted
    } else if low > 0.0 || !strict {
        Verdict::Supported
    } else {
        Verdict::Inconclusive
    }
}

const GT: PerceptionMode = PerceptionMode::Gt;
const DET: PerceptionMode = PerceptionMode::SimDetector;

const fn claim(
    text: &'static str,
    better: (&'static str, PerceptionMode),
    worse: (&'static str, PerceptionMode),
    metric: ClaimMetric,
) -> Claim {
    Claim {
        text,
        better,
        worse,
        metric,
        strict: true,
        ours: false,
    }
}

use ClaimMetric::{Pic, Sr};

/// The paper's claims, in the order the tables discuss them.
pub const CLAIMS: &[Claim] = &[
    claim("APRR > Rule* (SR)", ("aprr", GT), ("rule", GT), Sr),
    claim("APRR > Rule* (SR)", ("aprr", DET), ("rule", DET), Sr),
    claim("Rule* > RL* (SR)", ("rule", GT), ("rl", GT), Sr),
    claim("Rule* > RL* (SR)", ("rule", DET), ("rl", DET), Sr),
    claim("Rule* > UniTeam (SR)", ("rule", DET), ("uniteam", DET), Sr),
    claim("Rule* > UniTeam (SR)", ("rule", GT), ("uniteam", GT), Sr),
    claim("PoLo > FBE (SR)", ("polo", GT), ("fbe", GT), Sr),
    claim("PoLo > FBE (SR)", ("polo", DET), ("fbe", DET), Sr),
    claim("L-M raises Rule*'s SR", ("rule-lm", GT), ("rule", GT), Sr),
    claim("L-M raises Rule*'s SR", ("rule-lm", DET), ("rule", DET), Sr),
    claim("L-M raises Rule*'s PIC", ("rule-lm", GT), ("rule", GT), Pic),
    claim(
        "L-M raises Rule*'s PIC",
        ("rule-lm", DET),
        ("rule", DET),
        Pic,
    ),
    claim("L-M raises RL*'s SR", ("rl-lm", GT), ("rl", GT), Sr),
    claim("L-M raises RL*'s SR", ("rl-lm", DET), ("rl", DET), Sr),
    claim("L-M raises RL*'s PIC", ("rl-lm", GT), ("rl", GT), Pic),
    claim("L-M raises RL*'s PIC", ("rl-lm", DET), ("rl", DET), Pic),
    Claim {
        ours: true,
        ..claim("L-M raises FBE's SR", ("fbe-lm", GT), ("fbe", GT), Sr)
    },
    Claim {
        ours: true,
        ..claim("L-M raises FBE's SR", ("fbe-lm", DET), ("fbe", DET), Sr)
    },
    Claim {
        ours: true,
        ..claim("L-M raises FBE's PIC", ("fbe-lm", GT), ("fbe", GT), Pic)
    },
    Claim {
        ours: true,
        ..claim("L-M raises FBE's PIC", ("fbe-lm", DET), ("fbe", DET), Pic)
    },
    claim("GT > detector (Rule*, SR)", ("rule", GT), ("rule", DET), Sr),
    claim("GT > detector (RL*, SR)", ("rl", GT), ("rl", DET), Sr),
    claim("GT > detector (APRR, SR)", ("aprr", GT), ("aprr", DET), Sr),
    Claim {
        strict: false,
        ..claim(
            "conf 0.5 >= 0.3 (APRR, SR)",
            ("aprr", DET),
            ("aprr-conf0.3", DET),
            Sr,
        )
    },
    Claim {
        strict: false,
        ours: true,
        ..claim(
            "conf 0.5 >= 0.3 (Rule*, SR)",
            ("rule", DET),
            ("rule-conf0.3", DET),
            Sr,
        )
    },
    claim(
        "alpha 15 > 30 (APRR, SR)",
        ("aprr", GT),
        ("aprr-alpha30", GT),
        Sr,
    ),
    Claim {
        ours: true,
        ..claim(
            "alpha 15 > 30 (Rule* + L-M, SR)",
            ("rule-lm", GT),
            ("rule-lm-alpha30", GT),
            Sr,
        )
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    /// `>` needs the interval above 0; `>=` fails only below 0; an interval below 0 contradicts
    /// either; every claim names rows of the catalogue in modes they are run in.
    #[test]
    fn verdicts_follow_the_interval_and_claims_name_real_rows() {
        assert_eq!(verdict(true, 0.01, 0.1), Verdict::Supported);
        assert_eq!(verdict(true, -0.01, 0.1), Verdict::Inconclusive);
        assert_eq!(verdict(false, -0.01, 0.1), Verdict::Supported);
        assert_eq!(verdict(true, -0.1, -0.01), Verdict::Contradicted);
        assert_eq!(verdict(false, -0.1, -0.01), Verdict::Contradicted);
        for c in CLAIMS {
            for (key, mode) in [c.better, c.worse] {
                let row = crate::row_by_key(key).unwrap_or_else(|| panic!("{key}"));
                assert!(row.modes.contains(&mode), "{} in {mode:?}", row.key);
            }
        }
    }
}
