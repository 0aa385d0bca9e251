//! Parallel map over independent jobs: the one place the crate spreads work over threads.

/// Map `f` over `items`, in order. Natively the work is shared between two threads (each item here is
/// a fit or a simulation; this machine class has two cores), each taking the next item not yet
/// taken when it is done with one, so that a few long items (a long record's limits, one per
/// effect) do not queue on one thread while the other idles; on wasm32 it runs in sequence. Each
/// item's result depends only on the item, so the output is the same either way.
pub fn par_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        use std::sync::atomic::{AtomicUsize, Ordering};
        let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).min(2);
        if threads > 1 && items.len() > 1 {
            let next = AtomicUsize::new(0);
            let work = || {
                let mut done = Vec::new();
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(item) = items.get(i) else { return done };
                    done.push((i, f(item)));
                }
            };
            let mut out: Vec<Option<R>> = (0..items.len()).map(|_| None).collect();
            std::thread::scope(|sc| {
                let h = sc.spawn(work);
                for (i, r) in work() {
                    out[i] = Some(r);
                }
                // A panic in the other thread is a bug; its items are redone here rather than lost.
                if let Ok(theirs) = h.join() {
                    for (i, r) in theirs {
                        out[i] = Some(r);
                    }
                }
            });
            return out.into_iter().zip(items).map(|(r, item)| r.unwrap_or_else(|| f(item))).collect();
        }
    }
    items.iter().map(f).collect()
}

#[cfg(test)]
mod tests {
    use super::par_map;

    /// In order, every item once, whatever their lengths; the same as a plain map.
    #[test]
    fn maps_in_order_with_items_of_any_length() {
        let items: Vec<u64> = (0..37).map(|i| if i % 5 == 0 { 200_000 } else { 10 }).collect();
        let f = |&n: &u64| (0..n).fold(n, |a, b| a.wrapping_mul(31).wrapping_add(b));
        assert_eq!(par_map(&items, f), items.iter().map(f).collect::<Vec<_>>());
        assert_eq!(par_map(&[7u64], f), vec![f(&7)]);
        assert!(par_map(&[] as &[u64], f).is_empty());
    }
}
