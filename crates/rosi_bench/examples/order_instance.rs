//! Timing helper for `benches/compare/tsp.sh`: solves one patch-ordering instance with
//! `rosi_cover::order` and prints one JSON line.
//!
//! `order_instance INSTANCE.json [RUNS]` reads
//! `{"start": [x, y, z] | null, "return_to_start": bool, "segments": [[ax, ay, az, bx, by, bz], ...]}`
//! (metres; every segment may be run either way; an optional `"options"` object overrides
//! fields of `OrderOptions`), solves it `RUNS` times (default 3) and prints
//! `{"n", "length", "median_s", "runs_s", "cpu_median_s", "optimal", "visits": [[item, alternative], ...]}`
//! (`cpu_median_s`: the thread's own CPU time, Linux only, less skewed on a loaded machine).

use std::time::Instant;

use rosi_core::math::Point3;
use rosi_cover::order::{order, OrderItem, OrderOptions};
use serde_json::Value;

/// CPU time of this thread in seconds (Linux `schedstat`), so a loaded machine skews less.
fn thread_cpu_s() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = s.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

fn point(v: &[Value]) -> Result<Point3, String> {
    let c: Vec<f64> = v.iter().filter_map(Value::as_f64).collect();
    if c.len() != 3 {
        return Err(format!("expected three numbers, got {v:?}"));
    }
    Ok(Point3::new(c[0], c[1], c[2]))
}

#[expect(clippy::print_stdout, reason = "a command-line timing tool")]
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        return Err("usage: order_instance INSTANCE.json [RUNS]".into());
    };
    let runs: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(3);
    let inst: Value = serde_json::from_str(&std::fs::read_to_string(path)?)?;
    let start = match inst.get("start").and_then(Value::as_array) {
        Some(a) => Some(point(a)?),
        None => None,
    };
    let ret = inst
        .get("return_to_start")
        .and_then(Value::as_bool)
        .unwrap_or(false);
    let segs = inst
        .get("segments")
        .and_then(Value::as_array)
        .ok_or("instance: missing \"segments\"")?;
    let mut items = Vec::with_capacity(segs.len());
    for (i, s) in segs.iter().enumerate() {
        let c = s
            .as_array()
            .filter(|c| c.len() == 6)
            .ok_or_else(|| format!("segment {i}: expected six numbers"))?;
        items.push(OrderItem::segment(point(&c[..3])?, point(&c[3..])?));
    }
    let opts: OrderOptions = match inst.get("options") {
        Some(o) => serde_json::from_value(o.clone())?,
        None => OrderOptions::default(),
    };
    let opts = opts.with_return_to_start(ret);
    let mut times = Vec::with_capacity(runs);
    let mut cpu = Vec::with_capacity(runs);
    let mut tour = None;
    for _ in 0..runs.max(1) {
        let (t0, c0) = (Instant::now(), thread_cpu_s());
        let t = order(&items, start, &opts)?;
        times.push(t0.elapsed().as_secs_f64());
        if let (Some(a), Some(b)) = (c0, thread_cpu_s()) {
            cpu.push(b - a);
        }
        tour = Some(t);
    }
    let tour = tour.ok_or("no run")?;
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    cpu.sort_by(f64::total_cmp);
    let cpu_median = cpu.get(cpu.len() / 2).copied();
    let visits: Vec<[usize; 2]> = tour
        .visits
        .iter()
        .map(|v| [v.item, v.alternative])
        .collect();
    let out = serde_json::json!({
        "n": items.len(),
        "length": tour.length,
        "median_s": median,
        "runs_s": times,
        "cpu_median_s": cpu_median,
        "optimal": tour.optimal,
        "visits": visits,
    });
    println!("{out}");
    Ok(())
}
