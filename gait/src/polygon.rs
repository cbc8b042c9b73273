//! Plane geometry of support polygons: sole rectangles, convex hulls, signed distances.

use crate::footsteps::Pose2;

/// Corners of a sole rectangle `±half[0] × ±half[1]` centred `center` (sole frame) and placed at
/// `pose` on the ground, counter-clockwise.
pub fn sole_corners(pose: &Pose2, center: [f64; 2], half: [f64; 2]) -> Vec<[f64; 2]> {
    let (s, c) = pose.yaw.sin_cos();
    [
        [half[0], half[1]],
        [-half[0], half[1]],
        [-half[0], -half[1]],
        [half[0], -half[1]],
    ]
    .iter()
    .map(|k| {
        let (lx, ly) = (center[0] + k[0], center[1] + k[1]);
        [pose.x + c * lx - s * ly, pose.y + s * lx + c * ly]
    })
    .collect()
}

fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// Convex hull of points, counter-clockwise, without collinear points (monotone chain).
pub fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = points.to_vec();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &x in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], x) <= 0.0
            {
                hull.pop();
            }
            hull.push(x);
        }
        hull.pop();
    }
    hull
}

/// Signed distance from `p` to the boundary of the convex counter-clockwise polygon `poly`:
/// positive inside, negative outside (the distance to the nearest edge or vertex).
pub fn margin(poly: &[[f64; 2]], p: [f64; 2]) -> f64 {
    let n = poly.len();
    if n == 0 {
        return f64::NEG_INFINITY;
    }
    let seg_dist = |a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let l2 = dx * dx + dy * dy;
        let u = if l2 > 0.0 {
            (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        ((p[0] - a[0] - u * dx).powi(2) + (p[1] - a[1] - u * dy).powi(2)).sqrt()
    };
    let mut dmin = f64::INFINITY;
    let mut inside = n >= 3;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        dmin = dmin.min(seg_dist(a, b));
        if cross(a, b, p) < 0.0 {
            inside = false;
        }
    }
    if inside {
        dmin
    } else {
        -dmin
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_two_rectangles_and_margins() {
        let a = sole_corners(&Pose2::new(0.0, 0.1, 0.0), [0.0, 0.0], [0.1, 0.05]);
        let b = sole_corners(&Pose2::new(0.3, -0.1, 0.0), [0.0, 0.0], [0.1, 0.05]);
        let pts: Vec<_> = a.iter().chain(&b).copied().collect();
        let h = convex_hull(&pts);
        assert_eq!(h.len(), 6, "{h:?}");
        // Centre of a sole: 5 cm from its long edges.
        assert!((margin(&a, [0.0, 0.1]) - 0.05).abs() < 1e-12);
        // Outside by 1 cm.
        assert!((margin(&a, [0.11, 0.1]) + 0.01).abs() < 1e-12);
        // The midpoint between the soles is inside the hull, not inside either sole.
        assert!(margin(&h, [0.15, 0.0]) > 0.0);
        assert!(margin(&a, [0.15, 0.0]) < 0.0);
    }

    #[test]
    fn rotated_sole_corners() {
        let c = sole_corners(
            &Pose2::new(1.0, 0.0, std::f64::consts::FRAC_PI_2),
            [0.0, 0.0],
            [0.1, 0.05],
        );
        // The front-left corner (0.1, 0.05) turns into (−0.05, 0.1).
        assert!((c[0][0] - 0.95).abs() < 1e-12 && (c[0][1] - 0.1).abs() < 1e-12);
    }
}
