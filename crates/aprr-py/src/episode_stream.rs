//! Which episode an environment plays next: the val list (or an episode file) in order, or
//! train episodes generated from a seed; environment `i` of `n` takes every `n`-th one from
//! position `i`, so a vector environment covers a list without repeats.

use aprr_sim::{Episode, HomeLibrary, SimResult, train_episode, val_episodes};
use aprr_types::Split;

/// An episode stream.
pub struct EpisodeStream {
    /// A fixed list (val, a file), or `None` for generated train episodes.
    list: Option<Vec<Episode>>,
    /// The train stream's seed.
    seed: u64,
    /// The next position.
    next: u64,
    /// Positions advanced per episode.
    stride: u64,
    /// The first position (where `restart` goes back to).
    first: u64,
}

impl EpisodeStream {
    /// The stream of `split` (or of `file_episodes` when given), starting at `first`.
    pub fn new(
        library: &HomeLibrary,
        split: Split,
        file_episodes: Option<Vec<Episode>>,
        seed: u64,
        first: u64,
        stride: u64,
    ) -> SimResult<Self> {
        let list = match (file_episodes, split) {
            (Some(list), _) => Some(list),
            (None, Split::Val) => Some(val_episodes(library)?),
            (None, Split::Train) => None,
        };
        Ok(Self {
            list,
            seed,
            next: first,
            stride: stride.max(1),
            first,
        })
    }

    /// Starts over from the first position, with a new train seed.
    pub fn restart(&mut self, seed: u64) {
        self.seed = seed;
        self.next = self.first;
    }

    /// Jumps to position `k` (an index into the list, or the train stream's `k`-th episode).
    pub fn seek(&mut self, k: u64) -> Result<(), String> {
        if let Some(list) = &self.list
            && k >= list.len() as u64
        {
            return Err(format!(
                "episode {k} is out of range: the list holds {} episodes (0..{})",
                list.len(),
                list.len()
            ));
        }
        self.next = k;
        Ok(())
    }

    /// The next episode.
    pub fn next_episode(&mut self, library: &HomeLibrary) -> SimResult<Episode> {
        let k = self.next;
        self.next += self.stride;
        match &self.list {
            Some(list) => Ok(list[(k % list.len() as u64) as usize]),
            None => train_episode(library, self.seed, k),
        }
    }

    /// How many episodes the list holds (`None`: an endless train stream).
    pub fn len(&self) -> Option<usize> {
        self.list.as_ref().map(Vec::len)
    }
}
