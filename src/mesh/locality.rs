//! Draw order for vertex reuse. A GPU (and lavapipe's vertex stage, which deduplicates indices
//! within batches of a few hundred triangles) shades a shared vertex once only while it is still
//! cached, so the order of a mesh's triangles decides how often each vertex is transformed.
//! Scanned and exported meshes often come in an order with almost no reuse (the Stanford Bunny:
//! 2.05 vertex transforms per triangle, out of at most 3); ordered along a Morton curve of their
//! centroids, neighbouring triangles are drawn together (0.75 for the bunny).
//!
//! Only the GPU copy is reordered, and only when the mesh's own order is poor
//! ([`needs_reordering`]): the built-in shapes, generated ring by ring, keep their order.

use glam::Vec3;

/// Entries of the first-in-first-out vertex cache [`acmr`] models.
pub const CACHE_SIZE: usize = 32;

/// Orders at or above this [`acmr`] are reordered (a regular grid drawn row by row, with rows
/// longer than the cache, scores 1.0; no reuse at all scores 3.0).
pub const REORDER_ABOVE: f64 = 1.2;

/// Average cache miss ratio: vertices transformed per triangle when `triangles` are drawn in
/// order through a FIFO cache of [`CACHE_SIZE`] entries. 0 for no triangles.
#[must_use]
pub fn acmr(triangles: &[[u32; 3]]) -> f64 {
    if triangles.is_empty() {
        return 0.0;
    }
    let mut cache = [u32::MAX; CACHE_SIZE];
    let mut next = 0;
    let mut misses = 0usize;
    for &v in triangles.iter().flatten() {
        if !cache.contains(&v) {
            misses += 1;
            cache[next] = v;
            next = (next + 1) % CACHE_SIZE;
        }
    }
    misses as f64 / triangles.len() as f64
}

/// Whether drawing `triangles` in their order reuses vertices poorly enough to reorder them.
#[must_use]
pub fn needs_reordering(triangles: &[[u32; 3]]) -> bool {
    acmr(triangles) >= REORDER_ABOVE
}

/// Sorts `triangles` along a Morton (Z-order) curve of their centroids within the bounds of
/// `positions`. Triangles with an index outside `positions` or a non-finite centroid go last, in
/// their original order.
pub fn spatial_order(triangles: &mut [[u32; 3]], positions: &[Vec3]) {
    let finite = positions.iter().filter(|p| p.is_finite());
    let (lo, hi) = finite.fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let scale = (hi - lo).max(Vec3::splat(f32::MIN_POSITIVE)).recip() * 1023.0;
    let key = |t: &[u32; 3]| -> u32 {
        let mut sum = Vec3::ZERO;
        for &i in t {
            match positions.get(i as usize) {
                Some(p) => sum += *p,
                None => return u32::MAX,
            }
        }
        let q = ((sum / 3.0 - lo) * scale).clamp(Vec3::ZERO, Vec3::splat(1023.0));
        if !q.is_finite() {
            return u32::MAX;
        }
        spread(q.x as u32) | spread(q.y as u32) << 1 | spread(q.z as u32) << 2
    };
    triangles.sort_by_cached_key(key);
}

/// The 10 low bits of `v` spread to every third bit.
fn spread(v: u32) -> u32 {
    let mut x = v & 0x3ff;
    x = (x | x << 16) & 0x0300_00ff;
    x = (x | x << 8) & 0x0300_f00f;
    x = (x | x << 4) & 0x030c_30c3;
    (x | x << 2) & 0x0924_9249
}

/// Renumbers the vertices of `triangles` in the order they are first used, so vertex fetches
/// walk memory forwards. Returns, for each new index, the old one (a permutation of the
/// vertices used; vertices no triangle uses are left out).
pub fn first_use_order(triangles: &mut [[u32; 3]], vertex_count: usize) -> Vec<u32> {
    let mut new_of_old = vec![u32::MAX; vertex_count];
    let mut old_of_new = Vec::with_capacity(vertex_count);
    for v in triangles.iter_mut().flatten() {
        let Some(slot) = new_of_old.get_mut(*v as usize) else {
            continue;
        };
        if *slot == u32::MAX {
            *slot = old_of_new.len() as u32;
            old_of_new.push(*v);
        }
        *v = *slot;
    }
    old_of_new
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `n`×`n` grid of quads (two triangles each), in row order or shuffled.
    fn grid(n: u32, shuffled: bool) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let at = |x: u32, y: u32| y * (n + 1) + x;
        let positions = (0..=n)
            .flat_map(|y| (0..=n).map(move |x| Vec3::new(x as f32, y as f32, 0.0)))
            .collect();
        let mut t = Vec::new();
        for y in 0..n {
            for x in 0..n {
                t.push([at(x, y), at(x + 1, y), at(x + 1, y + 1)]);
                t.push([at(x, y), at(x + 1, y + 1), at(x, y + 1)]);
            }
        }
        if shuffled {
            // A fixed permutation that scatters neighbours (multiplication by a unit mod len).
            let len = t.len();
            let step = 7919 % len;
            t = (0..len).map(|i| t[(i * step) % len]).collect();
        }
        (positions, t)
    }

    #[test]
    fn morton_keys_interleave_x_y_z() {
        assert_eq!(spread(0), 0);
        assert_eq!(spread(0b1011), 0b1_000_001_001);
        assert_eq!(spread(1023), 0x0924_9249);
        assert_eq!(spread(1024), 0, "only the 10 low bits");
        // The corners of a box, each as a degenerate triangle at it, come out in the order
        // x + 2y + 4z.
        let corners: Vec<Vec3> = (0..8)
            .map(|i| Vec3::new((i & 1) as f32, (i >> 1 & 1) as f32, (i >> 2) as f32) * 3.0 + 5.0)
            .collect();
        let mut t: Vec<[u32; 3]> = [6u32, 1, 7, 0, 3, 5, 2, 4].map(|i| [i, i, i]).to_vec();
        spatial_order(&mut t, &corners);
        assert_eq!(
            t.iter().map(|t| t[0]).collect::<Vec<_>>(),
            (0..8).collect::<Vec<_>>()
        );
    }

    #[test]
    fn acmr_counts_transforms_per_triangle() {
        assert_eq!(acmr(&[]), 0.0);
        assert_eq!(acmr(&[[0, 1, 2]]), 3.0);
        assert_eq!(acmr(&[[0, 1, 2], [2, 1, 3]]), 2.0);
        let (_, rows) = grid(100, false);
        assert!((acmr(&rows) - 1.0).abs() < 0.05, "{}", acmr(&rows));
        assert!(!needs_reordering(&rows));
        let (_, scattered) = grid(100, true);
        assert!(acmr(&scattered) > 2.5 && needs_reordering(&scattered));
    }

    #[test]
    fn spatial_order_restores_reuse_and_keeps_every_triangle() {
        let (positions, mut t) = grid(100, true);
        let mut before = t.clone();
        spatial_order(&mut t, &positions);
        assert!(acmr(&t) < 0.9, "{}", acmr(&t));
        let mut after = t.clone();
        before.sort_unstable();
        after.sort_unstable();
        assert_eq!(before, after, "triangles were lost or changed");
    }

    #[test]
    fn first_use_order_is_a_permutation_that_keeps_the_triangles() {
        let (positions, mut t) = grid(20, true);
        let original = t.clone();
        let old = first_use_order(&mut t, positions.len());
        assert_eq!(old.len(), positions.len());
        let mut seen = old.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..positions.len() as u32).collect::<Vec<_>>());
        for (a, b) in original.iter().zip(&t) {
            assert_eq!(
                *a,
                b.map(|i| old[i as usize]),
                "a triangle changed its vertices"
            );
        }
        // New indices appear in increasing order of first use.
        let mut next = 0;
        for &v in t.iter().flatten() {
            assert!(v <= next);
            next = next.max(v + 1);
        }
    }

    #[test]
    fn bad_indices_and_positions_do_not_panic() {
        let positions = [Vec3::ZERO, Vec3::X, Vec3::NAN];
        let mut t = vec![[0, 1, 2], [0, 1, 9], [0, 1, 0]];
        spatial_order(&mut t, &positions);
        assert_eq!(t.len(), 3);
        let old = first_use_order(&mut t, positions.len());
        assert!(old.len() <= 3);
        spatial_order(&mut [], &[]);
    }
}
