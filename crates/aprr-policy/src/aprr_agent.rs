//! APRR's exploration agent (paper Sec. 3.4, Fig. 3): the stage-1 policy gives A_rl and its
//! LSTM state h, the Rule Model (Rule*, run beside it on the same percepts and told what was
//! executed) gives A_rule, the Decision Net gives lambda from [h, A_rl, A_rule, F and D, the
//! progress], and the action comes from A_final = lambda A_rl + (1 - lambda) A_rule (Eq. 5).
//! Its STOP ends the exploration (the evaluator then hands over to a last mile, if any). A policy
//! with a STOP head offers STOP only where its head says a STOP succeeds (`gated_distribution`).

use crate::aprr_checkpoint::{APRR_FORMAT, AprrNet, load_aprr_checkpoint};
use crate::checkpoint::checkpoint_format;
use crate::decision_net::{DecisionConfig, DecisionNet, append_decision_input};
use crate::error::{PolicyError, PolicyResult};
use crate::held_driver::HeldDriver;
use crate::mixture::{gated_distribution, mix, rule_distribution};
use crate::net_config::ACTIONS;
use crate::policy::Policy;
use crate::rl_agent::{ActionSelection, RlAgent, action_stream, check_action_seed, choose};
use aprr_agent::{Agent, Percept, RuleAgent, RuleConfig};
use aprr_map::SemanticMap;
use aprr_types::{Action, Goal};
use burn::prelude::*;
use burn::tensor::activation::sigmoid;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hash::{DefaultHasher, Hash, Hasher};
use std::path::Path;

/// Where lambda comes from.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LambdaMode {
    /// The Decision Net's output.
    Learned,
    /// A constant (the ablations: 0 = the Rule Model alone, 1 = the Category Net alone).
    Fixed(f32),
    /// The paper's public code's hard switch (ours, as a baseline of the Decision Net): lambda 1
    /// while the visit count F of the agent's cell exceeds this, else 0.
    VisitSwitch(u16),
}

impl std::str::FromStr for LambdaMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "learned" {
            return Ok(Self::Learned);
        }
        if let Some(k) = s
            .strip_prefix("visits:")
            .and_then(|v| v.parse::<u16>().ok())
        {
            return Ok(Self::VisitSwitch(k));
        }
        match s.strip_prefix("fixed:").and_then(|v| v.parse::<f32>().ok()) {
            Some(v) if (0.0..=1.0).contains(&v) => Ok(Self::Fixed(v)),
            _ => Err(format!(
                "unknown lambda `{s}`, expected `learned`, `fixed:X` with X in [0, 1] or \
                 `visits:K` (1 while the agent's cell was visited more than K times)"
            )),
        }
    }
}

/// One episode's record of the mixture.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MixtureTrace {
    /// lambda at every step.
    pub lambdas: Vec<f32>,
    /// Per step, whether the executed action differs from the Rule Model's choice.
    pub overruled: Vec<bool>,
}

impl MixtureTrace {
    /// Mean lambda over the episode (0 before any step).
    pub fn mean_lambda(&self) -> f32 {
        self.lambdas.iter().sum::<f32>() / self.lambdas.len().max(1) as f32
    }

    /// Share of steps whose executed action differs from Rule*'s.
    pub fn overrule_share(&self) -> f32 {
        self.overruled.iter().filter(|&&o| o).count() as f32 / self.overruled.len().max(1) as f32
    }
}

/// The Decision Net ready for inference.
#[derive(Clone)]
struct Decision {
    net: DecisionNet,
    config: DecisionConfig,
    device: Device,
}

/// The APRR exploration agent. A clone is the same agent at the same step of the same episode,
/// going on independently (to branch an episode).
#[derive(Clone)]
pub struct AprrAgent {
    explorer: RlAgent,
    rule: RuleAgent,
    decision: Option<Decision>,
    lambda: LambdaMode,
    selection: ActionSelection,
    rng: ChaCha8Rng,
    /// Mixed into every episode's random stream ([`AprrAgent::set_action_seed`]).
    action_seed: u64,
    /// Who drives the current stretch (a held driver only).
    driver: HeldDriver,
    steps: u32,
    stats: Vec<f32>,
    inputs: Vec<f32>,
    /// Build the Decision Net's input at every step, even when lambda does not need it
    /// ([`AprrAgent::keep_decision_inputs`]).
    keep_inputs: bool,
    /// A_rl and A_rule at the last step.
    last: ([f32; ACTIONS], [f32; ACTIONS]),
    /// The Rule Model alone acts, the Category Net is no longer run ([`AprrAgent::rules_only`]).
    rules_only: bool,
    trace: MixtureTrace,
}

impl AprrAgent {
    /// From a checkpoint: an `aprr-explore` file (policy + Decision Net) or, with a fixed
    /// lambda only, a plain policy (`aprr-policy`, e.g. stage 1 or RL*). `rule` configures the
    /// Rule Model; `selection` is `greedy` (the argmax of A_final), `sample` or `auto`
    /// ([`aprr_selection`]).
    pub fn from_checkpoint(
        path: &Path,
        rule: RuleConfig,
        lambda: LambdaMode,
        selection: ActionSelection,
    ) -> PolicyResult<Self> {
        let device = Device::flex();
        let (policy, decision) = if checkpoint_format(path)? == APRR_FORMAT {
            let (AprrNet { explorer, decision }, meta) = load_aprr_checkpoint(path, &device)?;
            let d = Decision {
                net: decision,
                config: meta.decision,
                device: device.clone(),
            };
            (Policy::new(&explorer, meta.policy.net), Some(d))
        } else if lambda != LambdaMode::Learned {
            (Policy::from_checkpoint(path)?.0, None)
        } else {
            return Err(PolicyError::Config(format!(
                "{}: a policy checkpoint without a Decision Net; a learned lambda needs an \
                 `{APRR_FORMAT}` checkpoint of APRR's stage 2 (or pass a fixed lambda)",
                path.display()
            )));
        };
        Self::new(policy, decision, rule, lambda, selection)
    }

    fn new(
        policy: Policy,
        decision: Option<Decision>,
        rule: RuleConfig,
        lambda: LambdaMode,
        selection: ActionSelection,
    ) -> PolicyResult<Self> {
        let selection = resolved_selection(selection, lambda)?;
        let rule = RuleAgent::new(rule).map_err(|e| PolicyError::Config(e.to_string()))?;
        Ok(Self {
            explorer: RlAgent::new(policy, ActionSelection::Greedy)?,
            rule,
            decision,
            lambda,
            selection,
            rng: ChaCha8Rng::seed_from_u64(0),
            action_seed: 0,
            driver: HeldDriver::default(),
            steps: 0,
            stats: Vec::new(),
            inputs: Vec::new(),
            keep_inputs: false,
            last: ([0.0; ACTIONS], [0.0; ACTIONS]),
            rules_only: false,
            trace: MixtureTrace::default(),
        })
    }

    /// From now on: lambda from `lambda`, the action chosen by `selection` (`auto`, `greedy` or
    /// `sample`, as at construction) with a random stream from `seed`. A branch of an episode
    /// hands the wheel over this way (`aprr-eval`'s driver comparison).
    pub fn set_choice(
        &mut self,
        lambda: LambdaMode,
        selection: ActionSelection,
        seed: u64,
    ) -> PolicyResult<()> {
        let selection = resolved_selection(selection, lambda)?;
        if lambda == LambdaMode::Learned && self.decision.is_none() {
            return Err(PolicyError::Config(
                "a learned lambda needs a Decision Net".into(),
            ));
        }
        self.lambda = lambda;
        self.selection = selection;
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        Ok(())
    }

    /// Replicates: from the next episode on, the sampled actions come from a stream of the
    /// episode's goal and `seed` (0, the default, keeps the goal's own stream; see
    /// [`crate::action_stream`]).
    /// A seed other than 0 with the argmax (which draws nothing) is refused.
    pub fn set_action_seed(&mut self, seed: u64) -> PolicyResult<()> {
        check_action_seed(seed, self.selection)?;
        self.action_seed = seed;
        Ok(())
    }

    /// From now on to the episode's end the Rule Model alone acts (its own choice, as lambda
    /// fixed at 0 with the argmax gives it) and the Category Net is no longer run: a branch
    /// that the rules drive to its end does not pay for a network whose state it will not use.
    pub fn rules_only(&mut self) {
        self.rules_only = true;
    }

    /// Build the Decision Net's input at every step (with a Decision Net), so that
    /// [`AprrAgent::decision_input`] has it whatever lambda's mode.
    pub fn keep_decision_inputs(&mut self, keep: bool) {
        self.keep_inputs = keep;
    }

    /// The Decision Net's input at the last step: built there when lambda was learned or
    /// inputs are kept; empty otherwise.
    pub fn decision_input(&self) -> &[f32] {
        &self.inputs
    }

    /// A_rl and A_rule at the last step.
    pub fn distributions(&self) -> (&[f32; ACTIONS], &[f32; ACTIONS]) {
        (&self.last.0, &self.last.1)
    }

    /// The Decision Net's lambda on `input` (`None` without a Decision Net).
    pub fn decision_lambda(&self, input: &[f32]) -> Option<f32> {
        let d = self.decision.as_ref()?;
        let out = d.net.forward(input, input.len(), &d.device);
        Some(crate::to_vec(sigmoid(out.lambda_logits))[0])
    }

    /// The mixture's record of the current episode.
    pub fn trace(&self) -> &MixtureTrace {
        &self.trace
    }

    /// lambda for this step from the Decision Net (or the fixed value).
    fn lambda(&mut self, a_rl: &[f32; ACTIONS], a_rule: &[f32; ACTIONS]) -> f32 {
        self.inputs.clear();
        let learned = self.lambda == LambdaMode::Learned;
        if (learned || self.keep_inputs) && self.decision.is_some() {
            self.build_inputs(a_rl, a_rule);
        }
        match self.lambda {
            LambdaMode::Fixed(v) => v,
            LambdaMode::VisitSwitch(k) => {
                let map = self.rule.map();
                if map.visits()[map.agent_cell()] > k {
                    1.0
                } else {
                    0.0
                }
            }
            // Without a Decision Net, refused at construction.
            LambdaMode::Learned => self.decision_lambda(&self.inputs).unwrap_or(0.0),
        }
    }

    /// The Decision Net's input at this step into `inputs` (with a Decision Net).
    fn build_inputs(&mut self, a_rl: &[f32; ACTIONS], a_rule: &[f32; ACTIONS]) {
        let Some(d) = &self.decision else { return };
        let h = self.explorer.hidden();
        let (map, steps) = (self.rule.map(), self.steps as usize);
        let (stats, inputs) = (&mut self.stats, &mut self.inputs);
        append_decision_input(&d.config, &h, a_rl, a_rule, map, steps, stats, inputs);
    }

    /// Steps one draw of the driver holds: the checkpoint's `decision.hold_steps` when sampling
    /// (1 without a Decision Net, or with the argmax, which takes A_final's).
    fn hold_steps(&self) -> u32 {
        match (&self.decision, self.selection) {
            (Some(d), ActionSelection::Sample) => d.config.hold_steps,
            _ => 1,
        }
    }

    /// The action under `lambda`: chosen from A_final (Eq. 5), or with a held driver sampled
    /// from the driver's distribution, drawn anew at every `hold_steps`-th step, as stage 2
    /// trained it ([`HeldDriver`]).
    fn sample(&mut self, lambda: f32, a_rl: &[f32; ACTIONS], a_rule: &[f32; ACTIONS]) -> Action {
        let hold = self.hold_steps();
        if hold <= 1 {
            return choose(&mix(lambda, a_rl, a_rule), self.selection, &mut self.rng);
        }
        let step = self.steps as usize;
        self.driver.step(hold, step, lambda, &mut self.rng);
        let p = self.driver.distribution(a_rl, a_rule);
        choose(p, ActionSelection::Sample, &mut self.rng)
    }
}

/// `selection` with `auto` resolved ([`aprr_selection`]); APRR chooses by the argmax or by
/// sampling, nothing else.
fn resolved_selection(
    selection: ActionSelection,
    lambda: LambdaMode,
) -> PolicyResult<ActionSelection> {
    let selection = aprr_selection(selection, lambda);
    if !matches!(selection, ActionSelection::Greedy | ActionSelection::Sample) {
        return Err(PolicyError::Config(format!(
            "APRR chooses from A_final by `auto`, `greedy` or `sample`, not {selection:?}"
        )));
    }
    Ok(selection)
}

/// What `auto` means for APRR: sampling from A_final wherever the learned policy has a say (a
/// learned lambda, or a fixed one above 0), as both training stages do (its argmax lost 22.7 SR
/// points on train episodes, docs/lab-notes.md, session 19), and the argmax for lambda fixed at
/// 0 (Rule* exactly) and the visit-count switch. Other selections are kept as given.
pub fn aprr_selection(selection: ActionSelection, lambda: LambdaMode) -> ActionSelection {
    match (selection, lambda) {
        (ActionSelection::Auto, LambdaMode::Learned) => ActionSelection::Sample,
        (ActionSelection::Auto, LambdaMode::Fixed(v)) if v > 0.0 => ActionSelection::Sample,
        (ActionSelection::Auto, _) => ActionSelection::Greedy,
        (s, _) => s,
    }
}

impl Agent for AprrAgent {
    fn reset(&mut self, goal: Goal) {
        self.explorer.reset(goal);
        self.rule.reset(goal);
        let mut h = DefaultHasher::new();
        goal.hash(&mut h);
        self.rng = ChaCha8Rng::seed_from_u64(h.finish() ^ 0xa9a9 ^ action_stream(self.action_seed));
        self.steps = 0;
        self.rules_only = false;
        self.trace = MixtureTrace::default();
    }

    fn act(&mut self, percept: &Percept<'_>) -> Action {
        let ruled = self.rule.act(percept);
        if self.rules_only {
            self.rule.executed(ruled);
            self.trace.lambdas.push(0.0);
            self.trace.overruled.push(false);
            self.steps += 1;
            return ruled;
        }
        let own = self.rule.action_distribution().unwrap_or([0.25; ACTIONS]);
        let w = self
            .decision
            .as_ref()
            .map_or(DecisionConfig::default().rule_one_hot, |d| {
                d.config.rule_one_hot
            });
        let a_rule = rule_distribution(ruled, &own, w);
        // The policy's frontier field often asks for the march the Rule Model just ran.
        let lent = self.rule.lend_march();
        self.explorer.map_fields_mut().borrow_march(lent);
        self.explorer.act(percept);
        if let Some(march) = self.explorer.map_fields_mut().return_march() {
            self.rule.take_back_march(march);
        }
        let actor = self
            .explorer
            .action_distribution()
            .unwrap_or([0.25; ACTIONS]);
        let a_rl = gated_distribution(&actor, self.explorer.stop_head_probability());
        let lambda = self.lambda(&a_rl, &a_rule);
        let action = self.sample(lambda, &a_rl, &a_rule);
        self.last = (a_rl, a_rule);
        self.rule.executed(action);
        self.explorer.executed(action);
        self.trace.lambdas.push(lambda);
        self.trace.overruled.push(action != ruled);
        self.steps += 1;
        action
    }

    fn executed(&mut self, action: Action) {
        self.rule.executed(action);
        self.explorer.executed(action);
    }

    fn semantic_map(&self) -> Option<&SemanticMap> {
        Some(self.rule.map())
    }

    fn confirmed_target_distance(&self) -> Option<f32> {
        self.rule.confirmed_target_distance()
    }

    fn stop_reason(&self) -> Option<&'static str> {
        match self.trace.overruled.last() {
            Some(false) => self.rule.stop_reason(),
            _ => Some("policy"),
        }
    }

    fn mixture(&self) -> Option<(f32, f32)> {
        Some((self.trace.mean_lambda(), self.trace.overrule_share()))
    }

    fn lambda_trace(&self) -> Option<&[f32]> {
        Some(&self.trace.lambdas)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lambda_modes_parse_and_bad_ones_are_refused() {
        assert_eq!("learned".parse::<LambdaMode>(), Ok(LambdaMode::Learned));
        assert_eq!(
            "fixed:0.25".parse::<LambdaMode>(),
            Ok(LambdaMode::Fixed(0.25))
        );
        assert_eq!(
            "visits:25".parse::<LambdaMode>(),
            Ok(LambdaMode::VisitSwitch(25))
        );
        for bad in ["fixed:1.5", "fixed:x", "visits:-1", "always"] {
            let e = bad.parse::<LambdaMode>().unwrap_err();
            assert!(e.contains("expected `learned`"), "{bad}: {e}");
        }
    }

    #[test]
    fn auto_samples_where_the_policy_has_a_say_and_takes_rule_stars_argmax_otherwise() {
        use ActionSelection::{Auto, Greedy, Sample};
        let auto = |l| aprr_selection(Auto, l);
        assert_eq!(auto(LambdaMode::Learned), Sample);
        assert_eq!(auto(LambdaMode::Fixed(1.0)), Sample);
        assert_eq!(auto(LambdaMode::Fixed(0.0)), Greedy);
        assert_eq!(auto(LambdaMode::VisitSwitch(25)), Greedy);
        assert_eq!(aprr_selection(Greedy, LambdaMode::Learned), Greedy);
        assert_eq!(aprr_selection(Sample, LambdaMode::Fixed(0.0)), Sample);
    }

    #[test]
    fn the_trace_averages_lambda_and_counts_overrules() {
        let t = MixtureTrace {
            lambdas: vec![0.0, 0.5, 1.0, 0.5],
            overruled: vec![false, true, true, false],
        };
        assert_eq!(t.mean_lambda(), 0.5);
        assert_eq!(t.overrule_share(), 0.5);
        assert_eq!(MixtureTrace::default().mean_lambda(), 0.0);
    }
}
