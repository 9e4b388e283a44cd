//! Rasters of neighbouring patches whose strokes continue each other, run as one.
//!
//! The four sides of a box each get strokes that run past their vertical edges; with an even
//! stroke count a patch is left at the edge where it was entered, so a patch-by-patch tour
//! crosses a face at least once. When every stroke of one raster ends next to the start of the
//! matching stroke of another (in sweep order, either raster possibly run backwards), the two
//! form one [`Chain`]: each of its strokes passes over both patches in turn, with a short
//! tool-off hop between them. The box's sides become rings, the disc's two half side bands one
//! band.

use rosi_core::path::PathPoint;
use rosi_core::PatchId;

use crate::raster::PatchRaster;

/// One patch's part of a chain stroke.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Piece {
    pub patch: PatchId,
    pub points: Vec<PathPoint>,
}

/// Strokes that each run over the same sequence of patches; a raster alone is a chain of one.
/// Every stroke has at least one piece and every piece at least one point, except the empty
/// inner strokes the clearance pass may leave in a single raster.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Chain {
    pub strokes: Vec<Vec<Piece>>,
    /// Whether every stroke also ends next to its own start (a ring, e.g. round a box), so
    /// that it may start at any of its pieces ([`Chain::rotated`]).
    pub closed: bool,
}

impl Chain {
    fn of(raster: &PatchRaster) -> Self {
        Self {
            strokes: raster
                .strokes
                .iter()
                .map(|s| {
                    vec![Piece {
                        patch: raster.patch,
                        points: s.clone(),
                    }]
                })
                .collect(),
            closed: false,
        }
    }

    /// The pieces per stroke (1 for a raster alone).
    pub fn members(&self) -> usize {
        self.strokes.first().map_or(1, Vec::len)
    }

    /// The ring started at its `k`-th piece (the chain itself when it is not closed).
    pub fn rotated(&self, k: usize) -> Self {
        let mut c = self.clone();
        if self.closed {
            for s in &mut c.strokes {
                let n = s.len();
                s.rotate_left(k % n.max(1));
            }
        }
        c
    }

    /// Every stroke run backwards (the sweep order kept).
    fn reverse_strokes(&mut self) {
        for s in &mut self.strokes {
            reverse_stroke(s);
        }
    }

    fn end(&self, j: usize) -> Option<&PathPoint> {
        self.strokes[j].last().and_then(|p| p.points.last())
    }
}

/// A chain stroke run backwards: its pieces in reverse order, each reversed.
pub(crate) fn reverse_stroke(s: &mut [Piece]) {
    s.reverse();
    for p in s.iter_mut() {
        p.points.reverse();
    }
}

/// The rasters as chains: in raster order, each unchained raster starts a chain that is grown
/// at its end, then at its start, by the unchained raster (lowest index first among equals)
/// with the same stroke count whose strokes, in some sweep order and direction, start within
/// `max_gap` (m) of the chain's stroke ends — the one with the smallest largest gap. A raster
/// with an empty stroke is not chained. `max_gap ≤ 0` keeps every raster alone.
pub(crate) fn chains(rasters: &[PatchRaster], max_gap: f64) -> Vec<Chain> {
    let chainable = |r: &PatchRaster| r.strokes.iter().all(|s| !s.is_empty());
    let mut used = vec![false; rasters.len()];
    let mut out = Vec::new();
    for i in 0..rasters.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let mut chain = Chain::of(&rasters[i]);
        if max_gap > 0.0 && chainable(&rasters[i]) {
            for pass in 0..2 {
                while let Some((k, next)) = best_next(&chain, rasters, &used, max_gap) {
                    used[k] = true;
                    for (s, piece) in chain.strokes.iter_mut().zip(next) {
                        s.push(piece);
                    }
                }
                if pass == 0 {
                    // Grow at the start: the chain run backwards grows at its end.
                    chain.reverse_strokes();
                }
            }
            chain.reverse_strokes();
            chain.closed = chain.members() >= 2
                && chain.strokes.iter().all(|s| {
                    let (Some(a), Some(b)) = (
                        s.last().and_then(|p| p.points.last()),
                        s.first().and_then(|p| p.points.first()),
                    ) else {
                        return false;
                    };
                    (b.tcp - a.tcp).norm() <= max_gap
                });
        }
        out.push(chain);
    }
    out
}

/// The unchained raster that continues `chain` best, with its strokes in the chain's order.
fn best_next(
    chain: &Chain,
    rasters: &[PatchRaster],
    used: &[bool],
    max_gap: f64,
) -> Option<(usize, Vec<Piece>)> {
    let n = chain.strokes.len();
    let mut best: Option<(f64, usize, Vec<Piece>)> = None;
    for (k, r) in rasters.iter().enumerate() {
        if used[k] || r.strokes.len() != n || r.strokes.iter().any(Vec::is_empty) {
            continue;
        }
        for (reverse_sweep, reverse_dir) in
            [(false, false), (false, true), (true, false), (true, true)]
        {
            let stroke = |j: usize| &r.strokes[if reverse_sweep { n - 1 - j } else { j }];
            let start = |j: usize| {
                let s = stroke(j);
                if reverse_dir {
                    s.last()
                } else {
                    s.first()
                }
            };
            let mut worst = 0.0_f64;
            for j in 0..n {
                match (chain.end(j), start(j)) {
                    (Some(a), Some(b)) => worst = worst.max((b.tcp - a.tcp).norm()),
                    _ => worst = f64::INFINITY,
                }
                if worst > max_gap {
                    break;
                }
            }
            if worst <= max_gap && best.as_ref().is_none_or(|b| worst < b.0) {
                let pieces = (0..n)
                    .map(|j| {
                        let mut points = stroke(j).clone();
                        if reverse_dir {
                            points.reverse();
                        }
                        Piece {
                            patch: r.patch,
                            points,
                        }
                    })
                    .collect();
                best = Some((worst, k, pieces));
            }
        }
    }
    best.map(|(_, k, p)| (k, p))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;
    use rosi_core::math::{Point3, Vector3};

    fn stroke(a: Point3, b: Point3) -> Vec<PathPoint> {
        [a, b]
            .into_iter()
            .map(|p| PathPoint {
                tcp: p,
                dir: Vector3::z(),
                surface: p,
                on_part: true,
            })
            .collect()
    }

    fn raster(patch: u32, strokes: Vec<Vec<PathPoint>>) -> PatchRaster {
        PatchRaster {
            patch: PatchId(patch),
            strokes,
        }
    }

    fn p(x: f64, y: f64) -> Point3 {
        Point3::new(x, y, 0.0)
    }

    #[test]
    fn strokes_that_continue_each_other_become_one_chain_either_way_round() {
        // Patch 0 runs x 0 → 1 at y 0 and y 1; patch 1 continues at x 1.01 → 2, but is stored
        // backwards and in the other sweep order; patch 2 is too far away.
        let a = raster(
            0,
            vec![
                stroke(p(0.0, 0.0), p(1.0, 0.0)),
                stroke(p(0.0, 1.0), p(1.0, 1.0)),
            ],
        );
        let b = raster(
            1,
            vec![
                stroke(p(2.0, 1.0), p(1.01, 1.0)),
                stroke(p(2.0, 0.0), p(1.01, 0.0)),
            ],
        );
        let c = raster(
            2,
            vec![
                stroke(p(5.0, 0.0), p(6.0, 0.0)),
                stroke(p(5.0, 1.0), p(6.0, 1.0)),
            ],
        );
        let got = chains(&[b.clone(), c.clone(), a.clone()], 0.05);
        assert_eq!(got.len(), 2);
        let ring = &got[0];
        assert_eq!(ring.strokes.len(), 2);
        for s in &ring.strokes {
            let patches: Vec<u32> = s.iter().map(|q| q.patch.0).collect();
            assert_eq!(patches.len(), 2);
            // Consecutive pieces meet within the gap.
            let gap = (s[1].points[0].tcp - s[0].points.last().unwrap().tcp).norm();
            assert!(gap <= 0.05, "{gap}");
        }
        assert!(!ring.closed, "its far ends are a metre apart");
        assert_eq!(got[1].strokes, Chain::of(&c).strokes);
        // With no gap allowed every raster is its own chain, unchanged.
        let alone = chains(&[a.clone(), b.clone()], 0.0);
        assert_eq!(alone, vec![Chain::of(&a), Chain::of(&b)]);
        // One stroke that does not continue keeps the rasters apart.
        let mut b2 = b;
        b2.strokes[0] = stroke(p(2.0, 1.0), p(1.2, 1.0));
        assert_eq!(chains(&[a, b2], 0.05).len(), 2);
    }

    #[test]
    fn a_ring_round_a_square_is_closed_and_may_start_at_any_side() {
        // Four sides of a unit square, one stroke each, every stroke ending 0.02 before the next
        // side's start, given out of order and partly backwards.
        let c = [p(0.0, 0.0), p(1.0, 0.0), p(1.0, 1.0), p(0.0, 1.0)];
        let side = |k: usize, back: bool| {
            let (a, b) = (c[k], c[(k + 1) % 4]);
            let t = (b - a) * 0.01;
            let s = stroke(a + t, b - t);
            raster(
                k as u32,
                vec![if back {
                    s.into_iter().rev().collect()
                } else {
                    s
                }],
            )
        };
        let sides = [side(2, true), side(0, false), side(3, false), side(1, true)];
        let got = chains(&sides, 0.05);
        assert_eq!(got.len(), 1);
        let ring = &got[0];
        assert!(ring.closed);
        assert_eq!(ring.members(), 4);
        let order = |r: &Chain| r.strokes[0].iter().map(|q| q.patch.0).collect::<Vec<_>>();
        let first = order(ring);
        for k in 0..4 {
            let turned = ring.rotated(k);
            let o = order(&turned);
            assert_eq!(o[0], first[k]);
            // The same cyclic sequence.
            assert!((0..4).all(|i| o[i] == first[(k + i) % 4]));
        }
        // An open chain does not rotate.
        let open = chains(&sides[..3], 0.05);
        assert_eq!(open.len(), 1);
        assert!(!open[0].closed);
        assert_eq!(open[0].rotated(1), open[0]);
    }
}
