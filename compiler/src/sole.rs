//! Sole geometry of wrench-cone contacts: explicit corners become the rectangle the program
//! format holds (`half_size` centred on the contact frame), exact for an axis-aligned rectangle,
//! otherwise the largest axis-aligned rectangle inscribed in the corners' polygon (conservative).

/// A rectangle in a plane parallel to the contact frame's x-y plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Centre in the contact frame (m).
    pub center: [f64; 3],
    /// Half sizes along x and y (m).
    pub half_size: [f64; 2],
    /// True when the rectangle is exactly the corners given.
    pub exact: bool,
}

/// The sole rectangle of `corners`, or `None` when they do not share one `z`.
pub fn rectangle(corners: &[[f64; 3]]) -> Option<Rect> {
    let z = corners.first()?[2];
    if corners.iter().any(|c| (c[2] - z).abs() > 1e-9) {
        return None;
    }
    let pts: Vec<[f64; 2]> = corners.iter().map(|c| [c[0], c[1]]).collect();
    let (xmin, xmax) = minmax(pts.iter().map(|p| p[0]));
    let (ymin, ymax) = minmax(pts.iter().map(|p| p[1]));
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9;
    let on_box = pts.iter().all(|p| {
        (close(p[0], xmin) || close(p[0], xmax)) && (close(p[1], ymin) || close(p[1], ymax))
    });
    let has = |x: f64, y: f64| pts.iter().any(|p| close(p[0], x) && close(p[1], y));
    let rect = on_box && has(xmin, ymin) && has(xmin, ymax) && has(xmax, ymin) && has(xmax, ymax);
    let ([x0, x1], [y0, y1]) = if rect {
        ([xmin, xmax], [ymin, ymax])
    } else {
        inscribed(&hull(&pts))?
    };
    Some(Rect {
        center: [(x0 + x1) / 2.0, (y0 + y1) / 2.0, z],
        half_size: [(x1 - x0) / 2.0, (y1 - y0) / 2.0],
        exact: rect,
    })
}

fn minmax(it: impl Iterator<Item = f64>) -> (f64, f64) {
    it.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    })
}

/// Convex hull (counter-clockwise, monotone chain).
fn hull(pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = pts
        .iter()
        .copied()
        .filter(|q| q.iter().all(|x| x.is_finite()))
        .collect();
    p.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut h: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = h.len();
        let it: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in it {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

/// The vertical slice `[lo, hi]` of the convex polygon `h` at `x`.
fn slice(h: &[[f64; 2]], x: f64) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for i in 0..h.len() {
        let (a, b) = (h[i], h[(i + 1) % h.len()]);
        let (xa, xb) = (a[0].min(b[0]), a[0].max(b[0]));
        if x < xa - 1e-12 || x > xb + 1e-12 {
            continue;
        }
        let ys: Vec<f64> = if (b[0] - a[0]).abs() < 1e-15 {
            vec![a[1], b[1]]
        } else {
            let t = ((x - a[0]) / (b[0] - a[0])).clamp(0.0, 1.0);
            vec![a[1] + t * (b[1] - a[1])]
        };
        for y in ys {
            lo = lo.min(y);
            hi = hi.max(y);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// Largest axis-aligned rectangle inside the convex polygon `h` (grid search over x; for a
/// convex polygon the y-range over `[x0, x1]` is the intersection of the slices at its ends).
fn inscribed(h: &[[f64; 2]]) -> Option<([f64; 2], [f64; 2])> {
    if h.len() < 3 {
        return None;
    }
    let (xmin, xmax) = minmax(h.iter().map(|p| p[0]));
    const N: usize = 96;
    let xs: Vec<f64> = (0..=N)
        .map(|i| xmin + (xmax - xmin) * i as f64 / N as f64)
        .collect();
    let sl: Vec<Option<(f64, f64)>> = xs.iter().map(|&x| slice(h, x)).collect();
    let mut best: Option<(f64, [f64; 2], [f64; 2])> = None;
    for i in 0..=N {
        for j in i + 1..=N {
            let (Some(a), Some(b)) = (sl[i], sl[j]) else {
                continue;
            };
            let (y0, y1) = (a.0.max(b.0), a.1.min(b.1));
            let area = (xs[j] - xs[i]) * (y1 - y0);
            if y1 > y0 && best.is_none_or(|(ba, _, _)| area > ba) {
                best = Some((area, [xs[i], xs[j]], [y0, y1]));
            }
        }
    }
    best.map(|(_, x, y)| (x, y))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangle_is_exact() {
        let r = rectangle(&[
            [0.1, 0.065, 0.0],
            [-0.1, 0.065, 0.0],
            [-0.1, -0.065, 0.0],
            [0.1, -0.065, 0.0],
        ])
        .unwrap();
        assert!(r.exact);
        assert_eq!(r.half_size, [0.1, 0.065]);
        assert_eq!(r.center, [0.0, 0.0, 0.0]);
    }

    #[test]
    fn g1_trapezoid_is_inscribed() {
        let r = rectangle(&[
            [0.12, 0.03, -0.035],
            [-0.05, 0.025, -0.035],
            [-0.05, -0.025, -0.035],
            [0.12, -0.03, -0.035],
        ])
        .unwrap();
        assert!(!r.exact);
        assert!((r.half_size[0] - 0.085).abs() < 1e-9 && (r.half_size[1] - 0.025).abs() < 1e-9);
        assert!((r.center[0] - 0.035).abs() < 1e-9 && r.center[1].abs() < 1e-12);
        assert_eq!(r.center[2], -0.035);
        assert!(rectangle(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.1], [0.0, 1.0, 0.0]]).is_none());
    }
}
