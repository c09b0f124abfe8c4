//! The solver's decision between the normal-equation fast path and the SVD, on well-posed, ill-conditioned
//! and rank-deficient 4-point stacks: the law (which accumulates `LᵀL` from the stack's rows) and the
//! matrix API (`Solver::solve_projected` on the padded `K × 6` matrix) decide and solve alike, bit for bit, the fast path only runs
//! when the exact condition number allows it (`cond ≤ κ_F ≤ 6 cond`, `κ_F ≤ limit`), and both agree with
//! the SVD's solution.

use vs_core::features::{Select, point::Point};
use vs_core::gain::Gain;
use vs_core::law::{InteractionSource, Servo};
use vs_core::solve::{DEFAULT_FAST_CONDITION_LIMIT, Method, Solver, svd};
use vs_core::stack::Stack;

/// xorshift64*: uniform in [0, 1).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// 4 current points around `(cx, cy)` with spread `spread` (0: all at one place, rank 2), the 4th moved
/// onto the line of the first two when `collinear`.
fn stack(rng: &mut Rng, spread: f64, collinear: bool) -> Stack<8> {
    let mut st = Stack::<8>::new();
    let (cx, cy) = (0.4 * rng.next() - 0.2, 0.4 * rng.next() - 0.2);
    let mut pts: Vec<(f64, f64, f64)> = (0..4)
        .map(|_| (cx + spread * (rng.next() - 0.5), cy + spread * (rng.next() - 0.5), 0.3 + rng.next()))
        .collect();
    if collinear {
        let (a, b) = (pts[0], pts[1]);
        pts[3] = (2.0 * b.0 - a.0, 2.0 * b.1 - a.1, pts[3].2);
        pts[2] = (3.0 * b.0 - 2.0 * a.0, 3.0 * b.1 - 2.0 * a.1, pts[2].2);
    }
    for (i, &(x, y, z)) in pts.iter().enumerate() {
        let d = Point::new(0.1 * (i as f64 - 1.5), 0.05 * i as f64, 0.5).unwrap();
        st.push(&Point::new(x, y, z).unwrap(), &d, Select::ALL).unwrap();
    }
    st
}

#[test]
fn the_fast_path_runs_exactly_where_the_condition_allows_and_agrees_with_the_svd() {
    let mut rng = Rng(0x5EED_1234_ABCD_0001);
    let (mut fast, mut slow) = (0, 0);
    for case in 0..3000 {
        let spread = [0.4, 0.1, 0.02, 1e-3, 1e-5, 0.0][case % 6];
        let st = stack(&mut rng, spread, case % 7 == 3);
        for source in [InteractionSource::Current, InteractionSource::Mean] {
            let mut servo = Servo::<8>::new(Gain::constant(1.0).unwrap(), source);
            let v = servo.step(&st).unwrap();
            let d = *servo.diagnostics();
            let l = match source {
                InteractionSource::Current => st.interaction_full(),
                _ => (st.interaction_full() + st.interaction_desired_full()) * 0.5,
            };
            let e = st.error_full();
            let (x_matrix, info_matrix) = Solver::new().solve(&l, 8, &e);
            // One mechanism (`normal_rows`, the block factors) behind both: the same decision and the same bits.
            assert_eq!(d.method, info_matrix.method, "case {case}: the law and the matrix API decide alike");
            assert_eq!(-v, x_matrix, "case {case}: the law and the matrix API solve alike");
            let exact = svd(&l);
            let cond = exact.condition(8);
            let x_svd = Solver::new().svd_only().solve(&l, 8, &e).0;
            let scale = x_svd.norm().max(1e-300);
            match d.method {
                Method::NormalEquations => {
                    fast += 1;
                    assert!(d.condition_is_bound && d.rank == 6, "case {case}");
                    assert!(
                        d.condition <= DEFAULT_FAST_CONDITION_LIMIT,
                        "case {case}: κ_F {} over the limit",
                        d.condition
                    );
                    assert!(
                        cond <= d.condition * (1.0 + 1e-9) && d.condition <= 6.0 * cond * (1.0 + 1e-9),
                        "case {case}: κ_F {} vs cond {cond}",
                        d.condition
                    );
                    // The normal equations lose ~ε κ_F² (≈ 2e-10 at κ_F = 1e3) times a small constant: 2e-9 seen here.
                    assert!(
                        (-v - x_svd).norm() <= 1e-8 * scale,
                        "case {case}: fast path vs SVD {:e}",
                        (-v - x_svd).norm()
                    );
                    assert!(
                        (x_matrix - x_svd).norm() <= 1e-8 * scale,
                        "case {case}: matrix API vs SVD {:e}, κ_F {}",
                        (x_matrix - x_svd).norm() / scale,
                        d.condition
                    );
                }
                Method::Svd => {
                    slow += 1;
                    // Refused: not positive definite, or κ_F > limit (so cond > limit / 6).
                    assert!(
                        exact.rank(1e-6) < 6 || cond > DEFAULT_FAST_CONDITION_LIMIT / 6.0,
                        "case {case}: the SVD ran on a well-conditioned matrix (cond {cond})"
                    );
                    assert_eq!(d.singular_values, Some(exact.singular_values()), "case {case}");
                    assert!((-v - x_svd).norm() <= 1e-12 * scale, "case {case}");
                }
                Method::Product => panic!("case {case}: no product for current/mean"),
            }
            // Well-posed matrices always take the fast path.
            if cond * 6.0 < DEFAULT_FAST_CONDITION_LIMIT {
                assert_eq!(d.method, Method::NormalEquations, "case {case}: cond {cond}");
            }
        }
    }
    assert!(fast > 1000 && slow > 1000, "both paths exercised: {fast} fast, {slow} SVD");
}
