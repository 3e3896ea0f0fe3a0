//! Spearman's rank correlation with ties: the Pearson correlation of the average ranks
//! (tied values share the mean of the ranks they span).

/// Average ranks of `x`, 1-based: the smallest value has rank 1; a tie of values at sorted
/// positions `i..j` (0-based, `j` exclusive) gives each the rank `(i + 1 + j) / 2`.
pub fn average_ranks(x: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut ranks = vec![0.0; x.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i + 1;
        while j < order.len() && x[order[j]] == x[order[i]] {
            j += 1;
        }
        let rank = 0.5 * ((i + 1 + j) as f64);
        for &k in &order[i..j] {
            ranks[k] = rank;
        }
        i = j;
    }
    ranks
}

/// Spearman's rho of the pairs `(x_i, y_i)`; `None` when the lengths differ, there are fewer
/// than two pairs, a value is not finite, or either side is constant (rho undefined).
pub fn spearman(x: &[f64], y: &[f64]) -> Option<f64> {
    if x.len() != y.len() || x.len() < 2 || !x.iter().chain(y).all(|v| v.is_finite()) {
        return None;
    }
    let (rx, ry) = (average_ranks(x), average_ranks(y));
    let n = x.len() as f64;
    let (mx, my) = (rx.iter().sum::<f64>() / n, ry.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    if sxx == 0.0 || syy == 0.0 {
        return None;
    }
    Some((sxy / (sxx * syy).sqrt()).clamp(-1.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn tied_values_share_their_mean_rank() {
        assert_eq!(
            average_ranks(&[3.0, 1.0, 2.0, 2.0]),
            vec![4.0, 1.0, 2.5, 2.5]
        );
        assert_eq!(average_ranks(&[5.0, 5.0, 5.0]), vec![2.0, 2.0, 2.0]);
    }

    #[test]
    fn a_hand_computed_case_with_ties_gives_three_over_root_ten() {
        // x ranks [1, 2.5, 2.5, 4], y ranks [1, 3, 2, 4], both with mean 2.5:
        // sum dx dy = 2.25 + 0 + 0 + 2.25 = 4.5, sum dx^2 = 4.5, sum dy^2 = 5,
        // rho = 4.5 / sqrt(4.5 * 5) = 3 / sqrt(10).
        let rho = spearman(&[1.0, 2.0, 2.0, 3.0], &[10.0, 30.0, 20.0, 40.0]).unwrap();
        assert!((rho - 3.0 / 10f64.sqrt()).abs() < 1e-12, "{rho}");
    }

    #[test]
    fn without_ties_rho_is_one_minus_six_sum_d_squared_over_n_n2_minus_1() {
        let x = [0.3, 1.7, 0.9, 2.4, 0.1, 5.0];
        let y = [2.0, 1.0, 4.0, 3.0, 6.0, 5.0];
        let (rx, ry) = (average_ranks(&x), average_ranks(&y));
        let d2: f64 = rx.iter().zip(&ry).map(|(a, b)| (a - b).powi(2)).sum();
        let n = x.len() as f64;
        let expected = 1.0 - 6.0 * d2 / (n * (n * n - 1.0));
        assert!((spearman(&x, &y).unwrap() - expected).abs() < 1e-12);
    }

    #[test]
    fn a_constant_side_or_too_few_pairs_leave_rho_undefined() {
        assert_eq!(spearman(&[1.0, 1.0, 1.0], &[1.0, 2.0, 3.0]), None);
        assert_eq!(spearman(&[1.0], &[2.0]), None);
        assert_eq!(spearman(&[1.0, 2.0], &[2.0]), None);
        assert_eq!(spearman(&[1.0, f64::NAN], &[1.0, 2.0]), None);
    }

    proptest! {
        #[test]
        fn rho_is_invariant_under_increasing_maps_and_flips_sign_under_decreasing_ones(
            pairs in proptest::collection::vec((-100i32..100, -100i32..100), 3..20)
        ) {
            let x: Vec<f64> = pairs.iter().map(|p| f64::from(p.0)).collect();
            let y: Vec<f64> = pairs.iter().map(|p| f64::from(p.1)).collect();
            if let Some(rho) = spearman(&x, &y) {
                let up: Vec<f64> = x.iter().map(|v| (v / 50.0).exp() + 3.0).collect();
                let down: Vec<f64> = y.iter().map(|v| -v * v * v).collect();
                prop_assert!((spearman(&up, &y).unwrap() - rho).abs() < 1e-12);
                prop_assert!((spearman(&x, &down).unwrap() + rho).abs() < 1e-12);
                prop_assert!((-1.0..=1.0).contains(&rho));
            }
        }
    }
}
