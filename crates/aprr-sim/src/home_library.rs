//! A thread-safe cache of generated homes: each home is generated once, on first use.

use crate::config::SimConfig;
use crate::error::{SimError, SimResult};
use crate::home::Home;
use crate::home_generator::{generate_home, homes_in_split};
use aprr_types::Split;
use std::sync::{Arc, OnceLock};

/// Lazily generated homes of both splits for one simulator configuration.
pub struct HomeLibrary {
    config: SimConfig,
    train: Vec<OnceLock<Option<Arc<Home>>>>,
    val: Vec<OnceLock<Option<Arc<Home>>>>,
}

/// A short form: the homes themselves are too large to print.
impl std::fmt::Debug for HomeLibrary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let generated = |slots: &[OnceLock<Option<Arc<Home>>>]| {
            slots.iter().filter(|s| s.get().is_some()).count()
        };
        f.debug_struct("HomeLibrary")
            .field("train_generated", &generated(&self.train))
            .field("val_generated", &generated(&self.val))
            .finish_non_exhaustive()
    }
}

impl HomeLibrary {
    /// An empty library; homes are generated with `config` when first asked for.
    pub fn new(config: SimConfig) -> Self {
        let slots = |s| (0..homes_in_split(s)).map(|_| OnceLock::new()).collect();
        Self {
            train: slots(Split::Train),
            val: slots(Split::Val),
            config,
        }
    }

    /// The configuration homes are generated with.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The slot of (split, index), or the out-of-range error.
    fn slot(&self, split: Split, index: u32) -> SimResult<&OnceLock<Option<Arc<Home>>>> {
        let slots = match split {
            Split::Train => &self.train,
            Split::Val => &self.val,
        };
        let count = slots.len() as u32;
        slots
            .get(index as usize)
            .ok_or_else(|| SimError::HomeOutOfRange {
                split: split.name().into(),
                index,
                count,
            })
    }

    /// Puts a hand-built home in slot (split, index) instead of the generated one; an error when
    /// the slot is out of range or already holds a home.
    pub fn insert(&self, split: Split, index: u32, home: Home) -> SimResult<()> {
        let slot = self.slot(split, index)?;
        slot.set(Some(Arc::new(home)))
            .map_err(|_| SimError::Config {
                field: format!("home {split} {index}"),
                message: "already generated or inserted".into(),
            })
    }

    /// Home `index` of `split`, generated on first use.
    pub fn get(&self, split: Split, index: u32) -> SimResult<Arc<Home>> {
        let slot = self.slot(split, index)?;
        slot.get_or_init(|| generate_home(split, index, &self.config).ok().map(Arc::new))
            .clone()
            .ok_or_else(|| SimError::Generation {
                split: split.name().into(),
                index,
                attempts: 0,
            })
    }
}
