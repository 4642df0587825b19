//! Goal cells read off the semantic map.

use aprr_grid::push_cells_where;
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
    let hits = map.object_hits();
    let k = reach_cells as i64;
    for_each_row_run(map, |start, len| {
        let (o, h) = (&obj[start..start + len], &hits[start..start + len]);
        push_cells_where(start, len, out, |i| (o[i] != 0) & (h[i] >= min_frames));
    });
    out.retain(|&cell| {
        let (r, c) = ((cell / g.cols) as i64, (cell % g.cols) as i64);
        (-k..=k).any(|dr| {
            (-k..=k).any(|dc| {
                let (rr, cc) = (r + dr, c + dc);
                rr >= 0
                    && cc >= 0
                    && (rr as usize) < g.rows
                    && (cc as usize) < g.cols
                    && rec[g.index(rr as usize, cc as usize)] == 1
            })
        })
    });
}

/// Calls `run(start, len)` for each row of `map`'s touched box: the box's cells of that row are
/// `start..start + len`, rows in order (nothing when the box is empty).
fn for_each_row_run(map: &SemanticMap, mut run: impl FnMut(usize, usize)) {
    let g = map.geometry();
    let [r0, c0, r1, c1] = map.bbox();
    if c0 > c1 {
        return;
    }
    for r in r0..=r1 {
        run(g.index(r, c0), c1 - c0 + 1);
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
    for_each_row_run(map, |start, len| {
        let cells = start..start + len;
        let (r, c, b) = (
            &rec[cells.clone()],
            &close[cells.clone()],
            &blacklist[cells],
        );
        push_cells_where(start, len, out, |i| (r[i] == 1) & (c[i] == 0) & (b[i] == 0));
    });
}
