//! CPU time of the calling thread, shared by the timing examples (`bogie_bench`,
//! `work_precision`): the first field of `/proc/thread-self/schedstat` (Linux), the time the
//! thread has run on a CPU in ns, so that the other work on a loaded machine does not count.

/// CPU time of this thread in ns (`/proc/thread-self/schedstat`, Linux; 0 elsewhere).
pub fn cpu_ns() -> u64 {
    std::thread::yield_now();
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse().ok())
        .unwrap_or(0)
}

/// Minimum and median CPU milliseconds of `repeats` calls of `f` (at least one), and the last
/// result.
pub fn timed<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, f64, T) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let c0 = cpu_ns();
        last = Some(f());
        times.push((cpu_ns() - c0) as f64 * 1e-6);
    }
    times.sort_by(f64::total_cmp);
    let med = times[times.len() / 2];
    (times[0], med, last.expect("one run"))
}
