//! RL* as an [`Agent`]: a trained actor-critic run step by step on the agent's own percept (and
//! its own semantic map when the network has a map branch).

use crate::error::PolicyResult;
use crate::map_fields::MapFields;
use crate::net_config::ACTIONS;
use crate::obs_batch::{ObsBatch, StepHistory, encode};
use crate::policy::{Policy, PolicyState};
use aprr_agent::{Agent, LastMile, Percept};
use aprr_map::{MapConfig, SemanticMap};
use aprr_perception::Vocabulary;
use aprr_types::{Action, Goal};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::hash::{DefaultHasher, Hash, Hasher};
use std::path::Path;

/// What an action seed adds to an episode's random stream: 0 for seed 0 (the goal's own
/// stream, today's episodes bit for bit), a well-mixed word for any other (SplitMix64's
/// finaliser of the seed).
pub fn action_stream(seed: u64) -> u64 {
    if seed == 0 {
        return 0;
    }
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Refuses an action seed other than 0 where `selection` draws nothing at random.
pub(crate) fn check_action_seed(seed: u64, selection: ActionSelection) -> PolicyResult<()> {
    if seed != 0 && !selection.samples() {
        return Err(crate::PolicyError::Config(format!(
            "--action-seed {seed}: the actions are chosen by {selection:?}, which draws nothing \
             at random, so a seed would change nothing (pass --rl-actions sample, or leave \
             --action-seed at 0)"
        )));
    }
    Ok(())
}

/// How the agent turns the policy's distribution into an action.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum ActionSelection {
    /// [`StopHead`](Self::StopHead) at 0.5 (STOP when a success is more likely than not) for a
    /// network with a STOP head, else [`Sample`](Self::Sample) (`auto`; [`RlAgent`] resolves
    /// it, [`choose`] samples).
    #[default]
    Auto,
    /// Sample from the distribution (habitat-baselines' evaluation), with a stream seeded by the
    /// episode's goal, so results do not depend on which worker ran the episode.
    Sample,
    /// The most probable action.
    Greedy,
    /// STOP when it is the most probable action, otherwise a move sampled from the moves'
    /// renormalised probabilities (ours): a small STOP probability, which sampling would take
    /// sooner or later on every long episode, never ends one.
    StopWhenLikely,
    /// STOP when its probability is at least the given value, otherwise a move sampled as in
    /// [`StopWhenLikely`](Self::StopWhenLikely) (ours; `stop-above:0.2` on the command line).
    StopAbove(f32),
    /// STOP when its probability is at least the given value, otherwise the most probable move
    /// (ours; `greedy-stop-above:0.2` on the command line): no sampling noise in the moves.
    GreedyStopAbove(f32),
    /// STOP when the network's STOP head ([`crate::StopHead`]) gives a success probability of at
    /// least the given value, otherwise a move sampled as in
    /// [`StopWhenLikely`](Self::StopWhenLikely) (ours; `stop-head:0.5`; needs a network with a
    /// head). [`choose`] reads the head's probability from the STOP entry of the distribution it
    /// is given, which [`RlAgent`] fills in.
    StopHead(f32),
    /// STOP when the STOP head gives at least the given value, otherwise the most probable move
    /// (ours; `greedy-stop-head:0.5`): the head decides where to stop, the moves carry no
    /// sampling noise.
    GreedyStopHead(f32),
    /// Never STOP: a move sampled from the moves' renormalised probabilities (`never-stop`; the
    /// STOP head's training rollouts, and a measure of where the moves alone lead).
    NeverStop,
}

impl std::str::FromStr for ActionSelection {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Self::Auto),
            "sample" => Ok(Self::Sample),
            "greedy" => Ok(Self::Greedy),
            "stop-when-likely" => Ok(Self::StopWhenLikely),
            "never-stop" => Ok(Self::NeverStop),
            _ => {
                let threshold = |prefix: &str| {
                    s.strip_prefix(prefix)
                        .and_then(|p| p.parse::<f32>().ok())
                        .filter(|p| (0.0..=1.0).contains(p))
                };
                if let Some(p) = threshold("stop-above:") {
                    Ok(Self::StopAbove(p))
                } else if let Some(p) = threshold("greedy-stop-above:") {
                    Ok(Self::GreedyStopAbove(p))
                } else if let Some(p) = threshold("stop-head:") {
                    Ok(Self::StopHead(p))
                } else if let Some(p) = threshold("greedy-stop-head:") {
                    Ok(Self::GreedyStopHead(p))
                } else {
                    Err(format!(
                        "unknown action selection `{s}`, expected `auto`, `sample`, `greedy`, \
                         `stop-when-likely`, `never-stop`, `stop-above:P`, \
                         `greedy-stop-above:P`, `stop-head:P` or `greedy-stop-head:P` with P in [0, 1]"
                    ))
                }
            }
        }
    }
}

impl ActionSelection {
    /// Whether STOP is the STOP head's decision (the selection needs a network with a head).
    pub fn reads_stop_head(self) -> bool {
        matches!(self, Self::StopHead(_) | Self::GreedyStopHead(_))
    }

    /// Whether the selection draws from the random stream (`greedy` and the greedy STOP rules
    /// never do; `auto` resolves to a sampling one).
    pub fn samples(self) -> bool {
        !matches!(
            self,
            Self::Greedy | Self::GreedyStopAbove(_) | Self::GreedyStopHead(_)
        )
    }

    /// This selection with `auto` resolved: `with_head` for a network with a STOP head (`head`),
    /// else `without`.
    fn or_auto(self, head: bool, with_head: Self, without: Self) -> Self {
        match self {
            Self::Auto if head => with_head,
            Self::Auto => without,
            s => s,
        }
    }
}

/// The RL agent.
#[derive(Clone)]
pub struct RlAgent {
    policy: Policy,
    state: PolicyState,
    obs: ObsBatch,
    vocabulary: Option<Vocabulary>,
    map: Option<SemanticMap>,
    /// The map's field planners (the network's map fields).
    fields: MapFields,
    history: StepHistory,
    selection: ActionSelection,
    rng: ChaCha8Rng,
    /// Mixed into every episode's random stream ([`RlAgent::set_action_seed`]; 0: the stream of
    /// the goal alone).
    action_seed: u64,
    distribution: [f32; 4],
    /// The STOP head's success probability at the last step (a network with a head).
    stop_prob: Option<f32>,
    steps: u32,
}

impl RlAgent {
    /// The agent of the checkpoint at `path`.
    pub fn from_checkpoint(path: &Path, selection: ActionSelection) -> PolicyResult<Self> {
        let (policy, _) = Policy::from_checkpoint(path)?;
        Self::new(policy, selection)
    }

    /// The learned last mile of the checkpoint at `path`: here `auto` is `greedy-stop-head:0.5`
    /// for a network with a STOP head (the shipped last mile's choice, made on train episodes:
    /// docs/RESULTS.md, Table 2), else `greedy`.
    pub fn last_mile_from_checkpoint(
        path: &Path,
        selection: ActionSelection,
    ) -> PolicyResult<Self> {
        let (policy, _) = Policy::from_checkpoint(path)?;
        let head = policy.config().stop_head > 0;
        let selection = selection.or_auto(
            head,
            ActionSelection::GreedyStopHead(0.5),
            ActionSelection::Greedy,
        );
        Self::new(policy, selection)
    }

    /// The agent of `policy` (`stop-head:P` and `greedy-stop-head:P` need a network with a STOP
    /// head).
    pub fn new(policy: Policy, selection: ActionSelection) -> PolicyResult<Self> {
        let head = policy.config().stop_head > 0;
        let selection = selection.or_auto(
            head,
            ActionSelection::StopHead(0.5),
            ActionSelection::Sample,
        );
        if selection.reads_stop_head() && policy.config().stop_head == 0 {
            return Err(crate::PolicyError::Config(
                "--rl-actions stop-head:P (or greedy-stop-head:P) needs a checkpoint whose \
                 network has a STOP head (net.stop_head > 0)"
                    .into(),
            ));
        }
        let map = if policy.config().map_size > 0 {
            Some(
                SemanticMap::new(MapConfig::default())
                    .map_err(|e| crate::PolicyError::Config(e.to_string()))?,
            )
        } else {
            None
        };
        Ok(Self {
            state: policy.initial_state(1),
            obs: ObsBatch::zeros(policy.config(), 1),
            policy,
            vocabulary: None,
            map,
            fields: MapFields::default(),
            history: StepHistory::default(),
            selection,
            rng: ChaCha8Rng::seed_from_u64(0),
            action_seed: 0,
            distribution: [0.25; 4],
            stop_prob: None,
            steps: 0,
        })
    }
}

impl RlAgent {
    /// Replicates: from the next episode on, the sampled actions come from a stream of the
    /// episode's goal and `seed` (0, the default, is the goal's own stream, as always), so a
    /// sampling policy can be evaluated with several independent streams on the same episodes.
    /// A seed other than 0 for a selection that never samples is refused: it would change
    /// nothing.
    pub fn set_action_seed(&mut self, seed: u64) -> PolicyResult<()> {
        check_action_seed(seed, self.selection)?;
        self.action_seed = seed;
        Ok(())
    }

    /// The STOP head's success probability at the last step (`None` without a head).
    pub fn stop_head_probability(&self) -> Option<f32> {
        self.stop_prob
    }

    /// The LSTM's hidden state after the last step `[hidden]` (APRR's Decision Net reads it).
    pub fn hidden(&self) -> Vec<f32> {
        self.state.to_vecs().0
    }

    /// Its map fields' planners, to lend them a march of the same observations' map for the
    /// next step ([`MapFields::borrow_march`]: APRR's Rule Model's).
    pub fn map_fields_mut(&mut self) -> &mut MapFields {
        &mut self.fields
    }
}

impl Agent for RlAgent {
    fn reset(&mut self, goal: Goal) {
        self.state = self.policy.initial_state(1);
        self.vocabulary = Some(Vocabulary::for_goal(goal));
        if let Some(m) = &mut self.map {
            m.reset();
        }
        self.history = StepHistory::default();
        let mut h = DefaultHasher::new();
        goal.hash(&mut h);
        self.rng = ChaCha8Rng::seed_from_u64(h.finish() ^ action_stream(self.action_seed));
        self.steps = 0;
    }

    fn act(&mut self, percept: &Percept<'_>) -> Action {
        let vocabulary = self
            .vocabulary
            .get_or_insert_with(|| Vocabulary::for_goal(percept.observation.goal));
        if let Some(m) = &mut self.map {
            // A wrong-shaped observation leaves the map as it was; the encoder below still runs.
            let _ = m.update(
                percept.observation,
                percept.detections,
                vocabulary,
                self.history.prev_action,
            );
        }
        let config = self.policy.config().clone();
        let slot = self.obs.slots_mut(&config).pop().expect("one slot");
        encode(
            &config,
            percept,
            vocabulary,
            self.history,
            self.map.as_ref(),
            &mut self.fields,
            slot,
        );
        let keep = [if self.steps == 0 { 0.0 } else { 1.0 }];
        let action = match self.policy.step(&self.obs, &mut self.state, &keep) {
            Ok(step) => {
                let mut p = [0.0f32; ACTIONS];
                p.copy_from_slice(&step.probs[..ACTIONS]);
                self.distribution = p;
                self.stop_prob = step.stop.first().copied();
                if let (true, Some(&q)) = (self.selection.reads_stop_head(), step.stop.first()) {
                    p[Action::Stop.index()] = q;
                }
                choose(&p, self.selection, &mut self.rng)
            }
            // The encoder always fills the batch to the network's shapes.
            Err(_) => Action::Stop,
        };
        self.history = StepHistory::after(action, percept.observation);
        self.steps += 1;
        action
    }

    fn executed(&mut self, action: Action) {
        // The next step's previous-action input and map update follow what was really done
        // (APRR: the mixture, not this policy, chose it); the pose it was taken from stays.
        self.history.prev_action = Some(action);
    }

    fn action_distribution(&self) -> Option<[f32; 4]> {
        Some(self.distribution)
    }

    fn semantic_map(&self) -> Option<&SemanticMap> {
        self.map.as_ref()
    }

    fn stop_reason(&self) -> Option<&'static str> {
        Some("policy")
    }
}

/// The learned last mile (paper Sec. 3.5) is an RL agent whose checkpoint was trained on the
/// last-mile task: at the hand-over its LSTM starts afresh and its map (when it reads one) is a
/// copy of the exploration agent's, which it goes on updating.
impl LastMile for RlAgent {
    fn take_over(&mut self, map: Option<&SemanticMap>, _turn_deg: f32) {
        self.state = self.policy.initial_state(1);
        self.history = StepHistory::default();
        self.steps = 0;
        if let (Some(own), Some(theirs)) = (&mut self.map, map) {
            own.clone_from(theirs);
        }
    }
}

/// An action from probabilities `p` (order of [`Action::ALL`]; with
/// [`ActionSelection::StopHead`] and [`ActionSelection::GreedyStopHead`], STOP's entry is the
/// head's success probability).
pub fn choose(p: &[f32; ACTIONS], selection: ActionSelection, rng: &mut impl Rng) -> Action {
    let greedy = (0..ACTIONS)
        .max_by(|&a, &b| p[a].total_cmp(&p[b]).then(b.cmp(&a)))
        .unwrap_or(0);
    let stop = Action::Stop.index();
    let i = match selection {
        ActionSelection::Greedy => greedy,
        ActionSelection::Sample | ActionSelection::Auto => sample_index(p, rng.random::<f32>()),
        ActionSelection::StopWhenLikely => stop_or_move(p, greedy == stop, rng),
        ActionSelection::StopAbove(threshold) | ActionSelection::StopHead(threshold) => {
            stop_or_move(p, p[stop] >= threshold, rng)
        }
        ActionSelection::NeverStop => stop_or_move(p, false, rng),
        ActionSelection::GreedyStopAbove(threshold)
        | ActionSelection::GreedyStopHead(threshold)
            if p[stop] >= threshold =>
        {
            stop
        }
        ActionSelection::GreedyStopAbove(_) | ActionSelection::GreedyStopHead(_) => (0..ACTIONS)
            .filter(|&a| a != stop)
            .max_by(|&a, &b| p[a].total_cmp(&p[b]).then(b.cmp(&a)))
            .unwrap_or(0),
    };
    Action::from_index(i).unwrap_or(Action::Stop)
}

/// STOP's index when `stops`, else a move sampled from the moves' renormalised probabilities.
fn stop_or_move(p: &[f32; ACTIONS], stops: bool, rng: &mut impl Rng) -> usize {
    let stop = Action::Stop.index();
    if stops {
        return stop;
    }
    let mut moves = *p;
    moves[stop] = 0.0;
    sample_index(&moves, rng.random::<f32>())
}

/// The index whose cumulative probability first exceeds `u` in [0, 1) (rounding short of `u`
/// gives the last index of positive probability).
pub fn sample_index(p: &[f32], u: f32) -> usize {
    let total: f32 = p.iter().sum();
    let mut acc = 0.0;
    for (i, &q) in p.iter().enumerate() {
        acc += q / total;
        if u < acc {
            return i;
        }
    }
    p.iter().rposition(|&q| q > 0.0).unwrap_or(p.len() - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seed 0 adds nothing (today's streams); seeds 1-3 add distinct words (SplitMix64 of 1 is
    /// 0x910a2dec89025cc1, its published first output).
    #[test]
    fn action_stream_zero_is_the_identity_and_others_differ() {
        assert_eq!(action_stream(0), 0);
        assert_eq!(action_stream(1), 0x910a_2dec_8902_5cc1);
        let words: std::collections::BTreeSet<u64> = (1..4).map(action_stream).collect();
        assert_eq!(words.len(), 3);
        assert!(check_action_seed(7, ActionSelection::Greedy).is_err());
        assert!(check_action_seed(0, ActionSelection::Greedy).is_ok());
        assert!(check_action_seed(7, ActionSelection::StopHead(0.5)).is_ok());
    }

    #[test]
    fn stop_when_likely_stops_only_when_stop_is_most_probable() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let unlikely = [0.3, 0.4, 0.2, 0.1];
        let mut counts = [0usize; ACTIONS];
        for _ in 0..3000 {
            let a = choose(&unlikely, ActionSelection::StopWhenLikely, &mut rng);
            counts[a.index()] += 1;
        }
        assert_eq!(counts[Action::Stop.index()], 0);
        // The moves keep their relative odds 4 : 2 : 1.
        let f = counts[Action::MoveForward.index()] as f32 / 3000.0;
        assert!((f - 4.0 / 7.0).abs() < 0.04, "forward share {f}");
        let likely = [0.5, 0.3, 0.1, 0.1];
        assert_eq!(
            choose(&likely, ActionSelection::StopWhenLikely, &mut rng),
            Action::Stop
        );
        let p = [0.3, 0.4, 0.2, 0.1];
        let above = |t| {
            choose(
                &p,
                ActionSelection::StopAbove(t),
                &mut ChaCha8Rng::seed_from_u64(2),
            )
        };
        assert_eq!(above(0.3), Action::Stop);
        assert_ne!(above(0.31), Action::Stop);
        let greedy_above = |t| choose(&p, ActionSelection::GreedyStopAbove(t), &mut rng.clone());
        assert_eq!(greedy_above(0.3), Action::Stop);
        // Below the threshold, the most probable move, every time.
        assert_eq!(greedy_above(0.5), Action::from_index(1).unwrap());
        let never = (0..300)
            .filter(|_| choose(&likely, ActionSelection::NeverStop, &mut rng) == Action::Stop)
            .count();
        assert_eq!(never, 0, "never-stop never stops, however likely STOP is");
        // stop-head:P reads the head's probability from STOP's entry.
        assert_eq!(
            choose(&p, ActionSelection::StopHead(0.3), &mut rng),
            Action::Stop
        );
        assert_ne!(
            choose(&p, ActionSelection::StopHead(0.31), &mut rng),
            Action::Stop
        );
        // greedy-stop-head:P: the head's STOP at P, else the most probable move every time.
        let greedy_head = |t| choose(&p, ActionSelection::GreedyStopHead(t), &mut rng.clone());
        assert_eq!(greedy_head(0.3), Action::Stop);
        assert_eq!(greedy_head(0.31), Action::from_index(1).unwrap());
        let sampled = (0..3000)
            .filter(|_| choose(&unlikely, ActionSelection::Sample, &mut rng) == Action::Stop)
            .count();
        assert!((sampled as f32 / 3000.0 - 0.3).abs() < 0.04);
    }

    #[test]
    fn stop_head_selection_needs_a_network_with_a_head() {
        let device = burn::prelude::Device::flex();
        let policy = |net: &crate::NetConfig| {
            Policy::new(&crate::ActorCritic::seeded(net, &device, 1), net.clone())
        };
        let plain = crate::NetConfig::default();
        let with_head = crate::NetConfig {
            stop_head: 8,
            ..crate::NetConfig::default()
        };
        let e = RlAgent::new(policy(&plain), ActionSelection::StopHead(0.5))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("net.stop_head"), "{e}");
        assert!(RlAgent::new(policy(&with_head), ActionSelection::StopHead(0.5)).is_ok());
        assert!(RlAgent::new(policy(&plain), ActionSelection::GreedyStopHead(0.5)).is_err());
        let auto = |net| {
            RlAgent::new(policy(net), ActionSelection::Auto)
                .unwrap()
                .selection
        };
        assert_eq!(auto(&with_head), ActionSelection::StopHead(0.5));
        assert_eq!(auto(&plain), ActionSelection::Sample);
    }

    #[test]
    fn selections_parse_by_name() {
        assert_eq!("greedy".parse(), Ok(ActionSelection::Greedy));
        assert_eq!(
            "stop-when-likely".parse(),
            Ok(ActionSelection::StopWhenLikely)
        );
        assert_eq!(
            "greedy-stop-above:0.25".parse(),
            Ok(ActionSelection::GreedyStopAbove(0.25))
        );
        assert!("greedy-stop-above:2".parse::<ActionSelection>().is_err());
        assert_eq!("stop-head:0.5".parse(), Ok(ActionSelection::StopHead(0.5)));
        assert_eq!(
            "greedy-stop-head:0.7".parse(),
            Ok(ActionSelection::GreedyStopHead(0.7))
        );
        assert_eq!("never-stop".parse(), Ok(ActionSelection::NeverStop));
        assert!(
            "argmax"
                .parse::<ActionSelection>()
                .unwrap_err()
                .contains("sample")
        );
    }
}
