//! Tests of the bogie model through its public API: analytic Jacobian against central
//! differences for each parameter set, the symmetry of the suspension's linearisation against
//! the spring energy of the reference, the symmetry `y -> -y`, the switching surfaces, the
//! parameter sets and their TOML files, and parameter validation.

use hunting_models::{
    BOGIE_PARAMETER_COUNT, BOGIE_PARAMETER_NAMES, BOGIE_STATE_NAMES, Bogie, BogieParams, BogieSet,
    CreepForce, CreepLaw, CreepParams, DeadBandSpring, ParamError, Parametric, RECONSTRUCTION_NOTE,
    Symmetry,
};
use hunting_ode::System;
use proptest::prelude::*;

type State = [f64; 14];

fn rhs<S: System<14>>(s: &S, y: &State) -> State {
    let mut dy = [0.0; 14];
    s.rhs(0.0, y, &mut dy);
    dy
}

fn jac<S: System<14>>(s: &S, y: &State) -> [[f64; 14]; 14] {
    let mut j = [[0.0; 14]; 14];
    s.jacobian(0.0, y, &mut j);
    j
}

fn bogie(set: BogieSet, v: f64) -> Bogie {
    Bogie::new(BogieParams { v, ..set.params() }).unwrap()
}

/// Typical magnitudes of the state components (m, rad, m/s, rad/s) for scaled comparisons.
const SCALE: State = [
    0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1,
];

/// States of amplitudes from 3e-6 to 3e-2 m (and rad; rates 2e-4 to 2 units): the creepages
/// cover both sides of the saturation circle, the displacements both sides of the flange.
fn arb_state() -> impl Strategy<Value = State> {
    (proptest::collection::vec(-1.0f64..1.0, 14), 0.0f64..4.0).prop_map(|(u, decades)| {
        let amplitude = 10f64.powf(-decades);
        std::array::from_fn(|i| {
            let range = if i < 7 {
                [0.03, 0.05, 0.03, 0.05, 0.03, 0.05, 0.05][i]
            } else {
                2.0
            };
            u[i] * range * amplitude
        })
    })
}

fn arb_set() -> impl Strategy<Value = BogieSet> {
    prop::sample::select(BogieSet::ALL.to_vec())
}

/// Whether `y` is away from every kink: the flange surfaces |q1|, |q3| = delta (by more than
/// the difference step), the creep law's saturation circle and zero creepage (where it is only
/// C^1).
fn away_from_kinks(b: &Bogie, y: &State, h: &State) -> bool {
    let p = b.params();
    let xi_sat = 3.0 * p.mu_n / p.g_pi_ae_be;
    let creep_ok = b.creepages(y).iter().all(|&(cp, cs)| {
        let r = cp.hypot(cs);
        r > 1e-3 * xi_sat && (r - xi_sat).abs() > 1e-3 * xi_sat
    });
    let flange_ok = [0, 2]
        .iter()
        .all(|&k| (y[k].abs() - p.delta).abs() > 10.0 * h[k]);
    creep_ok && flange_ok
}

/// Central differences of `f` against the analytic `j` at `y`: relative error 1e-6 of the
/// entry, plus 1e-9 of the row's scaled size, the rounding of the difference quotient, and the
/// quotient's own truncation error, estimated by Richardson from the steps `h` and `h / 2`
/// (near zero creepage the field is only C^1 and its third derivative grows like 1 / |xi|, so
/// a fixed tolerance would fail for a correct Jacobian there; a wrong entry still differs by
/// far more than the two quotients differ from each other).
fn check_against_differences(
    f: impl Fn(&State) -> State,
    j: &[[f64; 14]; 14],
    y: &State,
    h: &State,
) -> Result<(), String> {
    let quotients = |col: usize, step: f64| {
        let (mut yp, mut ym) = (*y, *y);
        yp[col] += step;
        ym[col] -= step;
        let (fp, fm) = (f(&yp), f(&ym));
        let fd: State = std::array::from_fn(|row| (fp[row] - fm[row]) / (2.0 * step));
        let rounding: State =
            std::array::from_fn(|row| 4.0 * f64::EPSILON * fp[row].abs().max(fm[row].abs()) / step);
        (fd, rounding)
    };
    for col in 0..14 {
        let (fd, rounding) = quotients(col, h[col]);
        let (fd_half, rounding_half) = quotients(col, 0.5 * h[col]);
        for row in 0..14 {
            let extrapolated = (4.0 * fd_half[row] - fd[row]) / 3.0;
            let truncation = (fd_half[row] - fd[row]).abs();
            let row_scale = (0..14)
                .map(|k| (j[row][k] * SCALE[k]).abs())
                .fold(0.0, f64::max);
            let tol = 1e-6 * j[row][col].abs()
                + 1e-9 * row_scale / SCALE[col]
                + rounding[row]
                + 2.0 * rounding_half[row]
                + truncation;
            if (extrapolated - j[row][col]).abs() > tol {
                return Err(format!(
                    "J[{row}][{col}] = {} but central differences {} (h) and {} (h/2) at y = {y:?}",
                    j[row][col], fd[row], fd_half[row]
                ));
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Analytic Jacobian against central differences at random states of every set and speed,
    /// away from the kinks.
    #[test]
    fn jacobian_matches_central_differences(
        y in arb_state(), set in arb_set(), v in 5.0f64..60.0
    ) {
        let b = bogie(set, v);
        let h: State = std::array::from_fn(|k| 1e-6 * SCALE[k]);
        prop_assume!(away_from_kinks(&b, &y, &h));
        let r = check_against_differences(|z| rhs(&b, z), &jac(&b, &y), &y, &h);
        prop_assert!(r.is_ok(), "set {}, V = {}: {}", set, v, r.unwrap_err());
    }

    /// On every piece (flange law continued beyond its kinks), the Jacobian of the piece against
    /// central differences of the piece's field: no flange kink to avoid.
    #[test]
    fn piece_jacobian_matches_central_differences(
        y in arb_state(), set in arb_set(), mode in 0u64..16
    ) {
        let b = bogie(set, 30.0);
        let h: State = std::array::from_fn(|k| 1e-6 * SCALE[k]);
        // Only the creep law's kinks matter: each piece is smooth across the flange surfaces.
        prop_assume!(away_from_kinks(&b, &y, &[0.0; 14]));
        let mut j = [[0.0; 14]; 14];
        b.jacobian_in_mode(0.0, &y, mode, &mut j);
        let f = |z: &State| {
            let mut dz = [0.0; 14];
            b.rhs_in_mode(0.0, z, mode, &mut dz);
            dz
        };
        let r = check_against_differences(f, &j, &y, &h);
        prop_assert!(r.is_ok(), "set {}, mode {:04b}: {}", set, mode, r.unwrap_err());
    }

    /// f(S y) = S f(y) exactly (the laws are odd and IEEE rounding is symmetric), so also
    /// J(S y) = J(y); the states reach into flange contact.
    #[test]
    fn vector_field_is_equivariant(y in arb_state(), set in arb_set(), v in 5.0f64..60.0) {
        let b = bogie(set, v);
        let sy = b.symmetry(&y);
        prop_assert_eq!(sy, y.map(|c| -c));
        prop_assert_eq!(b.symmetry(&sy), y);
        let f = rhs(&b, &y);
        prop_assert_eq!(rhs(&b, &sy), b.symmetry(&f));
        prop_assert_eq!(jac(&b, &sy), jac(&b, &y));
        for c in f.iter().chain(jac(&b, &y).iter().flatten()) {
            prop_assert!(c.is_finite());
        }
    }

    /// Each surface is the level of q1 or q3 it claims to be, bit for bit; the field of the
    /// piece the state lies in is the field itself; the field is continuous across each surface.
    #[test]
    fn surfaces_and_pieces(y in arb_state(), set in arb_set(), side in 0usize..4) {
        let b = bogie(set, 30.0);
        prop_assert_eq!(b.surface_count(), 4);
        prop_assert!(b.continues_pieces() && b.surfaces_affine() && b.autonomous());
        let delta = b.params().delta;
        let expected = [(0, delta), (0, -delta), (2, delta), (2, -delta)];
        for (i, &want) in expected.iter().enumerate() {
            let (k, level) = b.surface_axis(i).unwrap();
            prop_assert_eq!((k, level), want);
            prop_assert_eq!((y[k] - level).to_bits(), b.surface(i, 0.0, &y).to_bits());
        }
        let mode = hunting_ode::system::mode_at(&b, 0.0, &y);
        let mut dm = [0.0; 14];
        b.rhs_in_mode(0.0, &y, mode, &mut dm);
        prop_assert_eq!(dm, rhs(&b, &y));
        let (k, level) = expected[side];
        let (mut yl, mut yr) = (y, y);
        yl[k] = level - 1e-12;
        yr[k] = level + 1e-12;
        let (fl, fr) = (rhs(&b, &yl), rhs(&b, &yr));
        // Lipschitz constant about (k0 + 2 k_py + creep stiffness) / m_w.
        let p = b.params();
        let lip = (p.k0 + 2.0 * p.k_py + 1e8) / p.m_w;
        for i in 0..14 {
            prop_assert!((fl[i] - fr[i]).abs() <= lip * 2e-12, "{} {}", fl[i], fr[i]);
        }
    }
}

/// A creep law without forces: switches the creep off to expose the suspension.
#[derive(Debug, Clone, Copy)]
struct NoCreep;

impl CreepLaw for NoCreep {
    fn from_creep_params(_: &CreepParams) -> Self {
        NoCreep
    }

    fn force_with_derivatives(&self, _p: f64, _q: f64) -> CreepForce {
        CreepForce {
            fx: 0.0,
            fy: 0.0,
            dfx_dp: 0.0,
            dfx_dq: 0.0,
            dfy_dp: 0.0,
            dfy_dq: 0.0,
        }
    }
}

/// The reference's spring energy U(q) and dissipation function R(q'), written out here
/// independently of the model.
fn energy(p: &BogieParams, q: &[f64; 7]) -> f64 {
    let e1 = q[0] - q[4] - p.b * q[5] - p.s1 * p.h1 * q[6];
    let e3 = q[2] - q[4] + p.b * q[5] - p.s1 * p.h1 * q[6];
    let es = q[4] + p.s2 * p.h2 * q[6];
    p.k_py * (e1 * e1 + e3 * e3)
        + p.k_px * p.d1 * p.d1 * ((q[1] - q[5]).powi(2) + (q[3] - q[5]).powi(2))
        + p.k_sy * es * es
        + p.k_sx * p.d2 * p.d2 * q[5] * q[5]
        + p.k_sz * p.d2 * p.d2 * q[6] * q[6]
}

fn dissipation(p: &BogieParams, dq: &[f64; 7]) -> f64 {
    let des = dq[4] + p.s2 * p.h2 * dq[6];
    p.d_sy * des * des + p.d_sz * p.d2 * p.d2 * dq[6] * dq[6]
}

/// The Hessian of a quadratic form by polarisation: H_ij = Q(e_i + e_j) - Q(e_i) - Q(e_j).
fn hessian(form: impl Fn(&[f64; 7]) -> f64) -> [[f64; 7]; 7] {
    let e = |i: usize, j: usize| -> [f64; 7] {
        std::array::from_fn(|k| f64::from(u8::from(k == i)) + f64::from(u8::from(k == j)))
    };
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            if i == j {
                form(&e(i, i)) / 2.0
            } else {
                form(&e(i, j)) - form(&e(i, i)) / 4.0 - form(&e(j, j)) / 4.0
            }
        })
    })
}

fn arb_params() -> impl Strategy<Value = BogieParams> {
    (
        proptest::collection::vec(0.2f64..5.0, 16),
        prop::bool::ANY,
        prop::bool::ANY,
    )
        .prop_map(|(f, s1, s2)| {
            let l = BogieSet::L.params();
            BogieParams {
                m_w: l.m_w * f[0],
                i_wz: l.i_wz * f[1],
                m_f: l.m_f * f[2],
                i_fz: l.i_fz * f[3],
                i_fx: l.i_fx * f[4],
                k_px: l.k_px * f[5],
                k_py: l.k_py * f[6],
                k_sx: 1e5 * f[7],
                k_sy: l.k_sy * f[8],
                k_sz: l.k_sz * f[9],
                d_sy: l.d_sy * f[10],
                d_sz: l.d_sz * f[11],
                b: l.b * f[12],
                d2: l.d2 * f[13],
                h1: l.h1 * f[14],
                h2: l.h2 * f[15],
                s1: if s1 { 1.0 } else { -1.0 },
                s2: if s2 { 1.0 } else { -1.0 },
                ..l
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// With the creep switched off and both wheelsets in the dead band, M times the stiffness
    /// and damping blocks of the Jacobian are minus the Hessians of the reference's spring
    /// energy and dissipation function, hence symmetric: a wrong sign or factor anywhere in the
    /// suspension fails, for random parameters (k_sx > 0, both signs of s1, s2).
    #[test]
    fn suspension_linearisation_is_symmetric(p in arb_params(), y in arb_state()) {
        let b = Bogie::<NoCreep, DeadBandSpring>::with_laws(p).unwrap();
        let mut y = y;
        y[0] = y[0].clamp(-0.9 * p.delta, 0.9 * p.delta);
        y[2] = y[2].clamp(-0.9 * p.delta, 0.9 * p.delta);
        let j = jac(&b, &y);
        let mass = [p.m_w, p.i_wz, p.m_w, p.i_wz, p.m_f, p.i_fz, p.i_fx];
        let k = hessian(|q| energy(&p, q));
        let d = hessian(|dq| dissipation(&p, dq));
        for (block, h, name) in [(0, &k, "stiffness"), (7, &d, "damping")] {
            let norm = h.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            for r in 0..7 {
                for c in 0..7 {
                    let mj = mass[r] * j[r + 7][c + block];
                    let mt = mass[c] * j[c + 7][r + block];
                    prop_assert!((mj - mt).abs() <= 1e-12 * norm, "{} ({}, {}): {} vs {}", name, r, c, mj, mt);
                    prop_assert!((mj + h[r][c]).abs() <= 1e-12 * norm, "{} ({}, {}): M J = {} but -H = {}", name, r, c, mj, -h[r][c]);
                }
            }
        }
        // The kinematic rows: q' = dq.
        for r in 0..7 {
            for c in 0..14 {
                prop_assert_eq!(j[r][c], f64::from(u8::from(c == r + 7)));
            }
        }
    }
}

#[test]
fn trivial_solution_is_an_equilibrium() {
    for set in BogieSet::ALL {
        let b = Bogie::from_set(set);
        assert_eq!(rhs(&b, &[0.0; 14]), [0.0; 14]);
        assert_eq!(b.linearised_jacobian(), jac(&b, &[0.0; 14]));
        assert!(
            b.linearised_jacobian()
                .iter()
                .flatten()
                .all(|v| v.is_finite())
        );
    }
}

#[test]
fn sets_are_the_reference_table() {
    let l = BogieSet::L.params();
    assert_eq!(l, BogieParams::default());
    assert_eq!(
        (l.k_px, l.k_py, l.d_sy, l.d_sz, l.k_sx),
        (3.646e6, 1.823e6, 2.92e4, 2.0e4, 0.0)
    );
    assert_eq!(
        (l.g_pi_ae_be, l.mu_n, l.delta, l.k0),
        (6.563e6, 1.0e4, 9.1e-3, 1.46e7)
    );
    assert_eq!((l.s1, l.s2, l.v), (1.0, -1.0, 70.0 * 0.44704));
    let m = BogieSet::M.params();
    assert_eq!(
        (m.k_px, m.k_py, m.d_sy, m.d_sz),
        (1.823e6, 3.646e6, 2.0e4, 2.92e4)
    );
    let s = BogieSet::S.params();
    assert_eq!(s, BogieParams { k_py: 3.646e5, ..m });
    for set in BogieSet::ALL {
        set.params().validate().unwrap();
        assert_eq!(set.name().parse::<BogieSet>().unwrap(), set);
        assert_eq!(set.params().closest_set(), (set, vec![]));
    }
    assert_eq!("s".parse::<BogieSet>().unwrap(), BogieSet::S);
    let e = "K".parse::<BogieSet>().unwrap_err();
    assert!(e.to_string().contains("L, M and S"), "{e}");
}

#[test]
fn outputs_say_reconstruction_and_set() {
    let b = Bogie::from_set(BogieSet::S);
    let line = b.provenance();
    assert!(
        line.contains("parameter set S") && line.contains("a fit, not a source"),
        "{line}"
    );
    assert!(line.contains(RECONSTRUCTION_NOTE) && line.contains("reconstruction"));
    let mut changed = BogieSet::M.params();
    changed.b = 1.2;
    changed.v = 10.0;
    let line = changed.provenance();
    assert!(
        line.contains("parameter set M") && line.contains("with b changed"),
        "{line}"
    );
    assert!(BogieSet::L.to_toml().contains("reconstruction"));
}

fn sets_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("sets")
}

/// Each set survives its commented TOML file bit for bit.
#[test]
fn toml_round_trip_of_each_set() {
    for set in BogieSet::ALL {
        let text = set.to_toml();
        let back = BogieParams::from_toml_str(&text).unwrap();
        let (a, b) = (set.params().values(), back.values());
        for i in 0..BOGIE_PARAMETER_COUNT {
            assert_eq!(
                a[i].to_bits(),
                b[i].to_bits(),
                "{set}: {}",
                BOGIE_PARAMETER_NAMES[i]
            );
        }
        for name in BOGIE_PARAMETER_NAMES {
            assert!(
                text.lines().any(|l| l.starts_with(name) && l.contains('#')),
                "{name}"
            );
        }
    }
}

/// The shipped files `crates/models/sets/bogie_{L,M,S}.toml` load to the built-in sets and are
/// what [`BogieSet::to_toml`] writes (regenerate with `HUNTING_BLESS=1 cargo test -p
/// hunting-models --test bogie shipped_set_files`).
#[test]
fn shipped_set_files_are_the_builtin_sets() {
    for set in BogieSet::ALL {
        let path = sets_dir().join(format!("bogie_{}.toml", set.name()));
        if std::env::var_os("HUNTING_BLESS").is_some() {
            std::fs::write(&path, set.to_toml()).unwrap();
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let loaded = BogieParams::from_toml_str(&text).unwrap();
        assert_eq!(
            loaded.values().map(f64::to_bits),
            set.params().values().map(f64::to_bits),
            "{}",
            path.display()
        );
        assert_eq!(text, set.to_toml(), "{} is stale", path.display());
    }
}

#[test]
fn validation_errors_name_the_parameter() {
    let mut p = BogieParams::default();
    for (name, bad) in [
        ("m_w", 0.0),
        ("I_fx", -1.0),
        ("k_py", -1.0),
        ("D_sz", f64::NAN),
        ("V", 0.0),
        ("s1", 0.5),
        ("s2", 0.0),
        ("GpiAeBe", f64::INFINITY),
        ("delta", 0.0),
        ("G", -3.0),
    ] {
        let e = p.set(name, bad).unwrap_err();
        assert!(matches!(e, ParamError::Invalid { .. }), "{name}: {e}");
        assert!(e.to_string().contains(&format!("`{name}`")), "{e}");
    }
    assert_eq!(p, BogieParams::default(), "rejected sets change nothing");
    assert!(
        p.set("s1", 0.5)
            .unwrap_err()
            .to_string()
            .contains("+1 or -1")
    );
    let e = p.set("mass", 1.0).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("unknown parameter `mass`") && msg.contains("m_w, I_wz"),
        "{msg}"
    );
    assert!(
        msg.contains("GpiAeBe") && msg.contains("derived G"),
        "{msg}"
    );
    let bad = BogieParams {
        k_sz: -1.0,
        ..BogieParams::default()
    };
    assert!(matches!(
        bad.validate(),
        Err(ParamError::Invalid { name: "k_sz", .. })
    ));
    assert!(Bogie::new(bad).is_err());
    let e = BogieParams::from_toml_str("V = 30\nh2 = -0.1\n").unwrap_err();
    assert!(matches!(e, ParamError::InFile { line: 2, .. }), "{e}");
    let e = BogieParams::from_toml_str("k_py = \"stiff\"\n").unwrap_err();
    assert!(matches!(e, ParamError::NotANumber { .. }), "{e}");
    let mut q = BogieParams::default();
    q.apply_override("k_py = 3.646e5").unwrap();
    assert_eq!(q.k_py, 3.646e5);
    assert!(q.apply_override("k_py=soft").is_err());
    // A rejected set on the model changes nothing.
    let mut b = Bogie::from_set(BogieSet::M);
    assert!(b.set("b", -1.0).is_err());
    assert_eq!(*b.params(), BogieSet::M.params());
}

/// `GpiAeBe` is the stored parameter; `G`, `a_e`, `b_e` are accepted as the reference says.
#[test]
fn shear_modulus_and_semi_axes() {
    let mut p = BogieParams::default();
    let area = std::f64::consts::PI * p.a_e * p.b_e;
    let g = p.get("G").unwrap();
    assert!((g - 6.563e6 / area).abs() <= 1e-15 * g);
    // With the 1992 semi-axes the printed product means steel's G (Hassard's remark).
    assert!((7.9e10..8.2e10).contains(&g), "{g}");
    p.set("G", 8.08e8).unwrap();
    assert_eq!(p.g_pi_ae_be, 8.08e8 * std::f64::consts::PI * p.a_e * p.b_e);
    // G, a_e and b_e in either order give G pi a_e b_e.
    let x = BogieParams::from_toml_str("G = 8.0e10\na_e = 0.006\nb_e = 0.004\n").unwrap();
    let y = BogieParams::from_toml_str("b_e = 0.004\na_e = 0.006\nG = 8.0e10\n").unwrap();
    let c = 8.0e10 * std::f64::consts::PI * 0.006 * 0.004;
    for z in [x, y] {
        assert!(
            (z.g_pi_ae_be - c).abs() <= 4.0 * f64::EPSILON * c,
            "{}",
            z.g_pi_ae_be
        );
        assert_eq!((z.a_e, z.b_e), (0.006, 0.004));
    }
    // Setting a semi-axis to its own value changes nothing, bit for bit.
    let mut d = BogieParams::default();
    d.set("a_e", d.a_e).unwrap();
    assert_eq!(d, BogieParams::default());
}

#[test]
fn names_and_slots_agree() {
    let mut p = BogieParams::default();
    assert_eq!(p.parameter_names(), &BOGIE_PARAMETER_NAMES);
    for (i, name) in BOGIE_PARAMETER_NAMES.iter().enumerate() {
        let v = if name.starts_with('s') && name.len() == 2 {
            -1.0
        } else {
            1.0 + i as f64
        };
        p.set(name, v).unwrap();
        assert_eq!(p.value(i), v, "{name}");
        assert_eq!(p.get(name).unwrap(), v, "{name}");
    }
    // Serde uses the external names.
    let text = toml::to_string(&BogieParams::default()).unwrap();
    let keys: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_once(" = ").map(|(k, _)| k))
        .collect();
    assert_eq!(keys, BOGIE_PARAMETER_NAMES);
    assert_eq!(BOGIE_STATE_NAMES[0], "q1");
    assert_eq!(BOGIE_STATE_NAMES[13], "dq7");
}

/// A parameter change through the model rebuilds its laws and coefficients: the same as a
/// model built from the changed parameters.
#[test]
fn set_rebuilds_the_model() {
    let y: State =
        std::array::from_fn(|i| 1e-3 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 });
    for (name, v) in [
        ("V", 20.0),
        ("GpiAeBe", 1e6),
        ("k0", 1e6),
        ("delta", 1e-3),
        ("b", 1.3),
        ("G", 8e10),
    ] {
        let mut b = Bogie::from_set(BogieSet::L);
        b.set(name, v).unwrap();
        let mut p = BogieSet::L.params();
        p.set(name, v).unwrap();
        let fresh = Bogie::new(p).unwrap();
        assert_eq!(rhs(&b, &y), rhs(&fresh, &y), "{name}");
        assert_eq!(jac(&b, &y), jac(&fresh, &y), "{name}");
        let got = b.get(name).unwrap();
        assert!((got - v).abs() <= 4.0 * f64::EPSILON * v, "{name}: {got}");
    }
}

/// The laws are replaceable parts, as for the wheelset: the linear Kalker law, the
/// linearisation of Vermeulen-Johnson at zero creepage, gives the same Jacobian at `y = 0` bit
/// for bit, and a different field at finite creepage.
#[test]
fn linear_kalker_bogie_has_the_same_linearisation() {
    let p = BogieSet::S.params();
    let vj = Bogie::new(p).unwrap();
    let lin = Bogie::<hunting_models::LinearKalker, DeadBandSpring>::with_laws(p).unwrap();
    assert_eq!(lin.linearised_jacobian(), vj.linearised_jacobian());
    let mut y = [0.0; 14];
    y[7] = 0.5;
    assert_ne!(rhs(&lin, &y), rhs(&vj, &y));
    assert_eq!(lin.creep_law().c, p.g_pi_ae_be);
}
