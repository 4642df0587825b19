//! Instance masks to polygons and back. A mask's outline is traced along pixel edges (not
//! through pixel centres), so that its rings rasterised by the pixel-centre rule give back
//! exactly the pixels they came from: small objects of a few pixels survive the round trip.
//! Every boundary loop becomes a ring, outer outlines and holes alike (a serving cart seen through
//! its shelves has many), and the even-odd rule over all rings gives the mask. For the formats'
//! one polygon per instance the rings are joined by zero-width bridges, which the even-odd fill
//! of cv2.fillPoly (ultralytics) and pycocotools (COCO) cancels.

use std::collections::HashMap;

/// A closed ring of vertices in pixel coordinates (x right, y down; pixel (c, r) is the square
/// [c, c+1] x [r, r+1]).
pub type Ring = Vec<[f32; 2]>;

/// A lattice point (pixel corner) and a directed edge between two.
type Corner = (i32, i32);
type Edge = (Corner, Corner);

/// The boundary rings (outer outlines and holes) of a mask given as pixel indices `r * width + c`.
pub fn mask_rings(mask: &[u32], width: usize) -> Vec<Ring> {
    let inside: std::collections::HashSet<(i32, i32)> = mask
        .iter()
        .map(|&p| ((p as usize % width) as i32, (p as usize / width) as i32))
        .collect();
    let edges = boundary_edges(&inside);
    let mut out_of: HashMap<Corner, Vec<usize>> = HashMap::new();
    for (i, e) in edges.iter().enumerate() {
        out_of.entry(e.0).or_default().push(i);
    }
    let mut used = vec![false; edges.len()];
    let mut rings = Vec::new();
    for start in 0..edges.len() {
        if used[start] {
            continue;
        }
        rings.push(simplify(&follow(start, &edges, &out_of, &mut used)));
    }
    rings.sort_by(|a, b| {
        a[0][1]
            .total_cmp(&b[0][1])
            .then(a[0][0].total_cmp(&b[0][0]))
    });
    rings
}

/// Directed pixel edges with the interior on a fixed side: per pixel, the sides that border a
/// pixel outside the mask, in the order top, left, bottom, right.
fn boundary_edges(inside: &std::collections::HashSet<Corner>) -> Vec<Edge> {
    let mut pixels: Vec<&(i32, i32)> = inside.iter().collect();
    pixels.sort_by_key(|&&(x, y)| (y, x));
    let mut edges = Vec::new();
    for &&(x, y) in &pixels {
        let out = |dx: i32, dy: i32| !inside.contains(&(x + dx, y + dy));
        if out(0, -1) {
            edges.push(((x + 1, y), (x, y)));
        }
        if out(-1, 0) {
            edges.push(((x, y), (x, y + 1)));
        }
        if out(0, 1) {
            edges.push(((x, y + 1), (x + 1, y + 1)));
        }
        if out(1, 0) {
            edges.push(((x + 1, y + 1), (x + 1, y)));
        }
    }
    edges
}

/// Walks from edge `start` until the ring closes; where two rings touch at a corner it takes
/// the sharper turn, which keeps diagonal neighbours in separate rings (4-connectivity).
fn follow(
    start: usize,
    edges: &[Edge],
    out_of: &HashMap<Corner, Vec<usize>>,
    used: &mut [bool],
) -> Vec<Corner> {
    let mut ring = Vec::new();
    let mut e = start;
    loop {
        used[e] = true;
        let (a, b) = edges[e];
        ring.push(a);
        let d = (b.0 - a.0, b.1 - a.1);
        let next = out_of.get(&b).and_then(|c| {
            c.iter().copied().filter(|&n| !used[n]).min_by_key(|&n| {
                let (p, q) = edges[n];
                d.0 * (q.1 - p.1) - d.1 * (q.0 - p.0)
            })
        });
        match next {
            Some(n) => e = n,
            None => return ring,
        }
    }
}

/// Drops vertices that lie on a straight run.
fn simplify(ring: &[Corner]) -> Ring {
    let n = ring.len();
    (0..n)
        .filter(|&i| {
            let (p, v, q) = (ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]);
            (v.0 - p.0) * (q.1 - v.1) != (v.1 - p.1) * (q.0 - v.0)
        })
        .map(|i| [ring[i].0 as f32, ring[i].1 as f32])
        .collect()
}

/// One ring that covers all `rings` (for formats with one polygon per instance): each ring is
/// entered at its vertex nearest the previous ring's entry and the rings are joined by
/// zero-width bridges between entries, which the even-odd rule cancels (ultralytics' way of
/// merging segments). A rasteriser that also paints polygon edges may add a line of pixels along
/// a bridge; nearest entries keep the bridges short.
pub fn joined(rings: &[Ring]) -> Ring {
    if rings.len() == 1 {
        return rings[0].clone();
    }
    let mut entries: Vec<[f32; 2]> = Vec::new();
    let mut out: Ring = Vec::new();
    for r in rings {
        let start = entries.last().map_or(0, |&[px, py]| {
            (0..r.len())
                .min_by(|&i, &j| {
                    let d = |k: usize| (r[k][0] - px).powi(2) + (r[k][1] - py).powi(2);
                    d(i).total_cmp(&d(j))
                })
                .unwrap_or(0)
        });
        out.extend(r[start..].iter().chain(&r[..start]));
        out.push(r[start]);
        entries.push(r[start]);
    }
    out.extend(entries.iter().rev().skip(1));
    out
}

/// Whether the point is inside `ring` by the even-odd rule.
fn inside_ring(ring: &[[f32; 2]], x: f32, y: f32) -> bool {
    let n = ring.len();
    let mut inside = false;
    for i in 0..n {
        // Endpoints in a fixed order, so that a bridge walked both ways crosses at the same x.
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        let (a, b) = if (a[1], a[0]) <= (b[1], b[0]) {
            (a, b)
        } else {
            (b, a)
        };
        if (a[1] > y) != (b[1] > y) {
            let t = (y - a[1]) / (b[1] - a[1]);
            if x < a[0] + t * (b[0] - a[0]) {
                inside = !inside;
            }
        }
    }
    inside
}

/// Rasterises `rings` by the even-odd rule over all of them (a pixel centre inside an odd number
/// of rings is in) into the pixel indices of a `width` x `height` frame.
pub fn rasterise(rings: &[Ring], width: usize, height: usize) -> Vec<u32> {
    let mut out = Vec::new();
    for r in 0..height {
        for c in 0..width {
            let (x, y) = (c as f32 + 0.5, r as f32 + 0.5);
            if rings.iter().filter(|ring| inside_ring(ring, x, y)).count() % 2 == 1 {
                out.push((r * width + c) as u32);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask(rows: &[&str]) -> (Vec<u32>, usize, usize) {
        let w = rows[0].len();
        let m = rows
            .iter()
            .enumerate()
            .flat_map(|(r, row)| {
                row.bytes()
                    .enumerate()
                    .filter(|(_, b)| *b == b'#')
                    .map(move |(c, _)| (r * w + c) as u32)
            })
            .collect();
        (m, w, rows.len())
    }

    #[test]
    fn one_pixel_is_a_unit_square() {
        let (m, w, _) = mask(&["...", ".#.", "..."]);
        let rings = mask_rings(&m, w);
        assert_eq!(rings.len(), 1);
        let mut v = rings[0].clone();
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(v, vec![[1.0, 1.0], [1.0, 2.0], [2.0, 1.0], [2.0, 2.0]]);
    }

    #[test]
    fn shapes_round_trip_exactly() {
        let shapes: [&[&str]; 4] = [
            &["......", ".####.", ".#..#.", ".####.", "......"], // a ring with a hole
            &["#.....", ".#....", "..##..", "...#.#", "....#."], // diagonal neighbours
            &["##..##", "##..##", "......", "..##..", "..#..."], // three components
            &[".###.", "#####", "#####", ".###.", "..#.."],
        ];
        for rows in shapes {
            let (m, w, h) = mask(rows);
            let rings = mask_rings(&m, w);
            let back = rasterise(&rings, w, h);
            let mut sorted = m.clone();
            sorted.sort();
            assert_eq!(back, sorted, "{rows:?}");
            assert_eq!(rasterise(&[joined(&rings)], w, h), back, "joined {rows:?}");
        }
    }

    #[test]
    fn diagonal_pixels_are_separate_components() {
        let (m, w, _) = mask(&["#.", ".#"]);
        assert_eq!(mask_rings(&m, w).len(), 2);
    }
}
