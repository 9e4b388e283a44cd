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
    /// The tour as a cycle of `n + 1` slots: every item once and the depot ([`DEPOT`]).
    /// Tour position `q` (`-1..=n`, both ends the depot) is the slot `q + 1` steps after the
    /// depot's, forwards or (with `backwards`) backwards.
    cyc: Vec<u32>,
    /// Slot of each item.
    slot_of: Vec<u32>,
    /// Slot of the depot.
    depot_slot: usize,
    /// Whether the tour is read backwards through the slots.
    backwards: bool,
    /// Chosen (global) alternative of each item in the slots' forward direction (its twin
    /// when read backwards).
    phys_alt: Vec<u32>,
    /// A reversal may flip the complementary side instead (when shorter): the cost is
    /// symmetric, every alternative has a twin and the depot's two legs cost the same either
    /// way (a closed tour, or no start point).
    flip_either_side: bool,
    /// Scratch buffer of rotations.
    scratch: Vec<u32>,
    /// Scratch buffers of [`Self::try_lk`].
    lk: LkScratch,
    nb: knn::Neighbours,
    /// `nb_cost[nb_off[u] + k]` is the travel cost from endpoint `u` to its `k`-th neighbour.
    nb_cost: Vec<f64>,
    /// Offsets into `nb_cost` per endpoint.
    nb_off: Vec<u32>,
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
    /// Alternatives tried for the first flip of a chain.
    lk_breadth: usize,
    /// Kicks accepted up to this fraction of the mean leg longer.
    accept_worse: f64,
    /// Kick run length (0: spatial kicks).
    kick_span: usize,
    /// Longest run of positions a move may reverse or shift (array moves cost O(run)).
    max_run: isize,
}

impl<'p, 'a, C: TravelCost> Search<'p, 'a, C> {
    /// A search over `p` (at least one item) before construction.
    fn new(p: &'p Problem<'a, C>, opts: &OrderOptions) -> Self {
        let n = p.n_items();
        let nb = knn::k_nearest(&p.pts, &p.pt_item, opts.neighbours.max(1));
        let (nb_cost, nb_off) = neighbour_costs(p, &nb);
        Search {
            p,
            n: n as isize,
            cyc: Vec::new(),
            slot_of: vec![0; n],
            depot_slot: 0,
            backwards: false,
            phys_alt: vec![0; n],
            flip_either_side: p.reversible() && (p.ret || p.start.is_none()),
            scratch: Vec::new(),
            lk: LkScratch::default(),
            nb,
            nb_cost,
            nb_off,
            symmetric: p.cost.is_symmetric(),
            all_twins: p.reversible(),
            twins: item_twins(p),
            queue: VecDeque::with_capacity(n),
            queued: vec![false; n],
            journal: Vec::new(),
            recording: false,
            len: 0.0,
            lk_depth: opts.lk_depth.max(1),
            lk_breadth: opts.lk_breadth.max(1),
            accept_worse: opts.accept_worse.max(0.0),
            kick_span: opts.kick_span,
            max_run: opts.max_run.clamp(1, isize::MAX as usize) as isize,
        }
    }
}

/// A candidate 2-opt flip of an LK chain: `(gain, lo, hi, next u, item of v)`.
type LkMove = (f64, isize, isize, u32, u32);

/// Reused buffers of the LK chains (no allocation per attempt).
#[derive(Default)]
struct LkScratch {
    firsts: Vec<LkMove>,
    moves: Vec<LkMove>,
    flips: Vec<(isize, isize)>,
    used: Vec<u32>,
}

/// Runs the heuristic; returns the chosen global alternatives in tour order.
pub(super) fn solve<C: TravelCost>(p: &Problem<'_, C>, opts: &OrderOptions) -> Vec<u32> {
    let n = p.n_items();
    if n == 0 {
        return Vec::new();
    }
    let mut s = Search::new(p, opts);
    s.construct();
    for k in 0..n {
        s.push(s.item_at(k as isize));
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
    let res = s.result();
    debug_assert!(
        (s.len - p.length(&res)).abs() <= 1e-6 * (1.0 + s.len.abs()),
        "tracked length {} vs tour length {}",
        s.len,
        p.length(&res)
    );
    res
}

/// Nearest-neighbour construction only (for tests: the local search must never be worse).
#[cfg(test)]
pub(super) fn construct_only<C: TravelCost>(p: &Problem<'_, C>, opts: &OrderOptions) -> Vec<u32> {
    if p.n_items() == 0 {
        return Vec::new();
    }
    let mut s = Search::new(p, opts);
    s.construct();
    s.result()
}

/// The travel cost from every endpoint to each of its neighbours, flat, with offsets.
fn neighbour_costs<C: TravelCost>(
    p: &Problem<'_, C>,
    nb: &knn::Neighbours,
) -> (Vec<f64>, Vec<u32>) {
    let mut cost = Vec::new();
    let mut off = Vec::with_capacity(p.pts.len() + 1);
    off.push(0);
    for u in 0..p.pts.len() as u32 {
        cost.extend(nb.of(u).iter().map(|&v| p.link(u, v)));
        off.push(cost.len() as u32);
    }
    (cost, off)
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
            self.p.exit[self.alt_of(self.item_at(q)) as usize]
        }
    }

    /// Entry endpoint at position `q` (the depot outside `0..n`).
    #[inline]
    fn y(&self, q: isize) -> u32 {
        if q < 0 || q >= self.n {
            DEPOT
        } else {
            self.p.entry[self.alt_of(self.item_at(q)) as usize]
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
        self.symmetric && (self.all_twins || (i..=j).all(|q| self.twins[self.item_at(q) as usize]))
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
            self.push(self.item_at(q));
        }
    }

    /// The costs from `u` to its neighbours, in [`knn::Neighbours::of`] order.
    #[inline]
    fn nb_costs(&self, u: u32) -> &[f64] {
        &self.nb_cost[self.nb_off[u as usize] as usize..self.nb_off[u as usize + 1] as usize]
    }

    /// Slots in the cycle.
    #[inline]
    fn m(&self) -> usize {
        self.n as usize + 1
    }

    /// The slot of tour position `q` (`-1..=n`).
    #[inline]
    fn slot(&self, q: isize) -> usize {
        let m = self.m();
        // q + 1 is in 0..=m; m is the depot again.
        let k = (q + 1) as usize;
        let k = if k >= m { k - m } else { k };
        let s = if self.backwards {
            self.depot_slot + m - k
        } else {
            self.depot_slot + k
        };
        if s >= m {
            s - m
        } else {
            s
        }
    }

    /// The item at position `q` (`0..n`).
    #[inline]
    fn item_at(&self, q: isize) -> u32 {
        self.cyc[self.slot(q)]
    }

    /// The position of `item`.
    #[inline]
    fn pos_of(&self, item: u32) -> isize {
        let (m, s, d) = (
            self.m(),
            self.slot_of[item as usize] as usize,
            self.depot_slot,
        );
        let k = if self.backwards { d + m - s } else { s + m - d };
        let k = if k >= m { k - m } else { k };
        k as isize - 1
    }

    /// The chosen (global) alternative of `item` in tour direction.
    #[inline]
    fn alt_of(&self, item: u32) -> u32 {
        let a = self.phys_alt[item as usize];
        if self.backwards {
            self.p.rev[a as usize]
        } else {
            a
        }
    }

    fn put_alt(&mut self, item: u32, a: u32) {
        self.phys_alt[item as usize] = if self.backwards {
            self.p.rev[a as usize]
        } else {
            a
        };
    }

    /// Starts the cycle from a tour (items in order) and their alternatives.
    fn load(&mut self, tour: &[u32], alts: &[u32]) {
        self.cyc.clear();
        self.cyc.push(DEPOT);
        self.cyc.extend_from_slice(tour);
        self.depot_slot = 0;
        self.backwards = false;
        for (k, &it) in tour.iter().enumerate() {
            self.slot_of[it as usize] = (k + 1) as u32;
        }
        self.phys_alt.copy_from_slice(alts);
    }

    /// The chosen alternatives in tour order.
    fn result(&self) -> Vec<u32> {
        (0..self.n).map(|q| self.alt_of(self.item_at(q))).collect()
    }

    /// Reverses `count` slots read in tour direction from slot `s0` (the depot may be among
    /// them): contents swapped end for end, every item then runs the other way.
    fn flip_slots(&mut self, s0: usize, count: usize) {
        if count == 0 {
            return;
        }
        let m = self.m();
        let (fwd, back) = if self.backwards {
            (m - 1, 1)
        } else {
            (1, m - 1)
        };
        let step = |s: usize, d: usize| if s + d >= m { s + d - m } else { s + d };
        let mut a = s0;
        let mut b = if self.backwards {
            (s0 + m - (count - 1)) % m
        } else {
            (s0 + count - 1) % m
        };
        for _ in 0..count / 2 {
            self.cyc.swap(a, b);
            a = step(a, fwd);
            b = step(b, back);
        }
        let mut q = s0;
        for _ in 0..count {
            let v = self.cyc[q];
            if v == DEPOT {
                self.depot_slot = q;
            } else {
                self.slot_of[v as usize] = q as u32;
                let pa = self.phys_alt[v as usize];
                self.phys_alt[v as usize] = self.p.rev[pa as usize];
            }
            q = step(q, fwd);
        }
    }

    /// Reverses positions `i..=j`. With [`Self::flip_either_side`] the shorter side of the
    /// cycle is flipped: flipping the other side (through the depot) and reading the cycle the
    /// other way round gives the same tour.
    fn reverse(&mut self, i: usize, j: usize) {
        let len = j - i + 1;
        let m = self.m();
        if self.flip_either_side && 2 * len > m {
            let s0 = self.slot(j as isize + 1);
            self.flip_slots(s0, m - len);
            self.backwards = !self.backwards;
        } else {
            let s0 = self.slot(i as isize);
            self.flip_slots(s0, len);
        }
        if self.recording {
            self.journal.push(Op::Rev(i, j));
        }
    }

    /// Rotates positions `i..=j` left by `k` (right with `left == false`).
    fn rotate(&mut self, i: usize, j: usize, k: usize, left: bool) {
        let mut buf = std::mem::take(&mut self.scratch);
        buf.clear();
        buf.extend((i..=j).map(|q| self.item_at(q as isize)));
        if left {
            buf.rotate_left(k);
        } else {
            buf.rotate_right(k);
        }
        for (q, &it) in (i..=j).zip(buf.iter()) {
            let s = self.slot(q as isize);
            self.cyc[s] = it;
            self.slot_of[it as usize] = s as u32;
        }
        self.scratch = buf;
    }

    fn rotate_left(&mut self, i: usize, j: usize, k: usize) {
        self.rotate(i, j, k, true);
        if self.recording {
            self.journal.push(Op::RotL(i, j, k));
        }
    }

    fn set_alt(&mut self, item: u32, a: u32) {
        if self.recording {
            self.journal.push(Op::Alt(item, self.alt_of(item)));
        }
        self.put_alt(item, a);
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
                Op::RotL(i, j, k) => self.rotate(i, j, k, false),
                Op::Alt(item, a) => self.put_alt(item, a),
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
        let mut tour: Vec<u32> = Vec::with_capacity(n);
        let mut alts = vec![0_u32; n];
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
            alts[it as usize] = a;
            tour.push(it);
            let w = where_[it as usize] as usize;
            let last = *unvisited.last().expect("non-empty");
            unvisited.swap_remove(w);
            if last != it {
                where_[last as usize] = w as u32;
            }
        }
        self.len += p.link(cur, DEPOT);
        self.load(&tour, &alts);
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
        let i = self.pos_of(a);
        let (prev, next) = (self.x(i - 1), self.y(i + 1));
        let cur = self.alt_of(a);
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

    /// The item and its alternative at position `q` (`0..n`) of the tour as it would be after
    /// the pending `flips` (each reverses positions `lo..=hi`, in order).
    #[inline]
    fn v_at(&self, flips: &[(isize, isize)], q: isize) -> (u32, u32) {
        let mut r = q;
        let mut odd = false;
        for &(lo, hi) in flips.iter().rev() {
            if lo <= r && r <= hi {
                r = lo + hi - r;
                odd = !odd;
            }
        }
        let it = self.item_at(r);
        let a = self.alt_of(it);
        (it, if odd { self.p.rev[a as usize] } else { a })
    }

    /// [`Self::x`] after the pending `flips`.
    #[inline]
    fn vx(&self, flips: &[(isize, isize)], q: isize) -> u32 {
        if q < 0 || q >= self.n {
            DEPOT
        } else {
            self.p.exit[self.v_at(flips, q).1 as usize]
        }
    }

    /// [`Self::y`] after the pending `flips`.
    #[inline]
    fn vy(&self, flips: &[(isize, isize)], q: isize) -> u32 {
        if q < 0 || q >= self.n {
            DEPOT
        } else {
            self.p.entry[self.v_at(flips, q).1 as usize]
        }
    }

    /// [`Self::edge`] after the pending `flips`.
    #[inline]
    fn vedge(&self, flips: &[(isize, isize)], q: isize) -> f64 {
        self.p.link(self.vx(flips, q), self.vy(flips, q + 1))
    }

    /// The position of `item` after the pending `flips`.
    #[inline]
    fn vpos(&self, flips: &[(isize, isize)], item: u32) -> isize {
        let mut r = self.pos_of(item);
        for &(lo, hi) in flips {
            if lo <= r && r <= hi {
                r = lo + hi - r;
            }
        }
        r
    }

    /// The endpoint's side after the pending `flips`: `(is_exit, edge index, partner
    /// endpoint)`; `None` if `u` is not a current endpoint of its item.
    fn vside(&self, flips: &[(isize, isize)], u: u32) -> Option<(bool, isize, u32)> {
        let j = self.vpos(flips, self.p.pt_item[u as usize]);
        if u == self.vx(flips, j) {
            Some((true, j, self.vy(flips, j + 1)))
        } else if u == self.vy(flips, j) {
            Some((false, j - 1, self.vx(flips, j - 1)))
        } else {
            None
        }
    }

    /// Whether positions `i..=j` may be reversed after the pending `flips`.
    fn v_can_reverse(&self, flips: &[(isize, isize)], i: isize, j: isize) -> bool {
        self.symmetric
            && (self.all_twins || (i..=j).all(|q| self.twins[self.v_at(flips, q).0 as usize]))
    }

    /// The 2-opt flips that join endpoint `u` to one of its candidate neighbours on the
    /// virtual tour (the array plus `flips`), with a positive partial gain `total + g1 −
    /// c(u, v)`: `(flip gain, lo, hi, next u, item of v)`, in candidate order.
    fn lk_moves(
        &self,
        flips: &[(isize, isize)],
        used: &[u32],
        u: u32,
        total: f64,
        out: &mut Vec<LkMove>,
    ) {
        out.clear();
        let p = self.p;
        let Some((exit_side, e_u, partner)) = self.vside(flips, u) else {
            return;
        };
        let g1 = self.vedge(flips, e_u);
        let gstar = total + g1;
        let iu = self.vpos(flips, p.pt_item[u as usize]);
        let ends = [self.vx(flips, self.n - 1), self.vy(flips, 0)];
        let list = self.nb.of(u);
        let costs = self.nb_costs(u);
        let cut = costs
            .iter()
            .position(|&c| gstar - c <= EPS)
            .unwrap_or(list.len());
        let ends = ends.map(|v| (v, self.link(u, v)));
        let cands = list[..cut]
            .iter()
            .copied()
            .zip(costs[..cut].iter().copied());
        for (v, c_uv) in cands.chain(ends) {
            let b = p.pt_item[v as usize];
            if used.contains(&b) {
                continue;
            }
            let j = self.vpos(flips, b);
            let alt_b = self.v_at(flips, j).1 as usize;
            // The flip replaces edges (u, partner) and (v, t4) by (u, v) and (partner, t4);
            // the link directions are those of the array after the flip.
            let (lo, hi, t4, e2, xl, xh, yl, yh);
            if exit_side {
                if v != p.exit[alt_b] {
                    continue;
                }
                t4 = self.vy(flips, j + 1);
                (lo, hi) = (iu.min(j), iu.max(j));
                e2 = self.link(v, t4);
                (xl, xh, yl, yh) = if iu < j {
                    (u, v, partner, t4)
                } else {
                    (v, u, t4, partner)
                };
            } else {
                if v != p.entry[alt_b] {
                    continue;
                }
                t4 = self.vx(flips, j - 1);
                (lo, hi) = (iu.min(j) - 1, iu.max(j) - 1);
                e2 = self.link(t4, v);
                (xl, xh, yl, yh) = if iu < j {
                    (partner, t4, u, v)
                } else {
                    (t4, partner, v, u)
                };
            }
            if lo >= hi || hi - lo > self.max_run || gstar - c_uv <= EPS {
                continue;
            }
            // One of the new edges is (u, v) either way round (the cost is symmetric here).
            let new_other = if exit_side {
                self.link(yl, yh)
            } else {
                self.link(xl, xh)
            };
            let gain = g1 + e2 - c_uv - new_other;
            if self.v_can_reverse(flips, lo + 1, hi) {
                out.push((gain, lo, hi, t4, b));
            }
        }
    }

    /// Lin–Kernighan-style chain of 2-opt flips from both ends of `a`: the best
    /// [`OrderOptions::lk_breadth`] first flips, each continued to depth `lk_depth` with the
    /// best flip per level; the first chain whose best prefix gains is applied. Chains are
    /// evaluated on a virtual tour (the array plus the pending flips, O(depth) per look-up);
    /// only the kept prefix touches the array, so rejected chains cost no array work.
    fn try_lk(&mut self, a: u32) -> bool {
        let mut sc = std::mem::take(&mut self.lk);
        let improved = self.try_lk_with(a, &mut sc);
        self.lk = sc;
        improved
    }

    fn try_lk_with(&mut self, a: u32, sc: &mut LkScratch) -> bool {
        let i = self.pos_of(a);
        let LkScratch {
            firsts,
            moves,
            flips,
            used,
        } = sc;
        for start in [self.x(i), self.y(i)] {
            self.lk_moves(&[], &[a], start, 0.0, firsts);
            // Best gain first; ties keep candidate order (deterministic).
            firsts.sort_by(|x, y| y.0.total_cmp(&x.0));
            firsts.truncate(self.lk_breadth);
            for &(g1, lo1, hi1, t1, b1) in firsts.iter() {
                flips.clear();
                flips.push((lo1 + 1, hi1));
                used.clear();
                used.extend([a, b1]);
                let mut total = g1;
                // (gain, flips kept)
                let mut best = (EPS, 0_usize);
                if total > best.0 {
                    best = (total, 1);
                }
                let mut u = t1;
                while u != DEPOT && flips.len() < self.lk_depth {
                    self.lk_moves(flips, used, u, total, moves);
                    let Some(&(gain, lo, hi, t4, b)) =
                        moves.iter().reduce(|x, y| if y.0 > x.0 { y } else { x })
                    else {
                        break;
                    };
                    flips.push((lo + 1, hi));
                    total += gain;
                    used.push(b);
                    if total > best.0 {
                        best = (total, flips.len());
                    }
                    u = t4;
                }
                if best.1 == 0 {
                    continue;
                }
                #[cfg(test)]
                if best.1 > 1 {
                    LK_DEEP.with(|c| c.set(c.get() + 1));
                }
                let mut touched: Vec<isize> = Vec::with_capacity(4 * best.1);
                for &(lo, hi) in &flips[..best.1] {
                    self.reverse(lo as usize, hi as usize);
                    touched.extend([lo - 1, lo, hi, hi + 1]);
                }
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
        let i = self.pos_of(a);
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
                    let cut = self
                        .nb_costs(u)
                        .iter()
                        .position(|&c| c >= g0)
                        .unwrap_or(list.len());
                    for &v in list[..cut].iter().chain(ends.iter()) {
                        let b = p.pt_item[v as usize];
                        let j = self.pos_of(b);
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
                let cut = self
                    .nb_costs(u)
                    .iter()
                    .position(|&c| c >= g0)
                    .unwrap_or(list.len());
                for &v in list[..cut].iter().chain(ends.iter()) {
                    let b = p.pt_item[v as usize];
                    let j = self.pos_of(b);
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
            let i = self.pos_of(it);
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
        let mut q = [self.pos_of(a), self.pos_of(b), self.pos_of(c)];
        q.sort_unstable();
        (q[0] < q[1] && q[1] < q[2] && q[2] - q[0] <= self.max_run).then_some(q)
    }

    /// Iterated local search: segment swap between three spatially near items, repair, keep if
    /// shorter, else undo.
    fn iterate(&mut self, kicks: usize, seed: u64) {
        let mut rng = Rng(seed);
        // A kick may make the tour up to `slack` longer (a fraction of the mean leg); the
        // best tour seen is kept.
        let slack = self.accept_worse * self.len / (self.n as f64 + 1.0);
        let mut best_len = self.len;
        let mut best = None;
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
            if self.len < old + slack - EPS {
                self.recording = false;
                self.journal.clear();
                if self.len < best_len - EPS {
                    best_len = self.len;
                    if slack > 0.0 {
                        best = Some(self.snapshot());
                    }
                }
            } else {
                self.undo_to(0);
                self.len = old;
            }
        }
        self.recording = false;
        if let Some(b) = best {
            if best_len < self.len {
                self.restore(b, best_len);
            }
        }
    }

    fn snapshot(&self) -> (Vec<u32>, usize, bool, Vec<u32>) {
        (
            self.cyc.clone(),
            self.depot_slot,
            self.backwards,
            self.phys_alt.clone(),
        )
    }

    fn restore(
        &mut self,
        (cyc, depot_slot, backwards, phys_alt): (Vec<u32>, usize, bool, Vec<u32>),
        len: f64,
    ) {
        for (k, &v) in cyc.iter().enumerate() {
            if v != DEPOT {
                self.slot_of[v as usize] = k as u32;
            }
        }
        self.cyc = cyc;
        self.depot_slot = depot_slot;
        self.backwards = backwards;
        self.phys_alt = phys_alt;
        self.len = len;
    }
}

#[cfg(test)]
mod cycle_tests {
    //! The cyclic tour (slots through the depot, read either way, shorter-side flips) against a
    //! plain vector model of the same operations.
    #![allow(clippy::unwrap_used, reason = "tests")]
    use super::*;
    use crate::order::{Euclidean, OrderItem};
    use rosi_core::math::Point3;

    fn items(n: usize) -> Vec<OrderItem> {
        (0..n)
            .map(|i| {
                let x = i as f64;
                OrderItem::segment(Point3::new(x, 0.0, 0.0), Point3::new(x, 1.0, 0.5))
            })
            .collect()
    }

    /// Reverses, rotations and alternative changes, applied both ways; the logical tour, the
    /// positions and the alternatives must agree after every step.
    fn check(start: Option<Point3>, ret: bool, expect_either_side: bool) {
        let its = items(13);
        let p = Problem::new(&its, start, ret, &Euclidean).unwrap();
        let mut s = Search::new(&p, &OrderOptions::default());
        s.construct();
        assert_eq!(s.flip_either_side, expect_either_side);
        let mut model: Vec<(u32, u32)> = (0..13)
            .map(|q| (s.item_at(q), s.alt_of(s.item_at(q))))
            .collect();
        let mut rng = Rng(7);
        let mut flipped_other_side = false;
        for step in 0..400 {
            let i = rng.below(13);
            let j = i + rng.below(13 - i);
            match step % 3 {
                0 | 1 => {
                    let was = s.backwards;
                    s.reverse(i, j);
                    flipped_other_side |= s.backwards != was;
                    model[i..=j].reverse();
                    for e in &mut model[i..=j] {
                        e.1 = p.rev[e.1 as usize];
                    }
                }
                _ => {
                    let k = rng.below(j - i + 1);
                    s.rotate_left(i, j, k);
                    model[i..=j].rotate_left(k);
                    let it = model[i].0;
                    let other = p.rev[model[i].1 as usize];
                    s.set_alt(it, other);
                    model[i].1 = other;
                }
            }
            for (q, &(it, a)) in model.iter().enumerate() {
                assert_eq!(s.item_at(q as isize), it, "step {step} position {q}");
                assert_eq!(s.pos_of(it), q as isize, "step {step} item {it}");
                assert_eq!(s.alt_of(it), a, "step {step} item {it}");
            }
            let alts: Vec<u32> = model.iter().map(|e| e.1).collect();
            assert_eq!(s.result(), alts);
        }
        assert_eq!(flipped_other_side, expect_either_side);
    }

    #[test]
    fn closed_tour_flips_either_side() {
        check(Some(Point3::new(0.0, -1.0, 0.0)), true, true);
    }

    #[test]
    fn free_ends_flip_either_side() {
        check(None, false, true);
    }

    #[test]
    fn open_tour_from_a_start_flips_the_run_itself() {
        check(Some(Point3::new(0.0, -1.0, 0.0)), false, false);
    }
}
