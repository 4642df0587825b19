//! `tables.md`: the paper's layout with our value, its 95% interval and the paper's value side by
//! side, then the paired differences to Rule*, the paper's claims and the commands of every row.

use crate::claims::{ClaimMetric, Verdict};
use crate::tables::{Entry, Tables};
use aprr_eval::{MeanInterval, PairedDifference};
use std::fmt::Write;

/// The perception modes in the paper's order (detector rows first).
const MODES: [&str; 2] = ["sim-detector", "gt"];

fn ci(m: MeanInterval, digits: usize) -> String {
    format!("{:.d$} [{:.d$}, {:.d$}]", m.mean, m.low, m.high, d = digits)
}

fn diff(d: PairedDifference, digits: usize) -> String {
    format!(
        "{:+.d$} [{:+.d$}, {:+.d$}]",
        d.difference,
        d.low,
        d.high,
        d = digits
    )
}

/// A p-value: three decimals, or two significant digits below 0.001.
fn pval(p: f64) -> String {
    if p >= 0.001 {
        format!("{p:.3}")
    } else {
        format!("{p:.1e}")
    }
}

fn opt(v: Option<f32>, digits: usize) -> String {
    v.map_or("/".into(), |x| format!("{x:.digits$}"))
}

fn percep(e: &Entry) -> String {
    let ours = if e.perception == "gt" {
        "GT"
    } else {
        "sim-det"
    };
    match e.paper {
        Some(p) if p.percep != "GT" => format!("{ours} ({})", p.percep),
        _ => ours.to_string(),
    }
}

fn method(e: &Entry) -> String {
    if e.ours {
        format!("{} (ours)", e.name)
    } else {
        e.name.to_string()
    }
}

fn entries(t: &Tables, table: u8) -> Vec<&Entry> {
    MODES
        .iter()
        .flat_map(|m| {
            t.entries
                .iter()
                .filter(move |e| e.perception == *m && e.tables.contains(&table))
        })
        .collect()
}

fn main_table(s: &mut String, t: &Tables, table: u8) {
    let _ = writeln!(s, "## Table {table}\n");
    s.push_str(
        "| Method | Percep | SR (%) | paper | Oriented SR (%) | DTG (m) | paper | DTG-geo (m) | PIC | paper | SPL | Steps | Collisions |\n",
    );
    s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for e in entries(t, table) {
        let p = e.paper;
        let (psr, pdtg, ppic) = (
            opt(p.map(|p| p.sr), 1),
            opt(p.and_then(|p| p.dtg), 2),
            opt(p.and_then(|p| p.pic), 4),
        );
        let _ = match (&e.metrics, &e.unavailable) {
            (Some(m), _) => writeln!(
                s,
                "| {} | {} | {} | {psr} | {} | {} | {pdtg} | {} | {} | {ppic} | {} | {} | {} |",
                method(e),
                percep(e),
                ci(m.sr, 1),
                ci(m.oriented_sr, 1),
                ci(m.dtg, 2),
                ci(m.dtg_geo, 2),
                ci(m.pic, 4),
                ci(m.spl, 3),
                ci(m.steps, 0),
                ci(m.collisions, 1),
            ),
            (None, why) => writeln!(
                s,
                "| {} | {} | not available: {} | {psr} | | | {pdtg} | | | {ppic} | | | |",
                method(e),
                percep(e),
                why.as_deref().unwrap_or("not run"),
            ),
        };
    }
    s.push('\n');
}

fn differences(s: &mut String, t: &Tables) {
    s.push_str("## Differences to Rule* on the same episodes\n\n");
    s.push_str("| Method | Percep | Episodes | SR - Rule* (points) | PIC - Rule* | only Rule* / only this | McNemar p |\n");
    s.push_str("|---|---|---|---|---|---|---|\n");
    for m in MODES {
        for e in t.entries.iter().filter(|e| e.perception == m) {
            if let Some(p) = &e.vs_rule {
                let _ = writeln!(
                    s,
                    "| {} | {} | {} | {} | {} | {} / {} | {} |",
                    method(e),
                    percep(e),
                    p.episodes,
                    diff(p.sr, 2),
                    diff(p.pic, 4),
                    p.mcnemar.only_a,
                    p.mcnemar.only_b,
                    pval(p.mcnemar.p_value)
                );
            }
        }
    }
    s.push('\n');
}

fn claims(s: &mut String, t: &Tables) {
    s.push_str("## The paper's claims, checked at 95%\n\n");
    s.push_str("`>` holds when the paired interval of better - worse lies above 0, `>=` unless it lies below 0.\n\n");
    s.push_str("| Claim | Percep | Difference (paired 95%) | McNemar p | Verdict |\n|---|---|---|---|---|\n");
    for c in &t.claims {
        let text = if c.claim.ours {
            format!("{} (ours)", c.claim.text)
        } else {
            c.claim.text.to_string()
        };
        let percep = if c.claim.better.1 != c.claim.worse.1 {
            "GT vs sim-det"
        } else if c.perception == "gt" {
            "GT"
        } else {
            "sim-det"
        };
        let (d, p) = match &c.paired {
            Some(p) => {
                // McNemar tests success: it says nothing of a PIC claim.
                match c.claim.metric {
                    ClaimMetric::Sr => (diff(p.sr, 2), pval(p.mcnemar.p_value)),
                    ClaimMetric::Pic => (diff(p.pic, 4), "/".into()),
                }
            }
            None => ("/".into(), "/".into()),
        };
        let v = match c.verdict {
            Verdict::Supported => "supported",
            Verdict::Contradicted => "**contradicted**",
            Verdict::Inconclusive => "inconclusive",
            Verdict::Unavailable => "not available",
        };
        let _ = writeln!(s, "| {text} | {percep} | {d} | {p} | {v} |");
    }
    s.push('\n');
}

fn seeds(s: &mut String, t: &Tables) {
    if t.seeds.is_empty() {
        return;
    }
    s.push_str("## Training-seed variance\n\n");
    s.push_str("The learned part of each row retrained with each seed (`--train-seeds`), then evaluated on the same episodes.\n\n");
    s.push_str("| Method | Percep | Seeds | SR per seed (%) | Mean | SD across seeds | Half-width across episodes (mean) | Training wall (s, per seed) |\n|---|---|---|---|---|---|---|---|\n");
    for sp in &t.seeds {
        let list = |v: &[f64], d: usize| {
            v.iter()
                .map(|x| format!("{x:.d$}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let percep = if sp.perception == "gt" {
            "GT"
        } else {
            "sim-det"
        };
        let _ = writeln!(
            s,
            "| {} | {percep} | {} | {} | {:.1} | {:.1} | {:.1} | {} |",
            sp.name,
            sp.seeds.len(),
            list(&sp.sr, 1),
            sp.mean,
            sp.sd,
            sp.episode_half_width,
            list(&sp.train_wall_s, 0)
        );
    }
    s.push('\n');
}

fn commands(s: &mut String, t: &Tables) {
    s.push_str("## How each row was run\n\n| Row | Percep | Run directory | Command |\n|---|---|---|---|\n");
    for e in &t.entries {
        let cmd = if e.unavailable.is_some() {
            "/".to_string()
        } else {
            format!("`{}`", e.command)
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {cmd} |",
            method(e),
            percep(e),
            e.run_dir
        );
    }
}

/// The markdown of `t`.
pub fn markdown(t: &Tables) -> String {
    let mut s = String::from("# The paper's Tables 1 and 2 on the built-in benchmark\n\n");
    let _ = writeln!(
        s,
        "The first {} val episodes per row, the same episodes for every row. Ours: the mean with \
         its 95% bootstrap interval over episodes ({} resamples); paper: the value the paper \
         reports (`/`: none). Percep: ours (GT: ground-truth masks; sim-det: the simulated \
         detector) and, in parentheses, the paper's detector for that row.\n",
        t.episodes, t.resamples
    );
    for table in [1, 2] {
        if t.entries.iter().any(|e| e.tables.contains(&table)) {
            main_table(&mut s, t, table);
        }
    }
    differences(&mut s, t);
    claims(&mut s, t);
    seeds(&mut s, t);
    commands(&mut s, t);
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rows::ROWS;
    use crate::tables::RowRun;
    use aprr_perception::PerceptionMode;

    #[test]
    fn a_row_that_was_not_run_is_listed_with_why_never_dropped() {
        let row = ROWS.iter().find(|r| r.key == "aprr-explore").unwrap();
        let runs = [RowRun {
            row,
            mode: PerceptionMode::SimDetector,
            run_dir: "runs/aprr-explore-det".into(),
            command: "aprr eval --agent aprr".into(),
            outcome: Err("models/aprr_explore.safetensors is not shipped yet".into()),
        }];
        let md = markdown(&Tables::build(10, &runs));
        assert!(
            md.contains(
                "| APRR exploration (Rule*'s approach) (ours) | sim-det | not available: \
                 models/aprr_explore.safetensors is not shipped yet |"
            ),
            "{md}"
        );
    }
}
