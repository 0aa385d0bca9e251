//! Parallel map over independent jobs: the one place the crate spreads work over threads.

/// Map `f` over `items`, in order. Natively the work is shared between two threads (each item here is
/// a fit or a simulation; this machine class has two cores); on wasm32 it runs in sequence.
pub fn par_map<T: Sync, R: Send>(items: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    #[cfg(not(target_arch = "wasm32"))]
    {
        let threads = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).min(2);
        if threads > 1 && items.len() > 1 {
            let mid = items.len().div_ceil(2);
            let (a, b) = items.split_at(mid);
            let f = &f;
            return std::thread::scope(|sc| {
                let h = sc.spawn(move || b.iter().map(f).collect::<Vec<R>>());
                let mut out: Vec<R> = a.iter().map(f).collect();
                match h.join() {
                    Ok(rest) => out.extend(rest),
                    // A panic in the other half is a bug; redo that half here rather than lose it.
                    Err(_) => out.extend(b.iter().map(f)),
                }
                out
            });
        }
    }
    items.iter().map(f).collect()
}
