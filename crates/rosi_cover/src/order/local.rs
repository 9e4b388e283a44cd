//! The heuristic: nearest-neighbour construction, then 2-opt / Or-opt / re-selection local search
//! over neighbour lists with a work queue ("don't look bits"), then iterated local search with
//! segment-swap kicks between spatially near items.
//!
//! The tour is an array of items between two virtual depot positions, `-1` and `n`: position
//! `-1` is the start (or nothing), position `n` the return (or nothing). Edge `p` joins position
//! `p` to `p + 1`, for `p` in `-1..n`.

use std::collections::VecDeque;

use super::{knn, OrderOptions, Problem, TravelCost, DEPOT};

/// Smallest gain counted as an improvement (metres); keeps round-off from cycling.
const EPS: f64 = 1e-10;

/// Chains of up to this many items are moved by Or-opt.
const OR_CHAIN: isize = 3;

/// A reversible change, for undoing a rejected kick.
#[derive(Clone, Copy)]
enum Op {
    /// Positions `i..=j` reversed (self-inverse).
    Rev(usize, usize),
    /// Positions `i..=j` rotated left by `k`.
    RotL(usize, usize, usize),
    /// Item's alternative was the given one.
    Alt(u32, u32),
}

struct Search<'p, 'a, C> {
    p: &'p Problem<'a, C>,
    n: isize,
    /// Item at each position.
    tour: Vec<u32>,
    /// Position of each item.
    pos: Vec<u32>,
    /// Chosen (global) alternative of each item.
    alt: Vec<u32>,
    nb: knn::Neighbours,
    /// The cost is symmetric, so a run may be reversed if all its items have twins.
    symmetric: bool,
    /// Every alternative has a reversed twin (no per-run check needed).
    all_twins: bool,
    /// Whether each item's alternatives all have reversed twins.
    twins: Vec<bool>,
    queue: VecDeque<u32>,
    queued: Vec<bool>,
    journal: Vec<Op>,
    recording: bool,
    len: f64,
    /// Longest chain of 2-opt flips in one Lin–Kernighan step.
    lk_depth: usize,
    /// Kick run length (0: spatial kicks).
    kick_span: usize,
    /// Longest run of positions a move may reverse or shift (array moves cost O(run)).
    max_run: isize,
}

/// Runs the heuristic; returns the chosen global alternatives in tour order.
pub(super) fn solve<C: TravelCost>(p: &Problem<'_, C>, opts: &OrderOptions) -> Vec<u32> {
    let n = p.n_items();
    if n == 0 {
        return Vec::new();
    }
    let nb = knn::k_nearest(&p.pts, &p.pt_item, opts.neighbours.max(1));
    let mut s = Search {
        p,
        n: n as isize,
        tour: Vec::new(),
        pos: vec![0; n],
        alt: vec![0; n],
        nb,
        symmetric: p.cost.is_symmetric(),
        all_twins: p.reversible(),
        twins: item_twins(p),
        queue: VecDeque::with_capacity(n),
        queued: vec![false; n],
        journal: Vec::new(),
        recording: false,
        len: 0.0,
        lk_depth: opts.lk_depth.max(1),
        kick_span: opts.kick_span,
        max_run: opts.max_run.clamp(1, isize::MAX as usize) as isize,
    };
    s.construct();
    for k in 0..n {
        s.push(s.tour[k]);
    }
    s.local_search();
    let kicks = opts
        .kicks_per_item
        .saturating_mul(n)
        .max(opts.min_kicks)
        .min(opts.max_kicks);
    if n >= 3 {
        s.iterate(kicks, opts.seed);
    }
    s.tour.iter().map(|&it| s.alt[it as usize]).collect()
}

/// Nearest-neighbour construction only (for tests: the local search must never be worse).
#[cfg(test)]
pub(super) fn construct_only<C: TravelCost>(p: &Problem<'_, C>, opts: &OrderOptions) -> Vec<u32> {
    let n = p.n_items();
    if n == 0 {
        return Vec::new();
    }
    let mut s = Search {
        p,
        n: n as isize,
        tour: Vec::new(),
        pos: vec![0; n],
        alt: vec![0; n],
        nb: knn::k_nearest(&p.pts, &p.pt_item, opts.neighbours.max(1)),
        symmetric: p.cost.is_symmetric(),
        all_twins: p.reversible(),
        twins: item_twins(p),
        queue: VecDeque::new(),
        queued: vec![false; n],
        journal: Vec::new(),
        recording: false,
        len: 0.0,
        lk_depth: opts.lk_depth.max(1),
        kick_span: opts.kick_span,
        max_run: opts.max_run.clamp(1, isize::MAX as usize) as isize,
    };
    s.construct();
    s.tour.iter().map(|&it| s.alt[it as usize]).collect()
}

/// Whether each item's alternatives all have reversed twins.
fn item_twins<C: TravelCost>(p: &Problem<'_, C>) -> Vec<bool> {
    (0..p.n_items())
        .map(|it| (p.alt_off[it]..p.alt_off[it + 1]).all(|a| p.rev[a as usize] != DEPOT))
        .collect()
}

#[cfg(test)]
thread_local! {
    /// Test counter: LK steps kept at depth two or more.
    pub(super) static LK_DEEP: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// splitmix64: small, seeded, reproducible.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

impl<C: TravelCost> Search<'_, '_, C> {
    /// Exit endpoint at position `q` (the depot outside `0..n`).
    #[inline]
    fn x(&self, q: isize) -> u32 {
        if q < 0 || q >= self.n {
            DEPOT
        } else {
            self.p.exit[self.alt[self.tour[q as usize] as usize] as usize]
        }
    }

    /// Entry endpoint at position `q` (the depot outside `0..n`).
    #[inline]
    fn y(&self, q: isize) -> u32 {
        if q < 0 || q >= self.n {
            DEPOT
        } else {
            self.p.entry[self.alt[self.tour[q as usize] as usize] as usize]
        }
    }

    /// Cost of edge `q` (position `q` to `q + 1`).
    #[inline]
    fn edge(&self, q: isize) -> f64 {
        self.p.link(self.x(q), self.y(q + 1))
    }

    #[inline]
    fn link(&self, a: u32, b: u32) -> f64 {
        self.p.link(a, b)
    }

    /// Whether positions `i..=j` may be reversed.
    fn can_reverse(&self, i: isize, j: isize) -> bool {
        self.symmetric
            && (self.all_twins || (i..=j).all(|q| self.twins[self.tour[q as usize] as usize]))
    }

    fn push(&mut self, item: u32) {
        if !self.queued[item as usize] {
            self.queued[item as usize] = true;
            self.queue.push_back(item);
        }
    }

    /// Pushes the item at position `q`, if `q` is a real position.
    fn push_at(&mut self, q: isize) {
        if q >= 0 && q < self.n {
            self.push(self.tour[q as usize]);
        }
    }

    fn reverse(&mut self, i: usize, j: usize) {
        self.tour[i..=j].reverse();
        for k in i..=j {
            let it = self.tour[k] as usize;
            self.pos[it] = k as u32;
            self.alt[it] = self.p.rev[self.alt[it] as usize];
        }
        if self.recording {
            self.journal.push(Op::Rev(i, j));
        }
    }

    fn rotate_left(&mut self, i: usize, j: usize, k: usize) {
        self.tour[i..=j].rotate_left(k);
        for q in i..=j {
            self.pos[self.tour[q] as usize] = q as u32;
        }
        if self.recording {
            self.journal.push(Op::RotL(i, j, k));
        }
    }

    fn set_alt(&mut self, item: u32, a: u32) {
        if self.recording {
            self.journal.push(Op::Alt(item, self.alt[item as usize]));
        }
        self.alt[item as usize] = a;
    }

    /// Undoes the journal back to `mark` entries.
    fn undo_to(&mut self, mark: usize) {
        let was = self.recording;
        self.recording = false;
        while self.journal.len() > mark {
            let Some(op) = self.journal.pop() else {
                break;
            };
            match op {
                Op::Rev(i, j) => self.reverse(i, j),
                Op::RotL(i, j, k) => {
                    self.tour[i..=j].rotate_right(k);
                    for q in i..=j {
                        self.pos[self.tour[q] as usize] = q as u32;
                    }
                }
                Op::Alt(item, a) => self.alt[item as usize] = a,
            }
        }
        self.recording = was;
    }

    /// Nearest neighbour from the start (or from the lowest entry point without one).
    fn construct(&mut self) {
        let p = self.p;
        let n = p.n_items();
        let mut unvisited: Vec<u32> = (0..n as u32).collect();
        let mut where_: Vec<u32> = (0..n as u32).collect();
        let mut visited = vec![false; n];
        let mut cur = DEPOT;
        self.tour.clear();
        self.len = 0.0;
        while !unvisited.is_empty() {
            let mut pick: Option<u32> = None;
            if cur != DEPOT {
                for &v in self.nb.of(cur) {
                    let it = p.pt_item[v as usize] as usize;
                    if visited[it] {
                        continue;
                    }
                    let r = p.alt_off[it]..p.alt_off[it + 1];
                    if let Some(a) = r.into_iter().find(|&a| p.entry[a as usize] == v) {
                        pick = Some(a);
                        break;
                    }
                }
            }
            let a = pick.unwrap_or_else(|| {
                // Linear scan: the cheapest entry from here (from the lowest point without a
                // start), ties to the lowest alternative.
                let mut best = (f64::INFINITY, u32::MAX);
                for &it in &unvisited {
                    for a in p.alt_off[it as usize]..p.alt_off[it as usize + 1] {
                        let e = p.entry[a as usize];
                        let c = if cur == DEPOT && p.start.is_none() {
                            p.pts[e as usize].z
                        } else {
                            p.link(cur, e)
                        };
                        if c < best.0 || (c == best.0 && a < best.1) {
                            best = (c, a);
                        }
                    }
                }
                best.1
            });
            let it = p.item_of[a as usize];
            self.len += p.link(cur, p.entry[a as usize]);
            cur = p.exit[a as usize];
            visited[it as usize] = true;
            self.pos[it as usize] = self.tour.len() as u32;
            self.alt[it as usize] = a;
            self.tour.push(it);
            let w = where_[it as usize] as usize;
            let last = *unvisited.last().expect("non-empty");
            unvisited.swap_remove(w);
            if last != it {
                where_[last as usize] = w as u32;
            }
        }
        self.len += p.link(cur, DEPOT);
    }

    fn local_search(&mut self) {
        while let Some(a) = self.queue.pop_front() {
            self.queued[a as usize] = false;
            let improved =
                self.try_reselect(a) || (self.symmetric && self.try_lk(a)) || self.try_oropt(a);
            if improved {
                self.push(a);
            }
        }
    }

    /// Best alternative of `a` between its tour neighbours.
    fn try_reselect(&mut self, a: u32) -> bool {
        let p = self.p;
        let i = self.pos[a as usize] as isize;
        let (prev, next) = (self.x(i - 1), self.y(i + 1));
        let cur = self.alt[a as usize];
        let cost = |b: u32| p.link(prev, p.entry[b as usize]) + p.link(p.exit[b as usize], next);
        let mut best = (cost(cur) - EPS, cur);
        for b in p.alt_off[a as usize]..p.alt_off[a as usize + 1] {
            let c = cost(b);
            if c < best.0 {
                best = (c, b);
            }
        }
        if best.1 == cur {
            return false;
        }
        self.len -= cost(cur) - best.0;
        self.set_alt(a, best.1);
        self.push_at(i - 1);
        self.push_at(i + 1);
        true
    }

    /// The endpoint's side: `(is_exit, edge index, partner endpoint)`; `None` if `u` is not a
    /// current endpoint of its item.
    fn side(&self, u: u32) -> Option<(bool, isize, u32)> {
        let j = self.pos[self.p.pt_item[u as usize] as usize] as isize;
        if u == self.x(j) {
            Some((true, j, self.y(j + 1)))
        } else if u == self.y(j) {
            Some((false, j - 1, self.x(j - 1)))
        } else {
            None
        }
    }

    /// Lin–Kernighan-style chain of 2-opt flips from both ends of `a` (depth `lk_depth`,
    /// breadth 1: the best flip at each level), keeping the best prefix of the chain.
    fn try_lk(&mut self, a: u32) -> bool {
        let p = self.p;
        let i = self.pos[a as usize] as isize;
        for start in [self.x(i), self.y(i)] {
            let was = self.recording;
            self.recording = true;
            let mark = self.journal.len();
            let mut total = 0.0;
            let mut best = (EPS, mark);
            let mut touched: Vec<isize> = Vec::new();
            let mut used: Vec<u32> = vec![a];
            let mut u = start;
            for _ in 0..self.lk_depth {
                let Some((exit_side, e_u, _)) = self.side(u) else {
                    break;
                };
                let gstar = total + self.edge(e_u);
                let iu = self.pos[p.pt_item[u as usize] as usize] as isize;
                let ends = [self.x(self.n - 1), self.y(0)];
                let list = self.nb.of(u);
                let cut = list
                    .iter()
                    .position(|&v| gstar - self.link(u, v) <= EPS)
                    .unwrap_or(list.len());
                // (flip gain, lo, hi, next u)
                let mut pick: Option<(f64, isize, isize, u32)> = None;
                let mut b_pick = a;
                for &v in list[..cut].iter().chain(ends.iter()) {
                    let b = p.pt_item[v as usize];
                    if used.contains(&b) {
                        continue;
                    }
                    let j = self.pos[b as usize] as isize;
                    let (lo, hi, t4) = if exit_side {
                        if v != self.x(j) {
                            continue;
                        }
                        (iu.min(j), iu.max(j), self.y(j + 1))
                    } else {
                        if v != self.y(j) {
                            continue;
                        }
                        (iu.min(j) - 1, iu.max(j) - 1, self.x(j - 1))
                    };
                    if lo >= hi || hi - lo > self.max_run || gstar - self.link(u, v) <= EPS {
                        continue;
                    }
                    let gain = self.edge(lo) + self.edge(hi)
                        - self.link(self.x(lo), self.x(hi))
                        - self.link(self.y(lo + 1), self.y(hi + 1));
                    if pick.is_none_or(|q| gain > q.0) && self.can_reverse(lo + 1, hi) {
                        pick = Some((gain, lo, hi, t4));
                        b_pick = b;
                    }
                }
                let Some((gain, lo, hi, t4)) = pick else {
                    break;
                };
                self.reverse((lo + 1) as usize, hi as usize);
                total += gain;
                touched.extend([lo, lo + 1, hi, hi + 1]);
                used.push(b_pick);
                if total > best.0 {
                    best = (total, self.journal.len());
                }
                if t4 == DEPOT {
                    break;
                }
                u = t4;
            }
            #[cfg(test)]
            if best.1 > mark + 1 {
                LK_DEEP.with(|c| c.set(c.get() + 1));
            }
            self.undo_to(best.1);
            if !was {
                self.journal.truncate(mark);
            }
            self.recording = was;
            if best.1 > mark {
                self.len -= best.0;
                touched.sort_unstable();
                touched.dedup();
                for q in touched {
                    self.push_at(q);
                }
                return true;
            }
        }
        false
    }

    /// Or-opt: move a chain of up to three items containing `a` elsewhere, either way round.
    fn try_oropt(&mut self, a: u32) -> bool {
        let p = self.p;
        let i = self.pos[a as usize] as isize;
        let n = self.n;
        let ends = [self.x(n - 1), self.y(0)];
        // (gain, s, e, insert after jj, reversed)
        let mut best = (EPS, 0_isize, 0_isize, 0_isize, false);
        for len in 1..=OR_CHAIN {
            for s in (i - len + 1)..=i {
                let e = s + len - 1;
                if s < 0 || e >= n {
                    continue;
                }
                let g0 = self.edge(s - 1) + self.edge(e) - self.link(self.x(s - 1), self.y(e + 1));
                if g0 <= best.0 {
                    continue;
                }
                let (first, last) = (self.y(s), self.x(e));
                for from_first in [true, false] {
                    let u = if from_first { first } else { last };
                    let list = self.nb.of(u);
                    let cut = list
                        .iter()
                        .position(|&v| self.link(u, v) >= g0)
                        .unwrap_or(list.len());
                    for &v in list[..cut].iter().chain(ends.iter()) {
                        let b = p.pt_item[v as usize];
                        let j = self.pos[b as usize] as isize;
                        if (s..=e).contains(&j) {
                            continue;
                        }
                        let is_exit = v == self.x(j);
                        if !is_exit && v != self.y(j) {
                            continue;
                        }
                        // Exit of item j next to `first`: forward after j; entry next to
                        // `first`: reversed before j; mirrored for `last`.
                        let (jj, rev) = match (from_first, is_exit) {
                            (true, true) => (j, false),
                            (true, false) => (j - 1, true),
                            (false, false) => (j - 1, false),
                            (false, true) => (j, true),
                        };
                        if (s - 1..=e).contains(&jj) || (jj - s).abs() > self.max_run {
                            continue;
                        }
                        let (xj, yj) = (self.x(jj), self.y(jj + 1));
                        let add = if rev {
                            self.link(xj, last) + self.link(first, yj)
                        } else {
                            self.link(xj, first) + self.link(last, yj)
                        };
                        let gain = g0 - (add - self.edge(jj));
                        if gain > best.0 && (!rev || self.can_reverse(s, e)) {
                            best = (gain, s, e, jj, rev);
                        }
                    }
                }
            }
        }
        // A single item may also change its alternative where it lands: candidates from every
        // endpoint of the item, not only the current ones.
        let mut best_alt = DEPOT;
        let g0 = self.edge(i - 1) + self.edge(i) - self.link(self.x(i - 1), self.y(i + 1));
        if g0 > best.0 {
            let alts = p.alt_off[a as usize]..p.alt_off[a as usize + 1];
            for u in p.pt_off[a as usize]..p.pt_off[a as usize + 1] {
                let list = self.nb.of(u);
                let cut = list
                    .iter()
                    .position(|&v| self.link(u, v) >= g0)
                    .unwrap_or(list.len());
                for &v in list[..cut].iter().chain(ends.iter()) {
                    let b = p.pt_item[v as usize];
                    let j = self.pos[b as usize] as isize;
                    if j == i {
                        continue;
                    }
                    let jj = if v == self.x(j) {
                        j
                    } else if v == self.y(j) {
                        j - 1
                    } else {
                        continue;
                    };
                    if (i - 1..=i).contains(&jj) || (jj - i).abs() > self.max_run {
                        continue;
                    }
                    let (xj, yj) = (self.x(jj), self.y(jj + 1));
                    let base = g0 + self.edge(jj);
                    for c in alts.clone() {
                        let add =
                            self.link(xj, p.entry[c as usize]) + self.link(p.exit[c as usize], yj);
                        let gain = base - add;
                        if gain > best.0 {
                            best = (gain, i, i, jj, false);
                            best_alt = c;
                        }
                    }
                }
            }
        }
        let (gain, s, e, jj, rev) = best;
        if gain <= EPS {
            return false;
        }
        if best_alt != DEPOT {
            self.set_alt(a, best_alt);
        }
        let len = e - s + 1;
        let (old_prev, old_next) = (s - 1, e + 1);
        let cs = if jj > e {
            self.push_at(old_prev);
            self.push_at(old_next);
            self.rotate_left(s as usize, jj as usize, len as usize);
            jj - len + 1
        } else {
            self.push_at(old_prev);
            self.push_at(old_next);
            let span = e - jj;
            self.rotate_left((jj + 1) as usize, e as usize, (span - len) as usize);
            jj + 1
        };
        if rev {
            self.reverse(cs as usize, (cs + len - 1) as usize);
        }
        self.len -= gain;
        for q in (cs - 1)..=(cs + len) {
            self.push_at(q);
        }
        true
    }

    /// Three cut positions `p1 < p2 < p3` for a segment swap: three spatially near items, or
    /// (with `kick_span > 0`, every other kick at random) two adjacent random runs of at most
    /// `kick_span` items each.
    fn kick_points(&self, rng: &mut Rng) -> Option<[isize; 3]> {
        let p = self.p;
        let n = p.n_items();
        if self.kick_span > 0 && rng.next() & 1 == 0 {
            let p1 = rng.below(n) as isize - 1;
            let p2 = p1 + 1 + rng.below(self.kick_span) as isize;
            let p3 = p2 + 1 + rng.below(self.kick_span) as isize;
            return (p3 < self.n).then_some([p1, p2, p3]);
        }
        let a = rng.below(n) as u32;
        let near = |it: u32, rng: &mut Rng| -> Option<u32> {
            let i = self.pos[it as usize] as isize;
            let u = if rng.next() & 1 == 0 {
                self.x(i)
            } else {
                self.y(i)
            };
            let l = self.nb.of(u);
            if l.is_empty() {
                return None;
            }
            Some(p.pt_item[l[rng.below(l.len())] as usize])
        };
        let b = near(a, rng)?;
        let c = near(if rng.next() & 1 == 0 { a } else { b }, rng)?;
        let mut q = [
            self.pos[a as usize] as isize,
            self.pos[b as usize] as isize,
            self.pos[c as usize] as isize,
        ];
        q.sort_unstable();
        (q[0] < q[1] && q[1] < q[2] && q[2] - q[0] <= self.max_run).then_some(q)
    }

    /// Iterated local search: segment swap between three spatially near items, repair, keep if
    /// shorter, else undo.
    fn iterate(&mut self, kicks: usize, seed: u64) {
        let mut rng = Rng(seed);
        for _ in 0..kicks {
            let Some([p1, p2, p3]) = self.kick_points(&mut rng) else {
                continue;
            };
            let delta = self.link(self.x(p1), self.y(p2 + 1))
                + self.link(self.x(p3), self.y(p1 + 1))
                + self.link(self.x(p2), self.y(p3 + 1))
                - self.edge(p1)
                - self.edge(p2)
                - self.edge(p3);
            let old = self.len;
            self.journal.clear();
            self.recording = true;
            self.rotate_left((p1 + 1) as usize, p3 as usize, (p2 - p1) as usize);
            self.len += delta;
            // After the swap the cut points sit at p1, p1 + (p3 - p2), p3.
            let mid = p1 + (p3 - p2);
            for r in [p1, p1 + 1, mid, mid + 1, p3, p3 + 1] {
                self.push_at(r);
            }
            self.local_search();
            if self.len < old - EPS {
                self.recording = false;
                self.journal.clear();
            } else {
                self.undo_to(0);
                self.len = old;
            }
        }
        self.recording = false;
    }
}
