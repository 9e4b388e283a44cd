#![allow(clippy::unwrap_used, reason = "tests")]

use super::*;

struct Lcg(u64);

impl Lcg {
    fn f(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn p(&mut self) -> Point3 {
        Point3::new(self.f(), self.f(), self.f())
    }
}

/// Segments in the unit cube, each run either way.
fn segments(n: usize, seed: u64) -> Vec<OrderItem> {
    let mut r = Lcg(seed);
    (0..n)
        .map(|_| {
            let a = r.p();
            let d = rosi_core::math::Vector3::new(r.f() - 0.5, r.f() - 0.5, r.f() - 0.5) * 0.3;
            OrderItem::segment(a, a + d)
        })
        .collect()
}

/// Rectangles with four start corners (raster with an odd stroke count: corner k ends at the
/// diagonally opposite corner), plus one-way items.
fn mixed(n: usize, seed: u64) -> Vec<OrderItem> {
    let mut r = Lcg(seed);
    (0..n)
        .map(|i| {
            let c = [r.p(), r.p(), r.p(), r.p()];
            match i % 3 {
                0 => OrderItem::new(
                    (0..4)
                        .map(|k| Traversal {
                            entry: c[k],
                            exit: c[(k + 2) % 4],
                        })
                        .collect(),
                ),
                1 => OrderItem::new(vec![Traversal {
                    entry: c[0],
                    exit: c[1],
                }]),
                _ => OrderItem::segment(c[0], c[1]),
            }
        })
        .collect()
}

fn permutations(n: usize) -> Vec<Vec<usize>> {
    fn rec(cur: &mut Vec<usize>, used: &mut Vec<bool>, out: &mut Vec<Vec<usize>>) {
        if cur.len() == used.len() {
            out.push(cur.clone());
            return;
        }
        for i in 0..used.len() {
            if !used[i] {
                used[i] = true;
                cur.push(i);
                rec(cur, used, out);
                cur.pop();
                used[i] = false;
            }
        }
    }
    let mut out = Vec::new();
    rec(&mut Vec::new(), &mut vec![false; n], &mut out);
    out
}

/// Every order; for each, the best alternatives by a shortest path through the layers.
fn brute_force(items: &[OrderItem], start: Option<Point3>, ret: bool) -> f64 {
    let d = |a: &Point3, b: &Point3| (b - a).norm();
    let mut best = f64::INFINITY;
    for perm in permutations(items.len()) {
        let first = &items[perm[0]].alternatives;
        let mut layer: Vec<f64> = first
            .iter()
            .map(|t| start.map_or(0.0, |s| d(&s, &t.entry)))
            .collect();
        for w in perm.windows(2) {
            let (pa, pb) = (&items[w[0]].alternatives, &items[w[1]].alternatives);
            layer = pb
                .iter()
                .map(|tb| {
                    pa.iter()
                        .zip(&layer)
                        .map(|(ta, c)| c + d(&ta.exit, &tb.entry))
                        .fold(f64::INFINITY, f64::min)
                })
                .collect();
        }
        let last = &items[*perm.last().unwrap()].alternatives;
        let end = last
            .iter()
            .zip(&layer)
            .map(|(t, c)| {
                c + match start {
                    Some(s) if ret => d(&t.exit, &s),
                    _ => 0.0,
                }
            })
            .fold(f64::INFINITY, f64::min);
        best = best.min(end);
    }
    best
}

fn check_permutation(tour: &Tour, items: &[OrderItem]) {
    let mut seen = vec![false; items.len()];
    for v in &tour.visits {
        assert!(!seen[v.item], "item {} visited twice", v.item);
        seen[v.item] = true;
        assert!(v.alternative < items[v.item].alternatives.len());
    }
    assert!(seen.iter().all(|&s| s), "an item was not visited");
}

fn heuristic_only() -> OrderOptions {
    OrderOptions {
        exact_max_items: 0,
        ..OrderOptions::default()
    }
}

#[test]
fn exact_equals_brute_force() {
    for seed in 0..24_u64 {
        let n = 1 + (seed as usize % 7);
        let items = if seed % 2 == 0 {
            segments(n, seed)
        } else {
            mixed(n.min(6), seed)
        };
        let start = (seed % 3 != 0).then(|| Point3::new(0.5, -0.2, 0.1));
        let ret = seed % 4 == 1;
        let opts = OrderOptions::default().with_return_to_start(ret);
        let tour = order(&items, start, &opts).unwrap();
        assert!(tour.optimal);
        check_permutation(&tour, &items);
        let want = brute_force(&items, start, ret);
        assert!(
            (tour.length - want).abs() < 1e-9,
            "seed {seed}: {} vs brute force {want}",
            tour.length
        );
        let again = tour_length(&items, start, ret, &tour.visits).unwrap();
        assert!((again - tour.length).abs() < 1e-12);
    }
}

#[test]
fn exact_equals_brute_force_eight_segments() {
    for seed in 100..102_u64 {
        let items = segments(8, seed);
        let start = Some(Point3::new(0.0, 0.0, 0.0));
        let tour = order(&items, start, &OrderOptions::default()).unwrap();
        let want = brute_force(&items, start, false);
        assert!((tour.length - want).abs() < 1e-9, "seed {seed}");
    }
}

#[test]
fn heuristic_small_is_near_exact_and_never_below() {
    for seed in 0..30_u64 {
        let n = 2 + (seed as usize % 9);
        let items = if seed % 2 == 0 {
            segments(n, seed)
        } else {
            mixed(n, seed)
        };
        let start = (seed % 3 != 0).then(|| Point3::new(0.5, 0.5, 1.2));
        let ret = seed % 5 == 2;
        let exact = order(
            &items,
            start,
            &OrderOptions::default().with_return_to_start(ret),
        )
        .unwrap();
        let heur = order(&items, start, &heuristic_only().with_return_to_start(ret)).unwrap();
        assert!(!heur.optimal);
        check_permutation(&heur, &items);
        assert!(heur.length >= exact.length - 1e-9, "seed {seed}");
        // Segments (all reversible) are solved near-optimally; the mixed set with one-way items
        // only gets forward moves for most runs and may stay a few per cent off.
        let slack = if seed % 2 == 0 { 1.01 } else { 1.10 };
        assert!(
            heur.length <= exact.length * slack + 1e-9,
            "seed {seed}: heuristic {} vs exact {}",
            heur.length,
            exact.length
        );
    }
}

#[test]
fn heuristic_never_worse_than_construction() {
    for (seed, n) in [(1_u64, 30_usize), (2, 200), (3, 500)] {
        for items in [segments(n, seed), mixed(n, seed)] {
            for start in [None, Some(Point3::new(0.5, 0.5, 0.5))] {
                let opts = heuristic_only();
                let prob = Problem::new(&items, start, false, &Euclidean).unwrap();
                let built = prob.length(&local::construct_only(&prob, &opts));
                let tour = order(&items, start, &opts).unwrap();
                check_permutation(&tour, &items);
                assert!(
                    tour.length <= built + 1e-9,
                    "n {n}: {} > {built}",
                    tour.length
                );
                assert!(
                    tour.length < built * 0.95,
                    "local search should help: n {n}"
                );
            }
        }
    }
}

#[test]
fn deterministic() {
    let items = mixed(300, 9);
    let start = Some(Point3::new(0.1, 0.2, 0.3));
    let opts = OrderOptions::default().with_return_to_start(true);
    let a = order(&items, start, &opts).unwrap();
    let b = order(&items, start, &opts).unwrap();
    assert_eq!(a, b);
}

#[test]
fn collinear_segments_are_run_in_line() {
    // Unit segments on the x axis with unit gaps, shuffled and half of them flipped: the best
    // open path from the origin runs them left to right, travel = the 9 gaps + the first leg.
    let mut items: Vec<OrderItem> = (0..40)
        .map(|k| {
            let a = Point3::new(2.0 * k as f64 + 1.0, 0.0, 0.0);
            let b = a + rosi_core::math::Vector3::x();
            if k % 2 == 0 {
                OrderItem::segment(a, b)
            } else {
                OrderItem::segment(b, a)
            }
        })
        .collect();
    let mut r = Lcg(5);
    for i in (1..items.len()).rev() {
        let j = (r.f() * (i + 1) as f64) as usize;
        items.swap(i, j);
    }
    let tour = order(&items, Some(Point3::origin()), &OrderOptions::default()).unwrap();
    check_permutation(&tour, &items);
    assert!((tour.length - 40.0).abs() < 1e-9, "{}", tour.length);
}

#[test]
fn asymmetric_cost_uses_forward_moves_only() {
    /// Going up (+z) costs double.
    struct Uphill;
    impl TravelCost for Uphill {
        fn cost(&self, a: &Point3, b: &Point3) -> f64 {
            (b - a).norm() + (b.z - a.z).max(0.0)
        }
        fn is_symmetric(&self) -> bool {
            false
        }
    }
    let items = segments(120, 4);
    let start = Some(Point3::new(0.5, 0.5, 0.0));
    let opts = heuristic_only().with_return_to_start(true);
    let tour = order_with_cost(&items, start, &opts, &Uphill).unwrap();
    check_permutation(&tour, &items);
    let prob = Problem::new(&items, start, true, &Uphill).unwrap();
    let alts: Vec<u32> = tour
        .visits
        .iter()
        .map(|v| prob.alt_off[v.item] + v.alternative as u32)
        .collect();
    assert!((prob.length(&alts) - tour.length).abs() < 1e-9);
    let built = prob.length(&local::construct_only(&prob, &opts));
    assert!(tour.length <= built + 1e-9);
    // Exact small case against brute force with the same cost is covered by the DP using
    // `link`; check a 6-item instance explicitly.
    let small = segments(6, 8);
    let t = order_with_cost(&small, start, &OrderOptions::default(), &Uphill).unwrap();
    let h = order_with_cost(&small, start, &heuristic_only(), &Uphill).unwrap();
    assert!(t.optimal && h.length >= t.length - 1e-9);
}

#[test]
fn bad_input_is_refused() {
    let p = Point3::origin();
    let empty = [OrderItem::new(Vec::new())];
    assert_eq!(
        order(&empty, None, &OrderOptions::default()),
        Err(OrderError::NoAlternative { item: 0 })
    );
    let nan = [
        OrderItem::segment(p, p),
        OrderItem::segment(p, Point3::new(f64::NAN, 0.0, 0.0)),
    ];
    assert_eq!(
        order(&nan, None, &OrderOptions::default()),
        Err(OrderError::NonFinite {
            item: 1,
            alternative: 0
        })
    );
    assert_eq!(
        order(
            &nan[..1],
            Some(Point3::new(f64::INFINITY, 0.0, 0.0)),
            &OrderOptions::default()
        ),
        Err(OrderError::NonFiniteStart)
    );
    let two = segments(2, 1);
    let v = |item, alternative| Visit { item, alternative };
    assert!(tour_length(&two, None, false, &[v(0, 0), v(0, 1)]).is_err());
    assert!(tour_length(&two, None, false, &[v(0, 0), v(1, 2)]).is_err());
    assert!(tour_length(&two, None, false, &[v(0, 0)]).is_err());
}

#[test]
fn empty_and_single() {
    let t = order(&[], None, &OrderOptions::default()).unwrap();
    assert!(t.visits.is_empty() && t.length == 0.0);
    let one = segments(1, 3);
    for opts in [OrderOptions::default(), heuristic_only()] {
        let t = order(&one, Some(Point3::origin()), &opts).unwrap();
        assert_eq!(t.visits.len(), 1);
    }
}

#[test]
fn lk_chains_beat_plain_2opt() {
    let items = segments(500, 11);
    let start = Some(Point3::new(0.5, 0.5, 1.2));
    let mut lens = Vec::new();
    for d in [1, 10] {
        let opts = OrderOptions {
            lk_depth: d,
            kicks_per_item: 0,
            min_kicks: 0,
            ..heuristic_only()
        };
        local::LK_DEEP.with(|c| c.set(0));
        let t = order(&items, start, &opts).unwrap();
        let deep = local::LK_DEEP.with(std::cell::Cell::get);
        assert_eq!(deep > 0, d > 1, "depth {d}: {deep} deep steps");
        lens.push(t.length);
    }
    assert!(lens[1] < lens[0] * 0.99, "{lens:?}");
}
