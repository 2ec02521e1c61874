//! The one job runner of the studies: many runs at once, each on a rayon
//! pool of its own.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Runs `job(k, &items[k])` for every item, `workers` at a time, each
/// worker on its own rayon pool of `threads` threads (a run's passes then
/// stay on its worker's threads); items are started in their order, and
/// the results come back in it.
pub fn map<T, R, F>(items: &[T], workers: usize, threads: usize, job: F) -> Vec<R>
where
    T: Sync,
    R: Send,
    F: Fn(usize, &T) -> R + Sync,
{
    let workers = workers.clamp(1, items.len().max(1));
    let next = AtomicUsize::new(0);
    let slots: Vec<Mutex<Option<R>>> = items.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads.max(1))
                    .build()
                    .expect("a thread pool");
                loop {
                    let k = next.fetch_add(1, Ordering::SeqCst);
                    let Some(item) = items.get(k) else { break };
                    let r = pool.install(|| job(k, item));
                    *slots[k].lock().expect("a slot") = Some(r);
                }
            });
        }
    });
    slots
        .into_iter()
        .map(|s| s.into_inner().expect("a slot").expect("every item was run"))
        .collect()
}

/// Worker threads for `jobs` runs at once on this machine's cores: the
/// cores shared out, one at least.
pub fn threads_per_job(jobs: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    (cores / jobs.max(1)).max(1)
}

#[cfg(test)]
mod tests {
    #[test]
    fn results_come_back_in_the_items_order() {
        let items: Vec<u64> = (0..37).collect();
        let out = super::map(&items, 3, 1, |k, &x| {
            assert_eq!(k as u64, x);
            x * x
        });
        assert_eq!(out, items.iter().map(|x| x * x).collect::<Vec<_>>());
        assert!(super::map(&[] as &[u8], 2, 1, |_, _| 0).is_empty());
    }
}
