//! The equal-error speed-up: what a refined run saves against the cheapest uniform run that is
//! as accurate. The uniform rows of a sweep (`uniform = true`) are put on the log-log plane of
//! error against wall time and joined along their Pareto front (the uniform front); a row's
//! speed-up is the front's wall time at the row's error over the row's own wall time.
//!
//! Between the two uniform rows that bracket a row's error the front is a straight line in
//! log-log (a power law `wall ~ error^-p`, the shape of a convergence curve). A row more
//! accurate than every uniform row is read off the line through the last two (the most
//! accurate) uniform rows, a row less accurate than every one off the line through the first
//! two; both are marked extrapolated: the front was not measured there.

/// A point of the error-cost plane: wall time (s) and error (any positive measure).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cost {
    /// Wall time (s).
    pub wall: f64,
    /// Error.
    pub error: f64,
}

/// The uniform front: the points no other point beats in both wall time and error, by
/// increasing wall time (so decreasing error). Points with a non-positive or non-finite wall
/// time or error are left out.
pub fn front(points: &[Cost]) -> Vec<Cost> {
    let p: Vec<Cost> = points
        .iter()
        .copied()
        .filter(|c| c.wall.is_finite() && c.wall > 0.0 && c.error.is_finite() && c.error > 0.0)
        .collect();
    pareto(&p, |c| *c)
}

/// The items no other item beats in both wall time and error (`cost` of each), by increasing
/// wall time; of equal wall times the lower error first.
pub fn pareto<T: Clone>(items: &[T], cost: impl Fn(&T) -> Cost) -> Vec<T> {
    let mut p: Vec<T> = items.to_vec();
    p.sort_by(|a, b| {
        let (a, b) = (cost(a), cost(b));
        a.wall.total_cmp(&b.wall).then(a.error.total_cmp(&b.error))
    });
    let mut out: Vec<T> = Vec::new();
    for q in p {
        if out.last().is_none_or(|l| cost(&q).error < cost(l).error) {
            out.push(q);
        }
    }
    out
}

/// The front's wall time (s) at `error`, and whether it was extrapolated beyond the front's
/// ends; `None` with fewer than two front points or a non-positive error.
pub fn wall_at(front: &[Cost], error: f64) -> Option<(f64, bool)> {
    if front.len() < 2 || !(error.is_finite() && error > 0.0) {
        return None;
    }
    let n = front.len();
    // Front points run from the least accurate (cheapest) to the most accurate.
    let (k, extrapolated) = if error > front[0].error {
        (0, true)
    } else if error < front[n - 1].error {
        (n - 2, true)
    } else {
        ((0..n - 1).find(|&k| error <= front[k].error && error >= front[k + 1].error)?, false)
    };
    let (a, b) = (front[k], front[k + 1]);
    let slope = (b.wall.ln() - a.wall.ln()) / (b.error.ln() - a.error.ln());
    Some(((a.wall.ln() + (error.ln() - a.error.ln()) * slope).exp(), extrapolated))
}

/// The equal-error speed-up of a run of cost `run` against `front`: the front's wall time at
/// the run's error over the run's wall time, and whether that was extrapolated.
pub fn speedup(front: &[Cost], run: Cost) -> Option<(f64, bool)> {
    if !(run.wall.is_finite() && run.wall > 0.0) {
        return None;
    }
    wall_at(front, run.error).map(|(w, x)| (w / run.wall, x))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(wall: f64, error: f64) -> Cost {
        Cost { wall, error }
    }

    #[test]
    fn the_front_keeps_what_nothing_beats_and_reads_off_a_power_law() {
        // Second-order convergence at a cost ~ N^1.5 ~ dx^-3: wall ~ error^-1.5.
        let law = |e: f64| 10.0 * (e / 0.01f64).powf(-1.5);
        let uniform = [c(law(0.04), 0.04), c(law(0.01), 0.01), c(law(0.0025), 0.0025), c(50.0, 0.05)];
        let f = front(&uniform);
        // The slow and inaccurate point is beaten by the first.
        assert_eq!(f.len(), 3);
        assert!(f.windows(2).all(|w| w[0].wall < w[1].wall && w[0].error > w[1].error));
        // On the law between rows: exact in log-log, not extrapolated.
        let (w, x) = wall_at(&f, 0.005).unwrap();
        assert!((w / law(0.005) - 1.0).abs() < 1e-12 && !x, "{w}");
        // Beyond either end: along the end segment, marked.
        let (w, x) = wall_at(&f, 0.001).unwrap();
        assert!((w / law(0.001) - 1.0).abs() < 1e-12 && x);
        let (w, x) = wall_at(&f, 0.1).unwrap();
        assert!((w / law(0.1) - 1.0).abs() < 1e-12 && x);
        // A refined run as accurate as the 0.01 row at a quarter of its wall time: 4x.
        let (s, x) = speedup(&f, c(law(0.01) / 4.0, 0.01)).unwrap();
        assert!((s - 4.0).abs() < 1e-12 && !x, "{s}");
        // Nothing to read with one uniform point, or for a run of no error.
        assert_eq!(wall_at(&f[..1], 0.01), None);
        assert_eq!(speedup(&f, c(1.0, 0.0)), None);
    }
}
