//! Orderings and order statistics, each written once: every `sort_by` or `select_nth` with its
//! own element type or closure is another copy of the sort in the page's wasm, which has a size
//! budget (a `sort_unstable` is 2.7–3.5 KB there, a stable `sort_by` 1.8 KB). The importer, the
//! fitter and the diagnosis order through these two.

/// The indices of `keys` in ascending order (ties in index order; NaN last).
pub fn order_by(keys: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]));
    order
}

/// The `k`-th smallest of `v` (0-based; `v[k]` of `v` sorted by `f64::total_cmp`), in linear
/// time; `v` is reordered. `k` must be below `v.len()`.
pub fn kth(v: &mut [f64], k: usize) -> f64 {
    *v.select_nth_unstable_by(k, f64::total_cmp).1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_and_order_statistics_agree_with_a_sort() {
        let v = [3.0, -1.0, 2.0, 2.0, 10.0, 0.5];
        assert_eq!(order_by(&v), [1, 5, 2, 3, 0, 4], "ties keep their order");
        let mut sorted = v.to_vec();
        sorted.sort_by(f64::total_cmp);
        for (k, &want) in sorted.iter().enumerate() {
            assert_eq!(kth(&mut v.to_vec(), k), want);
        }
    }
}
