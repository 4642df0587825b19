//! PoLo's prior counted on the 38 `train` homes (never val): for every target (object category o
//! on start receptacle category s) a home holds, and every receptacle instance of category c in
//! that home, whether a candidate lies within the radius of its footprint. `aprr polo-prior`
//! writes the counts to `models/polo_prior.json`, which the PoLo agent reads.

use crate::error::TrainResult;
use aprr_agent::{POLO_PRIOR_VERSION, PoloPrior};
use aprr_sim::{Home, HomeLibrary, homes_in_split};
use aprr_types::{ReceptacleCategory, Split};
use glam::Vec2;
use rayon::prelude::*;
use std::collections::BTreeMap;

const R: usize = ReceptacleCategory::COUNT;

/// Hits and totals per (o, s, c).
type Counts = BTreeMap<(u32, u32, u32), [u32; 2]>;

/// Adds the counts of one home.
fn count_home(home: &Home, radius_m: f32, counts: &mut Counts) {
    let mut targets: BTreeMap<(u32, u32), Vec<Vec2>> = BTreeMap::new();
    for (i, o) in home.objects.iter().enumerate() {
        if home.viewpoints[i].is_empty() {
            continue;
        }
        let s = home.receptacles[o.receptacle].category.index() as u32;
        let key = (o.category.index() as u32, s);
        targets.entry(key).or_default().push(o.center.truncate());
    }
    for ((o, s), centres) in &targets {
        for r in &home.receptacles {
            let hit = centres
                .iter()
                .any(|&p| r.footprint.distance_to(p) <= radius_m);
            let e = counts
                .entry((*o, *s, r.category.index() as u32))
                .or_insert([0, 0]);
            e[0] += u32::from(hit);
            e[1] += 1;
        }
    }
}

/// The prior of the train homes of `library`.
pub fn count_polo_prior(
    library: &HomeLibrary,
    radius_m: f32,
    backoff_weight: f32,
) -> TrainResult<PoloPrior> {
    let n = homes_in_split(Split::Train);
    let homes = (0..n)
        .into_par_iter()
        .map(|i| library.get(Split::Train, i))
        .collect::<Result<Vec<_>, _>>()?;
    let mut counts = Counts::new();
    for home in &homes {
        count_home(home, radius_m, &mut counts);
    }
    let mut receptacle_pairs = vec![[0u32; 2]; R * R];
    for (&(_, s, c), &[h, t]) in &counts {
        let e = &mut receptacle_pairs[s as usize * R + c as usize];
        e[0] += h;
        e[1] += t;
    }
    Ok(PoloPrior {
        format_version: POLO_PRIOR_VERSION,
        source: format!(
            "the {n} train homes (home generator version {})",
            aprr_sim::GENERATOR_VERSION
        ),
        radius_m,
        backoff_weight,
        receptacle_pairs,
        object_entries: counts
            .iter()
            .map(|(&(o, s, c), &[h, t])| [o, s, c, h, t])
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_sim::SimConfig;

    /// The prior of the train homes is valid, deterministic and says where it comes from; every
    /// target it counts is a real one (some receptacle has it near); the (s, c) table sums the
    /// object entries.
    #[test]
    fn the_prior_counts_the_train_homes() {
        let library = HomeLibrary::new(SimConfig::default());
        let p = count_polo_prior(&library, 3.0, 5.0).unwrap();
        p.validate().unwrap();
        assert!(p.source.starts_with("the 38 train homes"), "{}", p.source);
        assert_eq!(p, count_polo_prior(&library, 3.0, 5.0).unwrap());
        let total: u32 = p.object_entries.iter().map(|e| e[4]).sum();
        let pairs: u32 = p.receptacle_pairs.iter().map(|e| e[1]).sum();
        assert_eq!(total, pairs);
        let hits: u32 = p.object_entries.iter().map(|e| e[3]).sum();
        assert!(hits > 0 && hits < total, "{hits} of {total}");
        // A target's own receptacle is within any radius of it: a larger radius only adds hits.
        let wide = count_polo_prior(&library, 6.0, 5.0).unwrap();
        let wide_hits: u32 = wide.object_entries.iter().map(|e| e[3]).sum();
        assert!(wide_hits > hits);
        // The shipped prior is what `aprr polo-prior` writes with its defaults.
        let shipped =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/polo_prior.json");
        assert_eq!(PoloPrior::from_json_file(&shipped).unwrap(), p);
    }
}
