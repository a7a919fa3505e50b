//! Host facts for provenance, from /proc (no libc binding on the dependency list).

/// CPU time consumed by the calling thread, s. Linux `/proc/thread-self/schedstat` (ns on
/// CPU); falls back to utime + stime of `/proc/thread-self/stat` at USER_HZ = 100.
pub fn thread_cpu_seconds() -> f64 {
    cpu_seconds("thread-self")
}

/// CPU time consumed by the whole process (all threads, e.g. a rayon pool), s: utime + stime
/// of `/proc/self/stat` at USER_HZ = 100.
pub fn process_cpu_seconds() -> f64 {
    cpu_seconds("self")
}

fn cpu_seconds(who: &str) -> f64 {
    if who == "thread-self" {
        if let Ok(s) = std::fs::read_to_string("/proc/thread-self/schedstat") {
            if let Some(ns) = s
                .split_whitespace()
                .next()
                .and_then(|v| v.parse::<u64>().ok())
            {
                return ns as f64 * 1e-9;
            }
        }
    }
    if let Ok(s) = std::fs::read_to_string(format!("/proc/{who}/stat")) {
        // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
        if let Some(rest) = s.rsplit_once(')').map(|(_, r)| r) {
            let f: Vec<&str> = rest.split_whitespace().collect();
            if f.len() > 13 {
                let t = f[11].parse::<u64>().unwrap_or(0) + f[12].parse::<u64>().unwrap_or(0);
                return t as f64 / 100.0;
            }
        }
    }
    0.0
}

/// Host name (kernel's), or "unknown".
pub fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

#[cfg(test)]
mod tests {
    /// Spin until the thread's CPU clock has advanced 50 ms (a loaded machine gives the thread
    /// only part of the wall time, so the loop follows the CPU clock, with a 20 s wall cap);
    /// a thread's CPU time can never exceed the wall time that passed.
    #[test]
    fn cpu_time_advances_with_work() {
        let t0 = super::thread_cpu_seconds();
        let start = std::time::Instant::now();
        let mut x = 0u64;
        while super::thread_cpu_seconds() - t0 < 0.05 {
            assert!(
                start.elapsed().as_secs() < 20,
                "thread CPU clock did not advance"
            );
            for _ in 0..10_000 {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
            }
        }
        std::hint::black_box(x);
        let dt = super::thread_cpu_seconds() - t0;
        let wall = start.elapsed().as_secs_f64();
        assert!(dt >= 0.05 && dt <= wall + 1e-3, "cpu {dt} s, wall {wall} s");
    }
}
