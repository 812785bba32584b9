//! Contract: non-dominated sorting, crowding distance and hypervolume agree with
//! hand-made sets and with independent brute-force computations.

use flipflow::optimize::crowding::crowding_distance;
use flipflow::optimize::dominance::{dominates, non_dominated_sort};
use flipflow::optimize::hypervolume_2d;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn pts(v: &[[f64; 2]]) -> Vec<Vec<f64>> {
    v.iter().map(|p| p.to_vec()).collect()
}

#[test]
fn hand_made_set_sorts_into_its_fronts() {
    // Front 1: (1,4) (2,2) (4,1); front 2: (3,3) (2,5) (5,2); front 3: (4,4); (6,6) last.
    let o = pts(&[
        [3.0, 3.0],
        [1.0, 4.0],
        [6.0, 6.0],
        [2.0, 2.0],
        [4.0, 4.0],
        [2.0, 5.0],
        [4.0, 1.0],
        [5.0, 2.0],
    ]);
    let fronts = non_dominated_sort(&o, &[0.0; 8]);
    assert_eq!(fronts, vec![vec![1, 3, 6], vec![0, 5, 7], vec![4], vec![2]]);
}

#[test]
fn infeasible_points_rank_behind_feasible_ones_by_violation() {
    let o = pts(&[[0.0, 0.0], [5.0, 5.0], [1.0, 1.0], [0.5, 0.5]]);
    let fronts = non_dominated_sort(&o, &[2.0, 0.0, 1.0, 1.0]);
    // Feasible (5,5) first, whatever its objectives; then the two with violation 1
    // (equal violations do not dominate each other, even though (0.5,0.5) has better
    // objectives than (1,1)); violation 2 last.
    assert_eq!(fronts, vec![vec![1], vec![2, 3], vec![0]]);
}

#[test]
fn sort_matches_brute_force_definition_on_random_sets() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..20 {
        let n = 40;
        // Integer-valued objectives in 3-D so that ties and equal points occur.
        let o: Vec<Vec<f64>> = (0..n)
            .map(|_| {
                (0..3)
                    .map(|_| f64::from(rng.random_range(0..6u8)))
                    .collect()
            })
            .collect();
        let v = vec![0.0; n];
        let fronts = non_dominated_sort(&o, &v);
        assert_eq!(fronts.iter().map(Vec::len).sum::<usize>(), n);
        // Front k = points not dominated by anything outside fronts < k (peeling).
        let mut left: Vec<usize> = (0..n).collect();
        for front in &fronts {
            let mut expected: Vec<usize> = left
                .iter()
                .copied()
                .filter(|&i| !left.iter().any(|&j| dominates(&o[j], 0.0, &o[i], 0.0)))
                .collect();
            expected.sort_unstable();
            assert_eq!(front, &expected);
            left.retain(|i| !front.contains(i));
        }
    }
}

#[test]
fn crowding_distance_of_a_hand_made_front() {
    // Ranges 4 and 4. Inner points: (1,2): (2−0)/4 + (4−1)/4 = 1.25;
    // (2,1): (4−1)/4 + (2−0)/4 = 1.25.
    let o = pts(&[[0.0, 4.0], [1.0, 2.0], [2.0, 1.0], [4.0, 0.0]]);
    let d = crowding_distance(&o, &[0, 1, 2, 3]);
    assert!(d[0].is_infinite() && d[3].is_infinite());
    assert!((d[1] - 1.25).abs() < 1e-15 && (d[2] - 1.25).abs() < 1e-15);
    // Evenly spaced points on a line all have 2·(2/(n−1)).
    let o: Vec<Vec<f64>> = (0..5)
        .map(|i| vec![f64::from(i), 4.0 - f64::from(i)])
        .collect();
    let d = crowding_distance(&o, &[0, 1, 2, 3, 4]);
    for &di in &d[1..4] {
        assert!((di - 1.0).abs() < 1e-15, "{d:?}");
    }
    // Two or fewer points: all boundary.
    assert!(
        crowding_distance(&o, &[1, 3])
            .iter()
            .all(|d| d.is_infinite())
    );
}

#[test]
fn hypervolume_of_hand_made_sets() {
    assert_eq!(hypervolume_2d(&[[0.5, 0.5]], [1.0, 1.0]), 0.25);
    // Inclusion–exclusion: 0.5 + 0.5 − 0.25.
    assert_eq!(hypervolume_2d(&[[0.0, 0.5], [0.5, 0.0]], [1.0, 1.0]), 0.75);
    // Dominated, duplicate and outside points add nothing.
    let hv = hypervolume_2d(
        &[
            [0.0, 0.5],
            [0.5, 0.0],
            [0.6, 0.6],
            [0.5, 0.0],
            [2.0, -1.0],
            [1.0, 0.0],
        ],
        [1.0, 1.0],
    );
    assert_eq!(hv, 0.75);
    assert_eq!(hypervolume_2d(&[], [1.0, 1.0]), 0.0);
}

#[test]
fn hypervolume_matches_union_of_rectangles_on_a_grid() {
    // Independent computation: points on a 1/64 grid; the dominated region is a union
    // of grid cells, counted cell by cell.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..10 {
        let points: Vec<[f64; 2]> = (0..15)
            .map(|_| {
                [
                    f64::from(rng.random_range(0..64u8)) / 64.0,
                    f64::from(rng.random_range(0..64u8)) / 64.0,
                ]
            })
            .collect();
        let mut cells = 0usize;
        for i in 0..64 {
            for j in 0..64 {
                let (cx, cy) = ((f64::from(i) + 0.5) / 64.0, (f64::from(j) + 0.5) / 64.0);
                if points.iter().any(|p| p[0] <= cx && p[1] <= cy) {
                    cells += 1;
                }
            }
        }
        let expected = cells as f64 / 4096.0;
        let hv = hypervolume_2d(&points, [1.0, 1.0]);
        assert!((hv - expected).abs() < 1e-12, "{hv} vs {expected}");
    }
}
