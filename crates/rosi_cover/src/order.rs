//! Patch ordering: a travelling-salesman tour over items (patches) that each offer a few
//! alternative traversals (raster direction × start corner), each with an entry and an exit point.
//!
//! Entry points: [`order`] (Euclidean travel) and [`order_with_cost`] (any [`TravelCost`]);
//! [`tour_length`] evaluates a given visit sequence with the same conventions.
//!
//! The tour starts at an optional fixed point (the robot's home TCP), visits every item once with
//! one chosen alternative, and optionally returns to the start. Its length is the sum of the
//! travel legs `exit(i) → entry(next)` (plus `start → first entry` and `last exit → start`
//! when they apply); the on-item traversal itself is not counted, it is the same for every tour.
//!
//! Algorithm:
//! - up to [`OrderOptions::exact_max_items`] items, an exact dynamic programme over subsets ×
//!   alternatives (Held & Karp, "A dynamic programming approach to sequencing problems", 1962);
//! - above that, a nearest-neighbour construction over k-nearest-neighbour lists (kd-tree),
//!   then local search restricted to the neighbour lists: Lin–Kernighan-style chains of 2-opt
//!   flips (depth [`OrderOptions::lk_depth`], the [`OrderOptions::lk_breadth`] best first flips,
//!   then the best flip per level, evaluated on a virtual tour so that only the kept chain
//!   touches the array), Or-opt (chains of up to three
//!   items, inserted either way round; a single item may change its alternative where it
//!   lands), per-item re-selection of the alternative, and "don't look bits" (a work queue of
//!   items whose surroundings changed), as in Bentley, "Fast algorithms for geometric traveling
//!   salesman problems" (1992); then an iterated local search (Johnson & McGeoch, "The traveling
//!   salesman problem: a case study in local optimization", 1997): a segment-swap kick ("double
//!   bridge", cut next to spatially near items or inside a short stretch of the tour), local
//!   repair, kept only when the tour got shorter, undone otherwise. The budget is a count of
//!   kicks, never wall-clock time, so the same input always gives the same tour.
//!
//! The tour is kept in a cyclic array of slots through the depot that may be read either way,
//! so a flip reverses the shorter side: reversing the other side and reading the cycle
//! backwards gives the same tour, when the cost is symmetric, every alternative has a reversed
//! twin and the depot's two legs cost the same both ways (a closed tour, or no start point).
//! An open tour from a start point flips the run itself. A flip is still O(n) in the worst
//! case, which is why [`OrderOptions::max_kicks`] caps the kicks.
//!
//! 2-opt and reversed Or-opt insertions reverse a run of items, so they need every alternative to
//! have a reversed twin (entry and exit swapped) and a symmetric cost; otherwise only forward
//! Or-opt moves and re-selection are used.

mod knn;
mod local;

use rosi_core::math::Point3;

/// One way of traversing an item: where the tool arrives and where it leaves (metres).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Traversal {
    /// Where the traversal starts.
    pub entry: Point3,
    /// Where the traversal ends.
    pub exit: Point3,
}

impl Traversal {
    /// The same path run backwards.
    #[must_use]
    pub fn reversed(&self) -> Self {
        Self {
            entry: self.exit,
            exit: self.entry,
        }
    }
}

/// An item to visit once (a patch), with its alternative traversals.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OrderItem {
    /// The alternatives; at least one, at most 255.
    pub alternatives: Vec<Traversal>,
}

impl OrderItem {
    /// An item with the given alternatives.
    #[must_use]
    pub fn new(alternatives: Vec<Traversal>) -> Self {
        Self { alternatives }
    }

    /// A segment `a`–`b` that may be run either way: alternative 0 is `a → b`, 1 is `b → a`.
    #[must_use]
    pub fn segment(a: Point3, b: Point3) -> Self {
        let t = Traversal { entry: a, exit: b };
        Self {
            alternatives: vec![t, t.reversed()],
        }
    }
}

/// The travel cost between two points. Must be finite and non-negative; the heuristic's
/// candidate lists are still chosen by Euclidean distance, so the cost should grow with it.
pub trait TravelCost {
    /// The cost of travelling from `from` to `to`.
    fn cost(&self, from: &Point3, to: &Point3) -> f64;
    /// Whether `cost(a, b) == cost(b, a)` for all points; needed for moves that reverse runs.
    fn is_symmetric(&self) -> bool {
        true
    }
}

/// Straight-line distance in metres (the default cost).
#[derive(Clone, Copy, Debug, Default)]
pub struct Euclidean;

impl TravelCost for Euclidean {
    #[inline]
    fn cost(&self, from: &Point3, to: &Point3) -> f64 {
        (to - from).norm()
    }
}

/// Options of [`order`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct OrderOptions {
    /// With a start point, also travel from the last exit back to it. Ignored without a start
    /// point (the path's ends are then free). Default `false`.
    pub return_to_start: bool,
    /// Solve exactly (dynamic programme) up to this many items. Default 10.
    pub exact_max_items: usize,
    /// Largest exact work `2^n · A²` (A = total alternatives) accepted before falling back to
    /// the heuristic. Default 1.5·10⁸ (10 items with 4 alternatives each: 1.6·10⁶).
    pub exact_max_work: u64,
    /// Candidate neighbours per endpoint for the local search. Default 8.
    pub neighbours: usize,
    /// Longest chain of 2-opt flips in one Lin–Kernighan-style step (1 = plain 2-opt).
    /// Default 6.
    pub lk_depth: usize,
    /// First flips tried per chain start (the best ones by gain), each continued with the
    /// best flip per level. Default 3.
    pub lk_breadth: usize,
    /// A kick is kept when the repaired tour is at most this fraction of the mean leg longer
    /// than before (0: only improvements); the best tour seen is returned. Default 0.
    pub accept_worse: f64,
    /// Kick shape: a kick swaps two runs cut next to three spatially near items; with `k > 0`,
    /// half the kicks (at random) instead swap two adjacent random runs of 1..=k items each.
    /// Default 10.
    pub kick_span: usize,
    /// Longest run of tour positions one move may reverse or shift: the tour is an array, so
    /// a move costs O(run); longer moves are skipped. Default no limit (limits cost much
    /// quality: the moves that matter are often long).
    pub max_run: usize,
    /// Iterated-local-search kicks per item. Default 4.
    pub kicks_per_item: usize,
    /// Lower bound on the kicks overall (small instances). Default 2000.
    pub min_kicks: usize,
    /// Upper bound on the kicks overall. Default 4000 (kicks applied to the tour cost array
    /// work up to n/2 per flip, so this bounds large instances: about 1.3 s at 5000 items).
    pub max_kicks: usize,
    /// Seed of the kick positions. Default 0x5eed.
    pub seed: u64,
}

impl Default for OrderOptions {
    fn default() -> Self {
        Self {
            return_to_start: false,
            exact_max_items: 10,
            exact_max_work: 150_000_000,
            neighbours: 8,
            lk_depth: 6,
            lk_breadth: 3,
            accept_worse: 0.0,
            kick_span: 10,
            max_run: usize::MAX,
            kicks_per_item: 4,
            min_kicks: 2000,
            max_kicks: 4_000,
            seed: 0x5eed,
        }
    }
}

impl OrderOptions {
    /// Sets [`Self::return_to_start`].
    #[must_use]
    pub fn with_return_to_start(mut self, yes: bool) -> Self {
        self.return_to_start = yes;
        self
    }
}

/// One stop of a tour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Visit {
    /// Index into the items.
    pub item: usize,
    /// Index into that item's alternatives.
    pub alternative: usize,
}

/// A solved tour.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tour {
    /// Every item exactly once, in travel order.
    pub visits: Vec<Visit>,
    /// Total travel cost (metres for [`Euclidean`]), including the legs from and to the start.
    pub length: f64,
    /// Whether the tour is provably optimal (the exact solver ran).
    pub optimal: bool,
}

/// Why [`order`] refused its input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum OrderError {
    /// An item has no alternative.
    #[error("order: item {item} has no alternative traversal")]
    NoAlternative {
        /// The item.
        item: usize,
    },
    /// An item has more alternatives than supported.
    #[error("order: item {item} has {count} alternatives (at most 255)")]
    TooManyAlternatives {
        /// The item.
        item: usize,
        /// How many it has.
        count: usize,
    },
    /// A point is NaN or infinite.
    #[error("order: item {item} alternative {alternative} has a non-finite point")]
    NonFinite {
        /// The item.
        item: usize,
        /// The alternative.
        alternative: usize,
    },
    /// The start point is NaN or infinite.
    #[error("order: the start point is not finite")]
    NonFiniteStart,
    /// A visit sequence given to [`tour_length`] is not a permutation with valid alternatives.
    #[error("order: visit {index} is invalid (item or alternative out of range, or repeated)")]
    InvalidVisit {
        /// The position in the visit list.
        index: usize,
    },
}

/// Orders `items` for the shortest straight-line travel. See [`order_with_cost`].
///
/// # Examples
/// ```
/// use rosi_core::math::Point3;
/// use rosi_cover::order::{order, OrderItem, OrderOptions};
///
/// let p = |x: f64| Point3::new(x, 0.0, 0.0);
/// let items = vec![OrderItem::segment(p(3.0), p(2.0)), OrderItem::segment(p(0.0), p(1.0))];
/// let tour = order(&items, Some(p(0.0)), &OrderOptions::default()).unwrap();
/// assert_eq!(tour.visits[0].item, 1);
/// assert_eq!(tour.visits[1].alternative, 1); // item 0 run 2 → 3
/// assert!((tour.length - 1.0).abs() < 1e-12);
/// ```
///
/// # Errors
/// [`OrderError`] for an item without alternatives (or more than 255) and non-finite points.
pub fn order(
    items: &[OrderItem],
    start: Option<Point3>,
    opts: &OrderOptions,
) -> Result<Tour, OrderError> {
    order_with_cost(items, start, opts, &Euclidean)
}

/// Orders `items` (every item once, one alternative each) for the least total travel `cost`,
/// starting at `start` when given (and returning to it with [`OrderOptions::return_to_start`]).
/// Exact up to [`OrderOptions::exact_max_items`] items, a deterministic heuristic above.
///
/// # Errors
/// [`OrderError`] for an item without alternatives (or more than 255) and non-finite points.
pub fn order_with_cost<C: TravelCost>(
    items: &[OrderItem],
    start: Option<Point3>,
    opts: &OrderOptions,
    cost: &C,
) -> Result<Tour, OrderError> {
    let prob = Problem::new(items, start, opts.return_to_start, cost)?;
    let n = items.len();
    let total_alts = prob.entry.len() as u64;
    let exact = n <= opts.exact_max_items
        && n < 40
        && (1_u64 << n).saturating_mul(total_alts.saturating_mul(total_alts))
            <= opts.exact_max_work;
    let (alts, optimal) = if exact {
        (exact_order(&prob), true)
    } else {
        (local::solve(&prob, opts), false)
    };
    let visits: Vec<Visit> = alts
        .iter()
        .map(|&a| {
            let item = prob.item_of[a as usize] as usize;
            Visit {
                item,
                alternative: a as usize - prob.alt_off[item] as usize,
            }
        })
        .collect();
    let length = prob.length(&alts);
    Ok(Tour {
        visits,
        length,
        optimal,
    })
}

/// The travel cost of `visits` with the conventions of [`order`] (Euclidean).
///
/// # Errors
/// [`OrderError::InvalidVisit`] when `visits` is not a permutation of the items or names a
/// missing alternative, and the input errors of [`order`].
pub fn tour_length(
    items: &[OrderItem],
    start: Option<Point3>,
    return_to_start: bool,
    visits: &[Visit],
) -> Result<f64, OrderError> {
    let prob = Problem::new(items, start, return_to_start, &Euclidean)?;
    let mut seen = vec![false; items.len()];
    let mut alts = Vec::with_capacity(visits.len());
    for (index, v) in visits.iter().enumerate() {
        let ok = v.item < items.len()
            && !seen[v.item]
            && v.alternative < items[v.item].alternatives.len();
        if !ok {
            return Err(OrderError::InvalidVisit { index });
        }
        seen[v.item] = true;
        alts.push(prob.alt_off[v.item] + v.alternative as u32);
    }
    if visits.len() != items.len() {
        return Err(OrderError::InvalidVisit {
            index: visits.len(),
        });
    }
    Ok(prob.length(&alts))
}

/// Marks the depot (start/end) instead of an endpoint id.
const DEPOT: u32 = u32::MAX;

/// The flattened problem: alternatives are numbered globally; their entry and exit points are
/// ids into `pts` (distinct points per item).
struct Problem<'a, C> {
    cost: &'a C,
    /// Distinct endpoints.
    pts: Vec<Point3>,
    /// The item of each endpoint.
    pt_item: Vec<u32>,
    /// Endpoints of item `i`: `pt_off[i]..pt_off[i + 1]`.
    pt_off: Vec<u32>,
    /// Alternatives of item `i`: `alt_off[i]..alt_off[i + 1]`.
    alt_off: Vec<u32>,
    /// The item of each alternative.
    item_of: Vec<u32>,
    /// Entry endpoint of each alternative.
    entry: Vec<u32>,
    /// Exit endpoint of each alternative.
    exit: Vec<u32>,
    /// The reversed twin of each alternative, or `DEPOT` when it has none.
    rev: Vec<u32>,
    start: Option<Point3>,
    ret: bool,
}

impl<'a, C: TravelCost> Problem<'a, C> {
    fn new(
        items: &[OrderItem],
        start: Option<Point3>,
        ret: bool,
        cost: &'a C,
    ) -> Result<Self, OrderError> {
        if start.is_some_and(|s| !s.coords.iter().all(|c| c.is_finite())) {
            return Err(OrderError::NonFiniteStart);
        }
        let mut p = Self {
            cost,
            pts: Vec::new(),
            pt_item: Vec::new(),
            pt_off: vec![0],
            alt_off: vec![0],
            item_of: Vec::new(),
            entry: Vec::new(),
            exit: Vec::new(),
            rev: Vec::new(),
            start,
            ret: ret && start.is_some(),
        };
        for (item, it) in items.iter().enumerate() {
            let count = it.alternatives.len();
            if count == 0 {
                return Err(OrderError::NoAlternative { item });
            }
            if count > 255 {
                return Err(OrderError::TooManyAlternatives { item, count });
            }
            let first_pt = p.pts.len();
            let id_of = |q: &Point3, pts: &mut Vec<Point3>, pt_item: &mut Vec<u32>| {
                if let Some(k) = pts[first_pt..].iter().position(|r| r == q) {
                    (first_pt + k) as u32
                } else {
                    pts.push(*q);
                    pt_item.push(item as u32);
                    (pts.len() - 1) as u32
                }
            };
            let base = p.entry.len();
            for (alternative, t) in it.alternatives.iter().enumerate() {
                let finite = t.entry.coords.iter().chain(t.exit.coords.iter());
                if !finite.into_iter().all(|c| c.is_finite()) {
                    return Err(OrderError::NonFinite { item, alternative });
                }
                let e = id_of(&t.entry, &mut p.pts, &mut p.pt_item);
                let x = id_of(&t.exit, &mut p.pts, &mut p.pt_item);
                p.entry.push(e);
                p.exit.push(x);
                p.item_of.push(item as u32);
            }
            for a in base..p.entry.len() {
                let twin = (base..p.entry.len())
                    .find(|&b| p.entry[b] == p.exit[a] && p.exit[b] == p.entry[a]);
                p.rev.push(twin.map_or(DEPOT, |b| b as u32));
            }
            p.alt_off.push(p.entry.len() as u32);
            p.pt_off.push(p.pts.len() as u32);
        }
        Ok(p)
    }

    fn n_items(&self) -> usize {
        self.alt_off.len() - 1
    }

    /// The directed cost between two endpoint ids, either of which may be the depot.
    #[inline]
    fn link(&self, a: u32, b: u32) -> f64 {
        match (a == DEPOT, b == DEPOT) {
            (false, false) => self.cost.cost(&self.pts[a as usize], &self.pts[b as usize]),
            (true, false) => self
                .start
                .map_or(0.0, |s| self.cost.cost(&s, &self.pts[b as usize])),
            (false, true) => match self.start {
                Some(s) if self.ret => self.cost.cost(&self.pts[a as usize], &s),
                _ => 0.0,
            },
            (true, true) => 0.0,
        }
    }

    /// Whether every alternative has a reversed twin and the cost is symmetric.
    fn reversible(&self) -> bool {
        self.cost.is_symmetric() && self.rev.iter().all(|&r| r != DEPOT)
    }

    /// Length of a sequence of (global) alternatives.
    fn length(&self, alts: &[u32]) -> f64 {
        let mut prev = DEPOT;
        let mut sum = 0.0;
        for &a in alts {
            sum += self.link(prev, self.entry[a as usize]);
            prev = self.exit[a as usize];
        }
        if !alts.is_empty() {
            sum += self.link(prev, DEPOT);
        }
        sum
    }
}

/// Held–Karp over subsets × alternatives: `dp[mask][a]` is the cheapest path from the depot
/// through the items of `mask` ending with alternative `a`.
fn exact_order<C: TravelCost>(p: &Problem<'_, C>) -> Vec<u32> {
    let n = p.n_items();
    if n == 0 {
        return Vec::new();
    }
    let na = p.entry.len();
    let full = (1_usize << n) - 1;
    let mut dp = vec![f64::INFINITY; (full + 1) * na];
    let mut parent = vec![DEPOT; (full + 1) * na];
    for a in 0..na {
        let m = 1_usize << p.item_of[a];
        dp[m * na + a] = p.link(DEPOT, p.entry[a]);
    }
    for mask in 1..=full {
        for a in 0..na {
            if mask & (1 << p.item_of[a]) == 0 {
                continue;
            }
            let here = dp[mask * na + a];
            if !here.is_finite() {
                continue;
            }
            let x = p.exit[a];
            for b in 0..na {
                let bit = 1_usize << p.item_of[b];
                if mask & bit != 0 {
                    continue;
                }
                let cand = here + p.link(x, p.entry[b]);
                let slot = (mask | bit) * na + b;
                if cand < dp[slot] {
                    dp[slot] = cand;
                    parent[slot] = a as u32;
                }
            }
        }
    }
    let mut best = (f64::INFINITY, 0_usize);
    for a in 0..na {
        let v = dp[full * na + a] + p.link(p.exit[a], DEPOT);
        if v < best.0 {
            best = (v, a);
        }
    }
    let mut seq = Vec::with_capacity(n);
    let (mut mask, mut a) = (full, best.1 as u32);
    while a != DEPOT {
        seq.push(a);
        let prev = parent[mask * na + a as usize];
        mask &= !(1 << p.item_of[a as usize]);
        a = prev;
    }
    seq.reverse();
    seq
}

#[cfg(test)]
mod tests;
