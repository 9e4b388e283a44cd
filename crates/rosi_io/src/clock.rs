//! The process CPU clock, for the timings that the CLI and the benches report.

/// CPU time of this process so far (s), all threads.
#[must_use]
pub fn process_cpu_seconds() -> f64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::ProcessCPUTime);
    let s = u32::try_from(t.tv_sec).unwrap_or(u32::MAX);
    let ns = u32::try_from(t.tv_nsec).unwrap_or(0);
    f64::from(s) + f64::from(ns) * 1e-9
}

#[cfg(test)]
mod tests {
    use super::process_cpu_seconds;

    /// The clock moves forward with work done on this thread.
    #[test]
    fn the_cpu_clock_advances_with_work() {
        let (t0, wall) = (process_cpu_seconds(), std::time::Instant::now());
        let mut x = 1.0f64;
        // Bounded in wall time, so that a clock that stands still fails instead of hanging.
        while process_cpu_seconds() - t0 < 0.01 && wall.elapsed().as_secs() < 10 {
            for _ in 0..10_000 {
                x = std::hint::black_box(x * 1.000_000_1);
            }
        }
        assert!(process_cpu_seconds() >= t0 + 0.01 && x > 1.0);
    }
}
