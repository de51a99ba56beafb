//! Tests of the symbolic dynamics: table 2 of Knudsen, Feldberg & True (1992), the trace
//! recursion, the entropy, exact big-integer traces, bad input, graph properties, itineraries.

use super::poly::bigint_to_f64;
use super::*;
use proptest::prelude::*;

/// Table 2 of the paper (the printed numbers, used as the oracle): tr(A^k), k = 1..20.
const TABLE2_TRACE: [u64; 20] = [
    3, 7, 27, 79, 228, 679, 2019, 5983, 17739, 52612, 156027, 462703, 1372179, 4069303, 12067812,
    35787967, 106131819, 314741623, 933389139, 2768033284,
];

/// Table 2 of the paper: N(k), k = 1..20.
const TABLE2_PRIME: [u64; 20] = [
    3, 2, 8, 18, 45, 108, 288, 738, 1968, 5238, 14184, 38496, 105552, 290520, 804504, 2236374,
    6243048, 17484624, 49125744, 138399030,
];

/// The transition matrix of the paper's section 6, rows `I_1 .. I_5` (the oracle's matrix).
const PAPER_MATRIX: &str = "00001,00011,11100,11111,00111";

fn paper() -> TransitionMatrix {
    m(PAPER_MATRIX)
}

fn m(text: &str) -> TransitionMatrix {
    TransitionMatrix::parse(text).expect("valid test matrix")
}

fn big(e: &Exact) -> BigInt {
    BigInt::from(e.to_biguint())
}

#[test]
fn paper_matrix_parses_and_prints_back() {
    let a = paper();
    assert_eq!(a.size(), 5);
    assert_eq!(a.to_string(), PAPER_MATRIX);
    assert_eq!(a.transitions(), 14);
    assert_eq!(a.get(0, 4), Some(true));
    assert_eq!(a.get(0, 3), Some(false));
    assert_eq!(a.get(5, 0), None);
    let spaced = m(" 0 0 0 0 1 ; 00011\n11100, 11111 ,00111\n");
    assert_eq!(spaced, a);
}

#[test]
fn table_2_traces_and_prime_orbits() {
    let a = paper();
    let traces = a.traces(20).unwrap();
    let counts = a.prime_orbit_counts(20).unwrap();
    for k in 1..=20 {
        assert_eq!(traces[k - 1], Exact::from(TABLE2_TRACE[k - 1]), "tr(A^{k})");
        assert_eq!(counts[k - 1], Exact::from(TABLE2_PRIME[k - 1]), "N({k})");
        assert_eq!(
            a.trace(k).unwrap(),
            traces[k - 1],
            "trace by squaring, k = {k}"
        );
    }
    let report = a.report(20).unwrap();
    assert_eq!(report.rows.len(), 20);
    assert_eq!(report.rows[19].k, 20);
    assert_eq!(report.rows[19].trace.to_string(), "2768033284");
    assert_eq!(report.rows[19].prime_orbits.to_string(), "138399030");
    let csv = report.table_csv();
    assert!(csv.starts_with("k,trace,prime_orbits\n1,3,3\n2,7,2\n"));
    assert!(csv.ends_with("20,2768033284,138399030\n"));
    let text = report.to_string();
    assert!(text.contains("2768033284"));
}

#[test]
fn characteristic_polynomial_and_recursion_of_the_paper() {
    let a = paper();
    let p = a.characteristic_polynomial().unwrap();
    let expected: Vec<BigInt> = [1, -3, 1, -3, 1, 0]
        .iter()
        .map(|&c| BigInt::from(c))
        .collect();
    assert_eq!(p.coefficients, expected);
    assert_eq!(p.to_string(), "x^5 - 3x^4 + x^3 - 3x^2 + x");
    assert_eq!(p.zero_root_multiplicity(), 1);
    let r = p.recursion();
    assert_eq!(
        r.to_string(),
        "tr(A^k) = 3 tr(A^{k-1}) - tr(A^{k-2}) + 3 tr(A^{k-3}) - tr(A^{k-4}), k > 4"
    );
    assert_eq!(r.valid_from, 5);
    // The recursion reproduces the exact traces far into the big-integer range...
    let traces: Vec<BigInt> = a.traces(300).unwrap().iter().map(big).collect();
    assert!(!a.traces(300).unwrap()[299].fits_u128());
    for k in r.valid_from..=300 {
        let prev = &traces[k - 1 - r.order()..k - 1];
        assert_eq!(r.next(prev).unwrap(), traces[k - 1], "recursion at k = {k}");
    }
    // ...and fails at k = 4, where tr(A^0) = 5 counts the zero eigenvalue.
    let with_zero = [
        BigInt::from(5),
        traces[0].clone(),
        traces[1].clone(),
        traces[2].clone(),
    ];
    assert_ne!(r.next(&with_zero).unwrap(), traces[3]);
    assert_eq!(r.next(&traces[..3]), None);
}

#[test]
fn small_polynomials_print_correctly() {
    assert_eq!(
        m("11,11").characteristic_polynomial().unwrap().to_string(),
        "x^2 - 2x"
    );
    let golden = m("11,10").characteristic_polynomial().unwrap();
    assert_eq!(golden.to_string(), "x^2 - x - 1");
    assert_eq!(
        golden.recursion().to_string(),
        "tr(A^k) = tr(A^{k-1}) + tr(A^{k-2}), k > 2"
    );
    let one = m("1").characteristic_polynomial().unwrap();
    assert_eq!(one.to_string(), "x - 1");
    assert_eq!(one.recursion().to_string(), "tr(A^k) = tr(A^{k-1}), k > 1");
    // Three-cycle: x^3 - 1.
    let cyc = m("010,001,100").characteristic_polynomial().unwrap();
    assert_eq!(cyc.to_string(), "x^3 - 1");
    assert_eq!(cyc.recursion().to_string(), "tr(A^k) = tr(A^{k-3}), k > 3");
}

#[test]
fn entropy_of_the_paper() {
    let a = paper();
    let h = a.entropy();
    assert!((h - 1.0870701).abs() < 1e-7, "h = {h}");
    let s13 = 13f64.sqrt();
    let closed = ((3.0 + s13 + (6.0 * (1.0 + s13)).sqrt()) / 4.0).ln();
    assert!((h - closed).abs() < 1e-12, "h = {h}, closed form {closed}");
    let (lo, hi) = a.spectral_radius_bounds();
    assert!(lo <= hi && hi - lo < 1e-13, "bounds {lo} {hi}");
    // Independent: bisection on the characteristic polynomial (rho is a simple root).
    let p = a.characteristic_polynomial().unwrap();
    let (mut x0, mut x1) = (2.5f64, 3.5f64);
    assert!(p.evaluate(x0) < 0.0 && p.evaluate(x1) > 0.0);
    for _ in 0..200 {
        let mid = 0.5 * (x0 + x1);
        if p.evaluate(mid) > 0.0 {
            x1 = mid
        } else {
            x0 = mid
        }
    }
    assert!((a.spectral_radius() - x0).abs() < 1e-12);
    // Paper's closed form for the traces: 2 cos(k(pi + theta)) + r1^k + r2^k.
    let theta = ((6.0 * (s13 - 1.0)).sqrt() / (3.0 - s13)).atan();
    let r1 = (3.0 + s13 + (6.0 * (1.0 + s13)).sqrt()) / 4.0;
    let r2 = (3.0 + s13 - (6.0 * (1.0 + s13)).sqrt()) / 4.0;
    for k in 1..=20 {
        let kf = k as f64;
        let t = 2.0 * (kf * (std::f64::consts::PI + theta)).cos() + r1.powi(k) + r2.powi(k);
        let exact = TABLE2_TRACE[k as usize - 1] as f64;
        assert!((t - exact).abs() < 1e-6 * exact, "k = {k}: {t} vs {exact}");
    }
}

#[test]
fn entropy_of_simple_shifts() {
    assert!((m("11,11").entropy() - 2f64.ln()).abs() < 1e-15);
    let golden = (1.0 + 5f64.sqrt()) / 2.0;
    assert!((m("11,10").spectral_radius() - golden).abs() < 1e-14);
    assert!(m("010,001,100").entropy().abs() < 1e-15);
    // Reducible: a golden-mean block feeding a full 3-shift (rho = 3), with a transient symbol.
    let r = m("11000,10100,00111,00111,00111");
    assert!(!r.is_irreducible());
    assert!((r.spectral_radius() - 3.0).abs() < 1e-14);
}

#[test]
fn traces_beyond_u128_are_exact() {
    // All-ones 16 x 16: tr(A^k) = 16^k = 2^(4k), which leaves u128 at k = 32.
    let ones = vec![vec![1u8; 16]; 16];
    let a = TransitionMatrix::new(ones).unwrap();
    let traces = a.traces(40).unwrap();
    for k in 1..=40 {
        let expected = BigUint::from(16u32).pow(k as u32);
        assert_eq!(traces[k - 1].to_biguint(), expected, "k = {k}");
        assert_eq!(traces[k - 1].fits_u128(), k <= 31, "k = {k}");
        assert_eq!(traces[k - 1].bits(), 4 * k as u64 + 1);
    }
    assert_eq!(traces[30].as_u128(), Some(1u128 << 124));
    assert_eq!(traces[39].as_u128(), None);
    assert_eq!(
        a.trace(40).unwrap().to_biguint(),
        BigUint::from(16u32).pow(40)
    );
    assert_eq!(
        traces[39].to_string(),
        BigUint::from(2u32).pow(160).to_string()
    );

    // Full 2-shift: N(k) is the number of binary Lyndon words, (1/k) sum_{d|k} mu(d) 2^(k/d)
    // (an independent formula, Moebius function instead of the recursive subtraction).
    let two = m("11,11");
    let counts = two.prime_orbit_counts(300).unwrap();
    assert!(!counts[299].fits_u128());
    for k in 1..=300usize {
        let mut s = BigInt::ZERO;
        for d in (1..=k).filter(|&d| k.is_multiple_of(d)) {
            match mobius(d) {
                1 => s += BigInt::from(2).pow((k / d) as u32),
                -1 => s -= BigInt::from(2).pow((k / d) as u32),
                _ => {}
            }
        }
        assert_eq!(&s % BigInt::from(k), BigInt::ZERO);
        let lyndon = s / BigInt::from(k);
        assert_eq!(big(&counts[k - 1]), lyndon, "k = {k}");
    }
}

fn mobius(mut d: usize) -> i32 {
    let mut result = 1;
    let mut p = 2;
    while p * p <= d {
        if d.is_multiple_of(p) {
            d /= p;
            if d.is_multiple_of(p) {
                return 0;
            }
            result = -result;
        }
        p += 1;
    }
    if d > 1 {
        result = -result;
    }
    result
}

#[test]
fn bad_input_is_reported() {
    use SymbolicError::*;
    assert_eq!(TransitionMatrix::new(vec![]), Err(Empty));
    assert_eq!(TransitionMatrix::parse("  \n"), Err(Empty));
    assert_eq!(
        TransitionMatrix::parse("011,11,111"),
        Err(NotSquare {
            row: 2,
            len: 2,
            expected: 3
        })
    );
    assert_eq!(
        TransitionMatrix::parse("11,11,"),
        Err(NotSquare {
            row: 1,
            len: 2,
            expected: 3
        })
    );
    assert_eq!(
        TransitionMatrix::new(vec![vec![1, 0], vec![2, 1]]),
        Err(NotBinary {
            row: 2,
            col: 1,
            value: 2
        })
    );
    assert_eq!(
        TransitionMatrix::parse("10,1x"),
        Err(BadCharacter {
            row: 2,
            col: 2,
            found: 'x'
        })
    );
    assert_eq!(TransitionMatrix::parse("10,00"), Err(ZeroRow { row: 2 }));
    assert_eq!(
        TransitionMatrix::new(vec![vec![1; 65]; 65]),
        Err(TooManySymbols {
            n: 65,
            max: MAX_SYMBOLS
        })
    );
    let a = paper();
    assert_eq!(a.traces(0), Err(ZeroPeriod));
    assert_eq!(a.trace(0), Err(ZeroPeriod));
    assert_eq!(a.max_period(), MAX_PERIOD);
    assert_eq!(
        a.traces(MAX_PERIOD + 1),
        Err(PeriodTooLarge {
            k: MAX_PERIOD + 1,
            max: MAX_PERIOD,
            n: 5
        })
    );
    let dense = TransitionMatrix::new(vec![vec![1; 64]; 64]).unwrap();
    let max = dense.max_period();
    assert!((64..MAX_PERIOD).contains(&max), "max period {max}");
    assert!(matches!(dense.traces(max + 1), Err(PeriodTooLarge { .. })));
    match a.admissible_itineraries(20) {
        Err(TooManyItineraries {
            k: 20,
            count,
            limit,
        }) => {
            assert_eq!(count, Exact::from(138399030u64));
            assert_eq!(limit, MAX_ITINERARIES);
        }
        other => panic!("expected TooManyItineraries, got {other:?}"),
    }
    assert_eq!(a.admissible_itineraries(0), Err(ZeroPeriod));
    // Messages say what and where.
    let msg = TransitionMatrix::parse("10,00").unwrap_err().to_string();
    assert!(msg.contains("row 2"), "{msg}");
    // A zero column is allowed (symbol 1 is never reached; it lies on no periodic orbit).
    let z = m("01,01");
    assert!(!z.is_irreducible());
    assert_eq!(
        z.prime_orbit_counts(3).unwrap(),
        vec![Exact::from(1u64), 0u64.into(), 0u64.into()]
    );
    // Inconsistent traces are caught, not silently divided.
    let bogus = [Exact::from(2u64), Exact::from(3u64)];
    assert!(matches!(
        prime_orbit_counts_from_traces(&bogus),
        Err(Internal(Inconsistency::NotDivisible { k: 2, .. }))
    ));
    let negative = [Exact::from(5u64), Exact::from(3u64)];
    let e = prime_orbit_counts_from_traces(&negative).unwrap_err();
    assert!(
        matches!(e, Internal(Inconsistency::TraceTooSmall { k: 2, .. })),
        "{e}"
    );
    assert_eq!(
        e.to_string(),
        "internal inconsistency in the symbolic dynamics: tr(A^2) = 3 is smaller than \
         sum_(i|k, i<k) i N(i) = 5"
    );
}

#[test]
fn irreducibility_and_period() {
    let a = paper();
    assert!(a.is_irreducible() && a.is_aperiodic() && a.is_primitive());
    assert_eq!(a.period(), 1);
    let cycle3 = m("010,001,100");
    assert!(cycle3.is_irreducible());
    assert_eq!(cycle3.period(), 3);
    assert!(!cycle3.is_aperiodic() && !cycle3.is_primitive());
    let swap = m("01,10");
    assert_eq!(swap.period(), 2);
    let bipartite = m("0011,0011,1100,1100");
    assert!(bipartite.is_irreducible());
    assert_eq!(bipartite.period(), 2);
    let triangular = m("11,01");
    assert!(!triangular.is_irreducible());
    assert_eq!(triangular.period(), 1);
    assert_eq!(triangular.components(), vec![0, 1]);
    // Reducible with cycles of lengths 2 and 3 only: gcd 1, but not primitive.
    let mixed = m("01000,10100,00010,00001,00100");
    assert!(!mixed.is_irreducible());
    assert_eq!(mixed.period(), 1);
    assert!(mixed.is_aperiodic() && !mixed.is_primitive());
    assert_eq!(mixed.components(), vec![0, 0, 1, 1, 1]);
    assert!((mixed.spectral_radius() - 1.0).abs() < 1e-14);
}

#[test]
fn itineraries_of_the_paper_match_n_k() {
    let a = paper();
    let counts = a.prime_orbit_counts(8).unwrap();
    for k in 1..=8 {
        let its = a.admissible_itineraries(k).unwrap();
        assert_eq!(Exact::from(its.len() as u64), counts[k - 1], "k = {k}");
        check_itineraries(&a, &its, k);
    }
    let labels = |k| -> Vec<String> {
        a.admissible_itineraries(k)
            .unwrap()
            .iter()
            .map(|i| i.to_string())
            .collect()
    };
    assert_eq!(labels(1), ["3", "4", "5"]);
    assert_eq!(labels(2), ["24", "45"]);
    assert_eq!(labels(3).len(), 8);
}

/// Each itinerary is admissible, its own least rotation, aperiodic, and they are distinct and
/// sorted; an independent brute force over all words confirms the count for small k.
fn check_itineraries(a: &TransitionMatrix, its: &[Itinerary], k: usize) {
    for it in its {
        assert_eq!(it.len(), k);
        assert!(a.admits_cycle(&it.symbols), "{it} not admissible");
        for r in 1..k {
            let mut rot = it.symbols.clone();
            rot.rotate_left(r);
            assert!(
                it.symbols < rot,
                "{it} not the strict least rotation (r = {r})"
            );
        }
    }
    assert!(its.windows(2).all(|w| w[0] < w[1]));
    let n = a.size();
    if n.pow(k as u32) <= 1 << 16 {
        let mut brute = 0;
        let mut word = vec![0u8; k];
        for code in 0..n.pow(k as u32) {
            let mut c = code;
            for s in word.iter_mut() {
                *s = (c % n) as u8;
                c /= n;
            }
            let lyndon = (1..k).all(|r| {
                let mut rot = word.clone();
                rot.rotate_left(r);
                word < rot
            });
            if lyndon && a.admits_cycle(&word) {
                brute += 1;
            }
        }
        assert_eq!(brute, its.len(), "brute force, k = {k}");
    }
}

#[test]
fn exact_conversions() {
    let e: Exact = "340282366920938463463374607431768211456".parse().unwrap(); // 2^128
    assert!(!e.fits_u128());
    assert_eq!(e.bits(), 129);
    let f: Exact = "340282366920938463463374607431768211455".parse().unwrap(); // 2^128 - 1
    assert_eq!(f.as_u128(), Some(u128::MAX));
    assert!(f < e && Exact::from(3u64) < f);
    assert_eq!(Exact::try_from(String::from(e.clone())).unwrap(), e);
    assert!(Exact::try_from("12a".to_string()).is_err());
    assert_eq!(Exact::from(BigUint::from(7u8)).as_u128(), Some(7));
}

fn matrix_strategy() -> impl Strategy<Value = TransitionMatrix> {
    (1usize..=6)
        .prop_flat_map(|n| prop::collection::vec(prop::collection::vec(0u8..=1, n), n))
        .prop_map(|mut rows| {
            let n = rows.len();
            for (i, row) in rows.iter_mut().enumerate() {
                if row.iter().all(|&v| v == 0) {
                    row[(i + 1) % n] = 1;
                }
            }
            TransitionMatrix::new(rows).expect("no zero row")
        })
}

/// Boolean matrix product on bit-set rows.
fn bool_mul(x: &[u64], y: &[u64]) -> Vec<u64> {
    x.iter()
        .map(|&row| {
            (0..y.len())
                .filter(|&l| (row >> l) & 1 == 1)
                .fold(0u64, |acc, l| acc | y[l])
        })
        .collect()
}

/// Exact `b^n p(a / b)` for the characteristic polynomial `p` of degree `n`.
fn scaled_value(p: &CharPoly, a: &BigInt, b: &BigInt) -> BigInt {
    let n = p.degree();
    let mut s = BigInt::ZERO;
    for (i, c) in p.coefficients.iter().enumerate() {
        s += c * a.pow((n - i) as u32) * b.pow(i as u32);
    }
    s
}

proptest! {
    #[test]
    fn divisor_sums_of_prime_counts_give_the_traces(a in matrix_strategy()) {
        let k_max = 40;
        let traces = a.traces(k_max).unwrap();
        let counts = a.prime_orbit_counts(k_max).unwrap();
        for k in 1..=k_max {
            let mut s = BigUint::ZERO;
            for d in (1..=k).filter(|&d| k.is_multiple_of(d)) {
                s += counts[d - 1].to_biguint() * BigUint::from(d);
            }
            prop_assert_eq!(s, traces[k - 1].to_biguint());
        }
        // Squaring agrees with the stepwise (u128 then big-integer) traces.
        for k in [1, 7, 25, 40] {
            prop_assert_eq!(a.trace(k).unwrap(), traces[k - 1].clone());
        }
    }

    #[test]
    fn cayley_hamilton_and_recursion(a in matrix_strategy()) {
        let n = a.size();
        let p = a.characteristic_polynomial().unwrap();
        // sum_i c_i A^(n-i) = 0, exactly.
        let rows = a.rows();
        let am: Vec<BigInt> = rows.iter().flatten().map(|&v| BigInt::from(v)).collect();
        let mut power: Vec<BigInt> = (0..n * n)
            .map(|t| BigInt::from(u8::from(t / n == t % n)))
            .collect();
        let mut sum = vec![BigInt::ZERO; n * n];
        for i in (0..=n).rev() {
            for t in 0..n * n {
                sum[t] += &p.coefficients[i] * &power[t];
            }
            let mut next = vec![BigInt::ZERO; n * n];
            for r in 0..n {
                for l in 0..n {
                    for c in 0..n {
                        next[r * n + c] += &power[r * n + l] * &am[l * n + c];
                    }
                }
            }
            power = next;
        }
        prop_assert!(sum.iter().all(|v| *v == BigInt::ZERO));
        let rec = p.recursion();
        let traces: Vec<BigInt> = a.traces(30).unwrap().iter().map(big).collect();
        for k in rec.valid_from.max(rec.order() + 1)..=30 {
            prop_assert_eq!(rec.next(&traces[k - 1 - rec.order()..k - 1]).unwrap(), traces[k - 1].clone());
        }
    }

    #[test]
    fn primitivity_matches_wielandt(a in matrix_strategy()) {
        // A is primitive iff A^((n-1)^2 + 1) > 0 (Wielandt 1950).
        let n = a.size();
        let rows: Vec<u64> = a.rows().iter()
            .map(|r| r.iter().enumerate().fold(0u64, |m, (j, &v)| m | (u64::from(v) << j)))
            .collect();
        let mut pw = rows.clone();
        for _ in 1..((n - 1) * (n - 1) + 1) {
            pw = bool_mul(&pw, &rows);
        }
        let full = (1u64 << n) - 1;
        prop_assert_eq!(a.is_primitive(), pw.iter().all(|&r| r == full));
    }

    #[test]
    fn spectral_radius_is_the_largest_real_root(a in matrix_strategy()) {
        let p = a.characteristic_polynomial().unwrap();
        let rho = a.spectral_radius();
        prop_assert!(rho >= 1.0 - 1e-12); // no zero row: there is a cycle
        // p > 0 strictly above rho (exact evaluation at a rational point).
        let scale = 1u64 << 40;
        let above = ((rho * (1.0 + 1e-9) + 1e-9) * scale as f64).ceil() as u64;
        let v = scaled_value(&p, &BigInt::from(above), &BigInt::from(scale));
        prop_assert!(v > BigInt::ZERO, "p not positive above rho = {}", rho);
        // p(rho) ~ 0 relative to the size of its terms.
        let size: f64 = p.coefficients.iter().enumerate()
            .map(|(i, c)| bigint_to_f64(c).abs() * rho.powi((p.degree() - i) as i32))
            .sum();
        prop_assert!(p.evaluate(rho).abs() <= 1e-9 * size, "p(rho) = {}", p.evaluate(rho));
    }

    #[test]
    fn itinerary_counts_equal_prime_orbit_counts(a in matrix_strategy(), k in 1usize..=6) {
        let its = a.admissible_itineraries(k).unwrap();
        let counts = a.prime_orbit_counts(k).unwrap();
        prop_assert_eq!(Exact::from(its.len() as u64), counts[k - 1].clone());
        check_itineraries(&a, &its, k);
    }
}
