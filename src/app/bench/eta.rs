//! The time a run has left, from the time its finished steps took. A step's time (beyond its
//! warm-ups' least seconds, known beforehand) is fitted as a sum of three costs: per renderer
//! made (pipelines, maps, the environment), per frame drawn whatever its size (the shadow map
//! and its blur, the sky, submission), and per unit of pixel work (`Step::work`). Which of them
//! dominates depends on the device and the size: at 64x36 on lavapipe the fortress's 2048
//! shadow map is most of a step, at 1280x720 its pixels are. Least squares over the finished
//! steps, each cost at least zero; refined after every step.

/// What a step is made of, for the fit: renderers made, frames drawn, pixel work.
pub(super) type Parts = [f64; 3];

/// The finished steps: their parts and seconds.
#[derive(Default)]
pub(super) struct Eta {
    done: Vec<(Parts, f64)>,
}

/// The subsets of the three costs tried in turn: the first that the finished steps determine
/// with no negative cost is used (a single step, say, determines only one).
const SUBSETS: [&[usize]; 6] = [&[0, 1, 2], &[1, 2], &[0, 2], &[2], &[1], &[0]];

impl Eta {
    pub fn record(&mut self, parts: Parts, seconds: f64) {
        if seconds.is_finite() {
            self.done.push((parts, seconds.max(0.0)));
        }
    }

    /// Seconds the steps made of `left` will take (None before any step finished).
    pub fn predict(&self, left: impl Iterator<Item = Parts>) -> Option<f64> {
        let c = self.costs()?;
        Some(left.map(|p| (0..3).map(|i| c[i] * p[i]).sum::<f64>()).sum())
    }

    /// Each part's cost in seconds (0 for those left out of the fit).
    fn costs(&self) -> Option<[f64; 3]> {
        SUBSETS.iter().filter(|s| s.len() <= self.done.len()).find_map(|s| self.fit(s))
    }

    /// Least squares on the parts `cols` alone; None when they are not determined or a cost
    /// comes out negative.
    fn fit(&self, cols: &[usize]) -> Option<[f64; 3]> {
        let n = cols.len();
        // Each part scaled by its mean, so that frames (tens) and pixels (millions) are
        // solved on one footing.
        let scale: Vec<f64> = cols
            .iter()
            .map(|&c| self.done.iter().map(|(p, _)| p[c].abs()).sum::<f64>() / self.done.len() as f64)
            .collect();
        if scale.iter().any(|s| *s <= 0.0) {
            return None;
        }
        // The normal equations, as an augmented n x (n+1) matrix.
        let mut m = vec![vec![0.0; n + 1]; n];
        for (p, t) in &self.done {
            let x: Vec<f64> = cols.iter().zip(&scale).map(|(&c, s)| p[c] / s).collect();
            for i in 0..n {
                for j in 0..n {
                    m[i][j] += x[i] * x[j];
                }
                m[i][n] += x[i] * t;
            }
        }
        let solution = solve(m)?;
        let mut costs = [0.0; 3];
        for ((&c, s), v) in cols.iter().zip(&scale).zip(solution) {
            if v < 0.0 {
                return None;
            }
            costs[c] = v / s;
        }
        Some(costs)
    }
}

/// Gauss-Jordan elimination with partial pivoting of an augmented matrix; None when singular.
fn solve(mut m: Vec<Vec<f64>>) -> Option<Vec<f64>> {
    let n = m.len();
    let size = m.iter().flat_map(|r| &r[..n]).fold(0.0f64, |a, v| a.max(v.abs()));
    for col in 0..n {
        let pivot = (col..n).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
        if m[pivot][col].abs() <= 1e-9 * size {
            return None;
        }
        m.swap(col, pivot);
        let pivot_row = m[col].clone();
        for (row, r) in m.iter_mut().enumerate() {
            if row != col {
                let f = r[col] / pivot_row[col];
                for (a, b) in r[col..].iter_mut().zip(&pivot_row[col..]) {
                    *a -= f * b;
                }
            }
        }
    }
    Some((0..n).map(|i| m[i][n] / m[i][i]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_is_predicted_before_a_step_finished() {
        assert_eq!(Eta::default().predict([[1.0, 2.0, 3.0]].into_iter()), None);
    }

    #[test]
    fn one_step_predicts_in_proportion_to_the_work() {
        let mut e = Eta::default();
        e.record([1.0, 5.0, 1000.0], 2.0);
        let t = e.predict([[1.0, 5.0, 3000.0]].into_iter()).unwrap();
        assert!((t - 6.0).abs() < 1e-9, "{t}");
    }

    #[test]
    fn the_three_costs_are_recovered_from_steps_that_vary_them() {
        // 0.3 s a renderer, 0.05 s a frame, 1 s per million pixel-frames.
        let truth = |p: Parts| 0.3 * p[0] + 0.05 * p[1] + p[2] / 1e6;
        let steps = [[1.0, 10.0, 14_400.0], [2.0, 8.0, 460_800.0], [1.0, 40.0, 57_600.0], [1.0, 12.0, 2e6]];
        let mut e = Eta::default();
        for p in steps {
            e.record(p, truth(p));
        }
        let big = [1.0, 100.0, 5e7];
        let t = e.predict([big].into_iter()).unwrap();
        assert!((t - truth(big)).abs() < 1e-6 * truth(big), "{t} against {}", truth(big));
    }

    #[test]
    fn a_cost_that_would_be_negative_is_left_out() {
        // The frames alone explain the times; noise must not make the renderers' cost negative.
        let mut e = Eta::default();
        for (p, t) in [([1.0, 10.0, 1e4], 1.01), ([1.0, 20.0, 1e4], 1.99), ([2.0, 30.0, 1e4], 3.0)] {
            e.record(p, t);
        }
        let c = e.costs().unwrap();
        assert!(c.iter().all(|v| *v >= 0.0), "{c:?}");
    }
}
