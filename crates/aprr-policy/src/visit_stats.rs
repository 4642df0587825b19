//! The Decision Net's map statistics (paper Sec. 3.4, Eq. 3-4): the visit frequency F and the
//! path density D of the agent's own semantic map, at the agent's cell and pooled over square
//! windows of a few sizes around it. They tell the Decision Net whether the agent is going round
//! in circles (high F, dense D nearby) or crossing new ground.

use aprr_map::SemanticMap;

/// Values per window: the share of its cells visited (F > 0), the mean `ln(1 + F) / 5` over its
/// visited cells (0 when none), and its mean path density D as a share of D's window.
pub const STATS_PER_WINDOW: usize = 3;
/// Values at the agent's cell: `ln(1 + F) / 5` and D as a share of D's window.
pub const STATS_AT_AGENT: usize = 2;

/// Number of statistics for `windows` window sizes.
pub fn visit_stats_len(windows: usize) -> usize {
    STATS_AT_AGENT + STATS_PER_WINDOW * windows
}

/// `ln(1 + f) / 5`: about 1 for a cell visited 150 times.
fn log_visits(f: u16) -> f32 {
    (f as f32).ln_1p() / 5.0
}

/// Writes the statistics of `map` around the agent into `out` (cleared first): the two at the
/// agent's cell, then three per window of side `windows[i]` cells (odd sizes are centred
/// exactly; cells outside the map count as unvisited).
pub fn visit_stats_into(map: &SemanticMap, windows: &[usize], out: &mut Vec<f32>) {
    out.clear();
    let g = map.geometry();
    let (rows, cols) = (g.rows, g.cols);
    let (visits, density) = (map.visits(), map.density());
    let tau = map.config().density_tau;
    let d_area = ((2 * tau + 1) * (2 * tau + 1)) as f32;
    let k = map.agent_cell();
    out.push(log_visits(visits[k]));
    out.push(density[k] as f32 / d_area);
    let (r0, c0) = ((k / cols) as i64, (k % cols) as i64);
    for &w in windows {
        let half = (w / 2) as i64;
        let (mut visited, mut log_f, mut d_sum) = (0u32, 0.0f32, 0.0f32);
        for r in (r0 - half).max(0)..=(r0 + half).min(rows as i64 - 1) {
            let row = r as usize * cols;
            for c in (c0 - half).max(0)..=(c0 + half).min(cols as i64 - 1) {
                let j = row + c as usize;
                if visits[j] > 0 {
                    visited += 1;
                    log_f += log_visits(visits[j]);
                }
                d_sum += density[j] as f32;
            }
        }
        let area = ((2 * half + 1) * (2 * half + 1)) as f32;
        out.push(visited as f32 / area);
        out.push(if visited > 0 {
            log_f / visited as f32
        } else {
            0.0
        });
        out.push(d_sum / area / d_area);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_map::MapConfig;

    #[test]
    fn a_fresh_map_has_no_visits_and_the_agent_cell_counts_once_visited() {
        let mut map = SemanticMap::new(MapConfig::default()).unwrap();
        let mut out = Vec::new();
        visit_stats_into(&map, &[3, 11], &mut out);
        assert_eq!(out.len(), visit_stats_len(2));
        assert!(out.iter().all(|&v| v == 0.0), "{out:?}");
        let k = map.agent_cell();
        map.touch_cell(k);
        // Hand-computed after one visit of the agent's cell (F = 1, D = 1 within tau = 5):
        map.record_visit(k);
        visit_stats_into(&map, &[3, 11], &mut out);
        let lf = 2f32.ln() / 5.0;
        assert!((out[0] - lf).abs() < 1e-6);
        assert!((out[1] - 1.0 / 121.0).abs() < 1e-6);
        // 3 x 3 window: 1 of 9 cells visited; every cell in it has D = 1.
        assert!((out[2] - 1.0 / 9.0).abs() < 1e-6);
        assert!((out[3] - lf).abs() < 1e-6);
        assert!((out[4] - 1.0 / 121.0).abs() < 1e-6);
        // 11 x 11 window: 1 of 121 visited; D = 1 on all 121 cells.
        assert!((out[5] - 1.0 / 121.0).abs() < 1e-6);
        assert!((out[7] - 1.0 / 121.0).abs() < 1e-6);
    }
}
