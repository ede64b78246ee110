//! Convex regions of the ground plane held as support functions on a fixed fan of
//! directions: `h[i] = max over the region of x·cos θi + y·sin θi` (x east, y north).
//!
//! Every region is the polygon `∩ {p : p·u_i ≤ h[i]}`. With one fixed set of normals,
//! translation and Minkowski sum add support values, intersection takes their minimum,
//! and erosion by a disk subtracts a constant; after an intersection the values are
//! "tightened" (made to touch the polygon) so later Minkowski sums stay exact. A disk is
//! its circumscribed N-gon: within r·(1/cos(π/N) − 1) = 0.12 % of r for N = 64.

use std::f64::consts::PI;
use std::sync::OnceLock;

/// Number of support directions (a multiple of 4, so the axis directions are included).
pub const DIRECTIONS: usize = 64;

/// Unit vectors of the support directions, counter-clockwise from east.
pub fn directions() -> &'static [(f64, f64); DIRECTIONS] {
    static DIRS: OnceLock<[(f64, f64); DIRECTIONS]> = OnceLock::new();
    DIRS.get_or_init(|| {
        let mut d = [(0.0, 0.0); DIRECTIONS];
        for (i, v) in d.iter_mut().enumerate() {
            let a = 2.0 * PI * i as f64 / DIRECTIONS as f64;
            *v = (a.cos(), a.sin());
        }
        d
    })
}

/// The point of segment a–b nearest to p.
fn closest_on_segment(a: (f64, f64), b: (f64, f64), p: (f64, f64)) -> (f64, f64) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    if len2 == 0.0 {
        return a;
    }
    let t = (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0);
    (a.0 + t * dx, a.1 + t * dy)
}

/// A convex polygon (possibly empty) in local east/north metres.
#[derive(Debug, Clone, PartialEq)]
pub struct Convex {
    h: [f64; DIRECTIONS],
    empty: bool,
}

impl Convex {
    /// Support values direct; the caller promises they are tight or calls [`Convex::tighten`].
    pub fn from_support(h: [f64; DIRECTIONS]) -> Self {
        Self { h, empty: false }
    }

    pub fn empty() -> Self {
        Self {
            h: [f64::NEG_INFINITY; DIRECTIONS],
            empty: true,
        }
    }

    pub fn point(x: f64, y: f64) -> Self {
        Self::disk(x, y, 0.0)
    }

    /// The disk of radius `r` around (x, y), as its circumscribed polygon.
    pub fn disk(x: f64, y: f64, r: f64) -> Self {
        let mut h = [0.0; DIRECTIONS];
        for (hi, (c, s)) in h.iter_mut().zip(directions()) {
            *hi = x * c + y * s + r;
        }
        Self { h, empty: r < 0.0 }
    }

    pub fn is_empty(&self) -> bool {
        self.empty
    }

    pub fn support(&self) -> &[f64; DIRECTIONS] {
        &self.h
    }

    /// Minkowski sum with a disk of radius `r` (shrinks by −r if r < 0: erosion).
    pub fn grown(&self, r: f64) -> Self {
        if self.empty {
            return Self::empty();
        }
        let mut out = self.clone();
        out.h.iter_mut().for_each(|h| *h += r);
        if r < 0.0 {
            out.tighten();
        }
        out
    }

    /// Erosion by a disk: the points whose whole `margin_m` neighbourhood is inside.
    pub fn eroded(&self, margin_m: f64) -> Self {
        self.grown(-margin_m)
    }

    pub fn translated(&self, dx: f64, dy: f64) -> Self {
        if self.empty {
            return Self::empty();
        }
        let mut out = self.clone();
        for (h, (c, s)) in out.h.iter_mut().zip(directions()) {
            *h += dx * c + dy * s;
        }
        out
    }

    /// Intersection, tightened.
    pub fn intersection(&self, other: &Convex) -> Self {
        if self.empty || other.empty {
            return Self::empty();
        }
        let mut h = self.h;
        for (a, b) in h.iter_mut().zip(&other.h) {
            *a = a.min(*b);
        }
        let mut out = Self { h, empty: false };
        out.tighten();
        out
    }

    /// Intersection of many regions, tightened once.
    pub fn intersect_all<'a>(regions: impl IntoIterator<Item = &'a Convex>) -> Self {
        let mut h = [f64::INFINITY; DIRECTIONS];
        for r in regions {
            if r.empty {
                return Self::empty();
            }
            for (a, b) in h.iter_mut().zip(&r.h) {
                *a = a.min(*b);
            }
        }
        let mut out = Self { h, empty: false };
        out.tighten();
        out
    }

    /// True if the point is inside (within `tol_m`).
    pub fn contains(&self, x: f64, y: f64, tol_m: f64) -> bool {
        !self.empty
            && self
                .h
                .iter()
                .zip(directions())
                .all(|(h, (c, s))| x * c + y * s <= h + tol_m)
    }

    /// How far inside the point is, m: the distance to the nearest supporting line,
    /// positive inside, negative outside (outside, a lower bound of the distance to the
    /// region: use [`Convex::nearest`] for the point itself). `None` if empty.
    pub fn margin_m(&self, x: f64, y: f64) -> Option<f64> {
        (!self.empty).then(|| {
            self.h
                .iter()
                .zip(directions())
                .map(|(h, (c, s))| h - (x * c + y * s))
                .fold(f64::INFINITY, f64::min)
        })
    }

    /// The point of the region nearest to (x, y): the point itself when inside, else its
    /// projection on the nearest edge. `None` if empty.
    pub fn nearest(&self, x: f64, y: f64) -> Option<(f64, f64)> {
        if self.contains(x, y, 0.0) {
            return Some((x, y));
        }
        let v = self.vertices();
        let n = v.len();
        (0..n)
            .map(|i| closest_on_segment(v[i], v[(i + 1) % n], (x, y)))
            .min_by(|a, b| {
                let d = |q: &(f64, f64)| (q.0 - x).hypot(q.1 - y);
                d(a).total_cmp(&d(b))
            })
    }

    /// Polygon vertices, counter-clockwise; empty if the region is empty. A single
    /// point or a segment comes back as repeated vertices.
    pub fn vertices(&self) -> Vec<(f64, f64)> {
        if self.empty {
            return Vec::new();
        }
        match active_lines(&self.h) {
            Some(lines) => polygon(&self.h, &lines),
            None => Vec::new(),
        }
    }

    pub fn area_m2(&self) -> f64 {
        let v = self.vertices();
        let n = v.len();
        (0..n)
            .map(|i| {
                let (a, b) = (v[i], v[(i + 1) % n]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f64>()
            / 2.0
    }

    /// Mean of the vertices (a point inside).
    pub fn centroid(&self) -> Option<(f64, f64)> {
        let v = self.vertices();
        if v.is_empty() {
            return None;
        }
        let n = v.len() as f64;
        Some((
            v.iter().map(|p| p.0).sum::<f64>() / n,
            v.iter().map(|p| p.1).sum::<f64>() / n,
        ))
    }

    /// Lowers every support value to where the polygon actually reaches, or marks the
    /// region empty when the half-planes have no common point.
    pub fn tighten(&mut self) {
        if self.empty {
            return;
        }
        let Some(lines) = active_lines(&self.h) else {
            *self = Self::empty();
            return;
        };
        let verts = polygon(&self.h, &lines);
        let dirs = directions();
        let n = lines.len();
        for k in 0..n {
            let (a, b) = (lines[k], lines[(k + 1) % n]);
            let v = verts[k];
            // Directions strictly between two consecutive active normals are supported
            // at the vertex where those two edges meet.
            let mut i = (a + 1) % DIRECTIONS;
            while i != b {
                self.h[i] = v.0 * dirs[i].0 + v.1 * dirs[i].1;
                i = (i + 1) % DIRECTIONS;
            }
        }
    }
}

/// Where the boundary lines of normals `i` and `j` cross.
fn meet(h: &[f64; DIRECTIONS], i: usize, j: usize) -> (f64, f64) {
    let d = directions();
    let (a1, b1, c1) = (d[i].0, d[i].1, h[i]);
    let (a2, b2, c2) = (d[j].0, d[j].1, h[j]);
    let det = a1 * b2 - a2 * b1;
    ((c1 * b2 - c2 * b1) / det, (a1 * c2 - a2 * c1) / det)
}

fn outside(h: &[f64; DIRECTIONS], p: (f64, f64), line: usize) -> bool {
    let d = directions()[line];
    let scale = 1.0 + h[line].abs();
    p.0 * d.0 + p.1 * d.1 > h[line] + 1e-9 * scale
}

/// The half-planes that bound the polygon, in angle order (deque half-plane
/// intersection; the normals are already sorted), or `None` if the polygon is empty.
fn active_lines(h: &[f64; DIRECTIONS]) -> Option<Vec<usize>> {
    let mut dq: std::collections::VecDeque<usize> =
        std::collections::VecDeque::with_capacity(DIRECTIONS);
    for line in 0..DIRECTIONS {
        while dq.len() >= 2 && outside(h, meet(h, dq[dq.len() - 2], dq[dq.len() - 1]), line) {
            dq.pop_back();
        }
        while dq.len() >= 2 && outside(h, meet(h, dq[0], dq[1]), line) {
            dq.pop_front();
        }
        dq.push_back(line);
    }
    loop {
        let n = dq.len();
        if n >= 3 && outside(h, meet(h, dq[n - 2], dq[n - 1]), dq[0]) {
            dq.pop_back();
        } else if n >= 3 && outside(h, meet(h, dq[0], dq[1]), dq[n - 1]) {
            dq.pop_front();
        } else {
            break;
        }
    }
    if dq.len() < 3 {
        return None;
    }
    // Consecutive normals must turn by less than half a turn, else the region is empty.
    let lines: Vec<usize> = dq.into_iter().collect();
    let n = lines.len();
    let half = DIRECTIONS / 2;
    for k in 0..n {
        let gap = (lines[(k + 1) % n] + DIRECTIONS - lines[k]) % DIRECTIONS;
        if gap >= half {
            return None;
        }
    }
    // Every vertex must satisfy every half-plane (catches an empty set the deque kept).
    let verts = polygon(h, &lines);
    let ok = verts
        .iter()
        .all(|&p| (0..DIRECTIONS).all(|l| !outside(h, p, l)));
    ok.then_some(lines)
}

/// Vertex k is where active line k meets active line k + 1.
fn polygon(h: &[f64; DIRECTIONS], lines: &[usize]) -> Vec<(f64, f64)> {
    let n = lines.len();
    (0..n)
        .map(|k| meet(h, lines[k], lines[(k + 1) % n]))
        .collect()
}

#[cfg(test)]
mod tests {

    #[test]
    fn margin_and_nearest_point_of_a_square_like_disk() {
        let d = Convex::disk(0.0, 0.0, 100.0);
        // Inside: the distance to the circumscribed polygon's nearest side (the axis sides at 100 m).
        let m = d.margin_m(60.0, 0.0).unwrap();
        assert!((m - 40.0).abs() < 1e-9, "{m}");
        assert_eq!(d.nearest(60.0, 0.0), Some((60.0, 0.0)));
        // Outside along an axis: 50 m out, and the nearest point is on that side.
        assert!((d.margin_m(150.0, 0.0).unwrap() + 50.0).abs() < 1e-9);
        let (x, y) = d.nearest(150.0, 0.0).unwrap();
        assert!((x - 100.0).abs() < 1e-6 && y.abs() < 1e-6, "{x} {y}");
        // Outside on a diagonal: nearest point within the polygon's 0.12 % of the circle.
        let (x, y) = d.nearest(300.0, 300.0).unwrap();
        assert!((x.hypot(y) - 100.0).abs() < 0.2, "{x} {y}");
        assert!((x - y).abs() < 1e-6);
        assert_eq!(Convex::empty().margin_m(0.0, 0.0), None);
        assert_eq!(Convex::empty().nearest(0.0, 0.0), None);
    }

    use super::*;

    #[test]
    fn a_disk_polygon_touches_the_circle_at_every_edge() {
        let d = Convex::disk(100.0, -50.0, 1000.0);
        let v = d.vertices();
        assert_eq!(v.len(), DIRECTIONS);
        let outer = 1000.0 / (PI / DIRECTIONS as f64).cos();
        for (x, y) in v {
            assert!(((x - 100.0).hypot(y + 50.0) - outer).abs() < 1e-6);
        }
        let area = d.area_m2();
        let exact = DIRECTIONS as f64 * 1000.0f64.powi(2) * (PI / DIRECTIONS as f64).tan();
        assert!((area - exact).abs() < 1e-6 * exact);
    }

    #[test]
    fn overlapping_disks_intersect_to_a_lens_inside_both() {
        let a = Convex::disk(0.0, 0.0, 1000.0);
        let b = Convex::disk(1500.0, 0.0, 1000.0);
        let i = a.intersection(&b);
        assert!(!i.is_empty());
        // The lens spans x from 500 to 1000 on the axis (exact: axis normals are in the fan).
        assert!((i.support()[0] - 1000.0).abs() < 1e-9);
        assert!((-i.support()[DIRECTIONS / 2] - 500.0).abs() < 1e-9);
        for (x, y) in i.vertices() {
            assert!(a.contains(x, y, 1e-6) && b.contains(x, y, 1e-6));
        }
    }

    #[test]
    fn far_apart_disks_do_not_intersect() {
        let a = Convex::disk(0.0, 0.0, 1000.0);
        let b = Convex::disk(0.0, 2500.0, 1000.0);
        assert!(a.intersection(&b).is_empty());
    }

    #[test]
    fn tightening_makes_minkowski_sums_exact_after_an_intersection() {
        // A lens grown by 200 m must contain exactly the points within 200 m of the lens:
        // its support in every direction is the lens's plus 200.
        let lens = Convex::disk(0.0, 0.0, 1000.0).intersection(&Convex::disk(1500.0, 0.0, 1000.0));
        let grown = lens.grown(200.0);
        let v = lens.vertices();
        for (i, (c, s)) in directions().iter().enumerate() {
            let reach = v
                .iter()
                .map(|p| p.0 * c + p.1 * s)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (grown.support()[i] - (reach + 200.0)).abs() < 1e-6,
                "direction {i}"
            );
        }
    }

    #[test]
    fn eroding_a_disk_by_its_radius_leaves_its_centre() {
        let d = Convex::disk(10.0, 20.0, 500.0).eroded(499.0);
        let (cx, cy) = d.centroid().unwrap();
        assert!((cx - 10.0).abs() < 1e-6 && (cy - 20.0).abs() < 1e-6);
        assert!(Convex::disk(10.0, 20.0, 500.0).eroded(501.0).is_empty());
    }
}
