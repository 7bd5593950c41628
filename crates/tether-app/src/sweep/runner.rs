//! Running many independent simulations on a rayon pool, handing each
//! result to a callback as it finishes, and returning them in input order.
//!
//! Work is handed out one index at a time from a shared counter (not in
//! rayon's contiguous splits), so results arrive nearly in index order and
//! a streaming consumer ([`super::CsvSink`]) only has to hold back the few
//! rows that finished before their predecessors.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The number of worker threads for `jobs` (`None` or 0: every core).
pub fn thread_count(jobs: Option<usize>) -> usize {
    match jobs {
        Some(j) if j > 0 => j,
        _ => std::thread::available_parallelism().map_or(1, |n| n.get()),
    }
}

/// Computes `work(i)` for every `i` in `0..n` on `jobs` threads (see
/// [`thread_count`]), calls `on_done(i, &result)` as each one finishes (from
/// the worker thread, in completion order), and returns the results in
/// index order. With one job everything runs on the calling thread.
pub fn run_indexed<T, W, D>(n: usize, jobs: Option<usize>, work: W, on_done: D) -> Vec<T>
where
    T: Send,
    W: Fn(usize) -> T + Sync,
    D: Fn(usize, &T) + Sync,
{
    let threads = thread_count(jobs).min(n.max(1));
    if threads <= 1 {
        return (0..n)
            .map(|i| {
                let r = work(i);
                on_done(i, &r);
                r
            })
            .collect();
    }
    let slots: Vec<Mutex<Option<T>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let body = || loop {
        let i = next.fetch_add(1, Ordering::Relaxed);
        if i >= n {
            break;
        }
        let r = work(i);
        on_done(i, &r);
        *slots[i].lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
    };
    match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(pool) => pool.scope(|s| {
            for _ in 0..threads {
                s.spawn(|_| body());
            }
        }),
        // No pool (thread limits): run on this thread.
        Err(_) => body(),
    }
    slots
        .into_iter()
        .map(|m| {
            m.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .expect("every index is computed")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_and_callbacks() {
        let seen = Mutex::new(Vec::new());
        for jobs in [Some(1), Some(3), None] {
            seen.lock().unwrap().clear();
            let out = run_indexed(
                20,
                jobs,
                |i| i * i,
                |i, r| seen.lock().unwrap().push((i, *r)),
            );
            assert_eq!(out, (0..20).map(|i| i * i).collect::<Vec<_>>());
            let mut s = seen.lock().unwrap().clone();
            s.sort();
            assert_eq!(s.len(), 20);
        }
        assert!(run_indexed(0, Some(2), |i| i, |_, _| {}).is_empty());
    }
}
