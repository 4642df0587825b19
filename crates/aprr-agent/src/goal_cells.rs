//! Goal cells read off the semantic map.

use aprr_map::{Channel, SemanticMap};

/// Object cells seen in at least `min_frames` frames within `reach_cells` of a start-receptacle
/// cell (the goal "object on start receptacle"), in index order.
pub fn object_on_start_receptacle(
    map: &SemanticMap,
    reach_cells: usize,
    min_frames: u8,
    out: &mut Vec<usize>,
) {
    out.clear();
    let g = map.geometry();
    let (obj, rec) = (
        map.layer(Channel::Object),
        map.layer(Channel::StartReceptacle),
    );
    let [r0, c0, r1, c1] = map.bbox();
    let k = reach_cells as i64;
    for r in r0..=r1 {
        for c in c0..=c1 {
            if obj[g.index(r, c)] == 0 || map.object_hits()[g.index(r, c)] < min_frames {
                continue;
            }
            let near = (-k..=k).any(|dr| {
                (-k..=k).any(|dc| {
                    let (rr, cc) = (r as i64 + dr, c as i64 + dc);
                    rr >= 0
                        && cc >= 0
                        && (rr as usize) < g.rows
                        && (cc as usize) < g.cols
                        && rec[g.index(rr as usize, cc as usize)] == 1
                })
            });
            if near {
                out.push(g.index(r, c));
            }
        }
    }
}

/// Start-receptacle cells the agent has not been close to (UniTeam: visit every start
/// receptacle once), excluding `blacklist`ed cells, in index order.
pub fn start_receptacles_not_close(map: &SemanticMap, blacklist: &[u8], out: &mut Vec<usize>) {
    out.clear();
    let (rec, close) = (
        map.layer(Channel::StartReceptacle),
        map.layer(Channel::BeenClose),
    );
    let g = map.geometry();
    let [r0, c0, r1, c1] = map.bbox();
    for r in r0..=r1 {
        for c in c0..=c1 {
            let k = g.index(r, c);
            if rec[k] == 1 && close[k] == 0 && blacklist[k] == 0 {
                out.push(k);
            }
        }
    }
}
