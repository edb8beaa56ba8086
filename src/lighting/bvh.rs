//! A bounding-volume hierarchy over world-space triangles, in f64, for the reference's shadow
//! rays and the reference renderer's primary rays: median splits on the longest axis of the
//! centroids, four triangles a leaf at most, an any-hit segment query and a closest-hit query
//! that names the triangle it met (its index in the list the hierarchy was built from). Plain on
//! purpose: it is part of the oracle.

use glam::DVec3;

/// Triangles a leaf holds at most.
const LEAF: usize = 4;

#[derive(Debug, Clone, Copy)]
struct Node {
    min: DVec3,
    max: DVec3,
    /// Leaf: first triangle and count; inner: the right child's index in `first`, count 0
    /// (the left child follows its parent).
    first: u32,
    count: u32,
}

/// Triangles in a hierarchy of boxes.
#[derive(Debug, Clone, Default)]
pub struct Bvh {
    triangles: Vec<[DVec3; 3]>,
    /// Each triangle's index in the list given to [`Bvh::new`] (the build reorders them).
    ids: Vec<u32>,
    nodes: Vec<Node>,
}

impl Bvh {
    /// Builds the hierarchy over `triangles` (degenerate ones included: they are never hit).
    #[must_use]
    pub fn new(triangles: Vec<[DVec3; 3]>) -> Self {
        let mut items: Vec<([DVec3; 3], u32)> = triangles
            .into_iter()
            .enumerate()
            .map(|(i, t)| (t, i as u32))
            .collect();
        let mut nodes = Vec::with_capacity(2 * items.len() / LEAF + 1);
        if !items.is_empty() {
            let n = items.len();
            build(&mut items, 0, n, &mut nodes);
        }
        let (triangles, ids) = items.into_iter().unzip();
        Self {
            triangles,
            ids,
            nodes,
        }
    }

    /// The closest triangle the ray `origin + t · dir` meets for `t` in `(t_min, t_max)` that
    /// `accept` takes (called with the triangle's index in the list given to [`Bvh::new`] and
    /// `t`; a refused triangle is looked through): its index and `t`. Ties go to the lower
    /// index.
    #[must_use]
    pub fn closest_hit(
        &self,
        origin: DVec3,
        dir: DVec3,
        (t_min, t_max): (f64, f64),
        mut accept: impl FnMut(u32, f64) -> bool,
    ) -> Option<(u32, f64)> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv = DVec3::ONE / dir;
        let mut best: Option<(u32, f64)> = None;
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let node = self.nodes[i];
            let reach = best.map_or(t_max, |b| b.1);
            if !slab(node.min, node.max, origin, inv, t_min, reach) {
                continue;
            }
            if node.count == 0 {
                stack.push(node.first as usize);
                stack.push(i + 1);
                continue;
            }
            let first = node.first as usize;
            for k in first..first + node.count as usize {
                let Some(t) = hit(&self.triangles[k], origin, dir) else {
                    continue;
                };
                let id = self.ids[k];
                let closer = match best {
                    None => t < t_max,
                    Some((b, bt)) => t < bt || (t == bt && id < b),
                };
                if t > t_min && closer && accept(id, t) {
                    best = Some((id, t));
                }
            }
        }
        best
    }

    /// Every triangle that may come within `slope · t` of the ray `origin + t · dir` (unit
    /// `dir`, `t > 0`): a superset of those whose points lie within the angle `atan(slope)` of
    /// it, found by testing each box grown by `slope` times its farthest corner's distance.
    /// Indices in the list given to [`Bvh::new`].
    #[must_use]
    pub fn near_ray(&self, origin: DVec3, dir: DVec3, slope: f64) -> Vec<u32> {
        let mut out = Vec::new();
        if self.nodes.is_empty() {
            return out;
        }
        let inv = DVec3::ONE / dir;
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let node = self.nodes[i];
            let far = (node.min - origin)
                .abs()
                .max((node.max - origin).abs())
                .length();
            let grow = DVec3::splat(slope * far);
            if !slab(
                node.min - grow,
                node.max + grow,
                origin,
                inv,
                0.0,
                f64::INFINITY,
            ) {
                continue;
            }
            if node.count == 0 {
                stack.push(node.first as usize);
                stack.push(i + 1);
                continue;
            }
            let first = node.first as usize;
            out.extend_from_slice(&self.ids[first..first + node.count as usize]);
        }
        out
    }

    /// Every triangle the ray `origin + t · dir` meets for `t` in `(t_min, t_max)`: its index in
    /// the list given to [`Bvh::new`] and `t`, in no particular order.
    #[must_use]
    pub fn all_hits(&self, origin: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> Vec<(u32, f64)> {
        let mut out = Vec::new();
        if self.nodes.is_empty() {
            return out;
        }
        let inv = DVec3::ONE / dir;
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let node = self.nodes[i];
            if !slab(node.min, node.max, origin, inv, t_min, t_max) {
                continue;
            }
            if node.count == 0 {
                stack.push(node.first as usize);
                stack.push(i + 1);
                continue;
            }
            let first = node.first as usize;
            for k in first..first + node.count as usize {
                if let Some(t) = hit(&self.triangles[k], origin, dir) {
                    if t > t_min && t < t_max {
                        out.push((self.ids[k], t));
                    }
                }
            }
        }
        out
    }

    /// How many triangles it holds.
    #[must_use]
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether it holds none.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Whether some triangle meets the segment `origin + t · dir` for `t` in `(t_min, t_max)`.
    #[must_use]
    pub fn any_hit(&self, origin: DVec3, dir: DVec3, t_min: f64, t_max: f64) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let inv = DVec3::ONE / dir;
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let node = self.nodes[i];
            if !slab(node.min, node.max, origin, inv, t_min, t_max) {
                continue;
            }
            if node.count > 0 {
                let first = node.first as usize;
                let end = first + node.count as usize;
                if self.triangles[first..end]
                    .iter()
                    .any(|t| hit(t, origin, dir).is_some_and(|s| s > t_min && s < t_max))
                {
                    return true;
                }
            } else {
                stack.push(node.first as usize);
                stack.push(i + 1);
            }
        }
        false
    }
}

fn bounds(triangles: &[([DVec3; 3], u32)]) -> (DVec3, DVec3) {
    triangles.iter().flat_map(|t| &t.0).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

fn centroid(t: &[DVec3; 3]) -> DVec3 {
    (t[0] + t[1] + t[2]) / 3.0
}

/// Builds the node of `triangles[start..end]` and its subtree; returns its index.
fn build(
    triangles: &mut [([DVec3; 3], u32)],
    start: usize,
    end: usize,
    nodes: &mut Vec<Node>,
) -> usize {
    let (min, max) = bounds(&triangles[start..end]);
    let index = nodes.len();
    nodes.push(Node {
        min,
        max,
        first: start as u32,
        count: (end - start) as u32,
    });
    if end - start <= LEAF {
        return index;
    }
    let (cmin, cmax) = triangles[start..end].iter().map(|t| centroid(&t.0)).fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), c| (lo.min(c), hi.max(c)),
    );
    let extent = cmax - cmin;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = start + (end - start) / 2;
    triangles[start..end].select_nth_unstable_by(mid - start, |a, b| {
        centroid(&a.0)[axis].total_cmp(&centroid(&b.0)[axis])
    });
    build(triangles, start, mid, nodes);
    let right = build(triangles, mid, end, nodes);
    nodes[index].first = right as u32;
    nodes[index].count = 0;
    index
}

/// Whether the ray meets the box within `(t_min, t_max)` (slab test; `inv` = 1 / direction).
fn slab(min: DVec3, max: DVec3, origin: DVec3, inv: DVec3, t_min: f64, t_max: f64) -> bool {
    let (mut lo, mut hi) = (t_min, t_max);
    for a in 0..3 {
        let (t0, t1) = ((min[a] - origin[a]) * inv[a], (max[a] - origin[a]) * inv[a]);
        let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (t1, t0) };
        // NaN (0 · inf: the origin on a slab plane, parallel to it) keeps the interval.
        if t0 > lo {
            lo = t0;
        }
        if t1 < hi {
            hi = t1;
        }
        if lo > hi {
            return false;
        }
    }
    true
}

/// The ray parameter where `origin + t · dir` meets triangle `t` (Möller–Trumbore), if it does;
/// a degenerate (zero-area) triangle is never met.
#[must_use]
pub fn hit(tri: &[DVec3; 3], origin: DVec3, dir: DVec3) -> Option<f64> {
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let p = dir.cross(e2);
    let det = e1.dot(p);
    let scale = e1.length() * e2.length() * dir.length();
    if det.is_nan() || det.abs() <= 1e-14 * scale {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - tri[0];
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(e2.dot(q) * inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(y: f64) -> Vec<[DVec3; 3]> {
        let c = |x: f64, z: f64| DVec3::new(x, y, z);
        vec![
            [c(-1.0, -1.0), c(1.0, -1.0), c(1.0, 1.0)],
            [c(-1.0, -1.0), c(1.0, 1.0), c(-1.0, 1.0)],
        ]
    }

    #[test]
    fn a_segment_through_a_quad_hits_it_and_one_beside_it_does_not() {
        let bvh = Bvh::new(quad(1.0));
        assert!(bvh.any_hit(DVec3::ZERO, DVec3::Y * 2.0, 1e-9, 1.0));
        // Stopping short of it, or starting past it.
        assert!(!bvh.any_hit(DVec3::ZERO, DVec3::Y * 2.0, 1e-9, 0.49));
        assert!(!bvh.any_hit(DVec3::ZERO, DVec3::Y * 2.0, 0.51, 1.0));
        assert!(!bvh.any_hit(DVec3::new(1.5, 0.0, 0.0), DVec3::Y, 1e-9, 10.0));
        assert!(!bvh.any_hit(DVec3::ZERO, -DVec3::Y, 1e-9, 10.0));
    }

    #[test]
    fn many_triangles_agree_with_brute_force() {
        // A grid of small quads at varying heights, and rays in many directions.
        let mut tris = Vec::new();
        for i in 0..20 {
            for j in 0..20 {
                let (x, z) = (f64::from(i) * 0.3 - 3.0, f64::from(j) * 0.3 - 3.0);
                let y = ((i * 7 + j * 3) % 5) as f64 * 0.2;
                let c = |dx: f64, dz: f64| DVec3::new(x + dx, y, z + dz);
                tris.push([c(0.0, 0.0), c(0.2, 0.0), c(0.2, 0.2)]);
            }
        }
        let bvh = Bvh::new(tris.clone());
        assert_eq!(bvh.len(), 400);
        let mut hits = 0;
        for k in 0..500 {
            let a = f64::from(k) * 0.618;
            let origin = DVec3::new(a.sin() * 3.0, -1.0, a.cos() * 3.0);
            let dir = DVec3::new((a * 3.1).sin(), 2.0, (a * 1.7).cos());
            let brute = tris
                .iter()
                .any(|t| hit(t, origin, dir).is_some_and(|s| s > 1e-9 && s < 10.0));
            assert_eq!(bvh.any_hit(origin, dir, 1e-9, 10.0), brute, "ray {k}");
            hits += usize::from(brute);
        }
        assert!(hits > 20 && hits < 480, "{hits}");
    }

    #[test]
    fn the_closest_hit_names_the_nearest_accepted_triangle() {
        let mut tris = quad(1.0);
        tris.extend(quad(2.0));
        tris.extend(quad(3.0));
        let bvh = Bvh::new(tris.clone());
        let (o, d) = (DVec3::new(0.3, 0.0, 0.2), DVec3::Y);
        let (id, t) = bvh.closest_hit(o, d, (0.0, 10.0), |_, _| true).unwrap();
        assert!((t - 1.0).abs() < 1e-12 && id < 2, "{id} {t}");
        // Refusing the first plane's triangles shows the second.
        let (id, t) = bvh.closest_hit(o, d, (0.0, 10.0), |i, _| i >= 2).unwrap();
        assert!((t - 2.0).abs() < 1e-12 && (2..4).contains(&id), "{id} {t}");
        assert!(bvh.closest_hit(o, d, (0.0, 0.5), |_, _| true).is_none());
        let mut all = bvh.all_hits(o, d, 0.0, 10.0);
        all.sort_by(|a, b| a.1.total_cmp(&b.1));
        assert_eq!(all.len(), 3);
        for (k, (id, t)) in all.iter().enumerate() {
            assert!((t - (k as f64 + 1.0)).abs() < 1e-12);
            assert_eq!(hit(&tris[*id as usize], o, d), Some(*t));
        }
    }

    #[test]
    fn zero_area_triangles_are_never_hit() {
        let p = DVec3::new(0.0, 1.0, 0.0);
        let line = [p, p + DVec3::X, p + 2.0 * DVec3::X];
        assert!(hit(&line, DVec3::ZERO, DVec3::Y).is_none());
        assert!(!Bvh::new(vec![line, [p, p, p]]).any_hit(DVec3::ZERO, DVec3::Y, 0.0, 9.0));
        assert!(!Bvh::new(Vec::new()).any_hit(DVec3::ZERO, DVec3::Y, 0.0, 9.0));
    }
}
