//! The surface correction (`docs/surface-correction.md`) on a patch test: one step of
//! the affine velocity field of uniaxial stress along a free face. The continuum
//! stress is tangential to the face, so the face automata should carry it with no net
//! force, as the interior does.
//!
//! Without the correction they carry `F sigma`, where `F` is their frame: 5/6 of the
//! stress along a close-packed hexagonal row, 3/4 on an FCC (001) face. Their pivot is
//! then off too, and so the stresses of the layers below. With the correction the
//! hexagonal rows are exact, up to the geometric term of a finite step and the pivot
//! disturbance that decays inwards from the strip's ends. The FCC faces keep the
//! disturbance of the edges, whose automata the correction leaves at 3/4 along the
//! edge.

use crate::support::*;
use mca_core::material::StressMode;
use mca_core::math::{Real, VectorSpace};
use mca_core::solver::MeanStressScheme;
use mca_lattice::correct_surface;
use proptest::test_runner::TestCaseError;

/// Strain of the step.
const STRAIN: Real = 1e-7;

/// Largest relative deviation of the face automata's average stress from the continuum
/// stress of uniaxial stress along `axis`, and the largest net force over `|sigma| S`.
/// Face automata: on one lateral face (within 0.3 d of the specimen's extent along
/// another axis, and on no second one), in the middle third along `axis`.
fn face_deviation<D: Setup>(
    kind: usize,
    sides: [Real; 3],
    axis: usize,
    corrected: bool,
    mode: StressMode,
) -> Result<(Real, Real, usize), TestCaseError> {
    let case = Case {
        kind,
        spacing: 1e-3,
        thickness: 1.0,
        sides,
        corner: [0.0; 3],
        angles: [0.0; 3],
        young: 70e9,
        poisson: 0.3,
        density: 2700.0,
        seed: 1,
    };
    let mut scene = Scene::<D>::new(&case, mode);
    if corrected {
        correct_surface(&mut scene.packing);
    }
    let mut cfg = scene.config();
    cfg.mean_stress = MeanStressScheme::Converged {
        tol: 1e-13,
        max_sweeps: 5000,
    };
    let mut s = scene.elastic(cfg);
    make_kinematic(&mut s);
    // Uniaxial stress along `axis`: the lateral strain is -nu (3D, plane stress) or
    // -nu / (1 - nu) (plane strain) times the axial one.
    let nu = case.poisson;
    let lateral = if mode == StressMode::PlaneStrain {
        -nu / (1.0 - nu)
    } else {
        -nu
    };
    let rate = STRAIN / scene.dt;
    let mut l = [[0.0; 3]; 3];
    for (k, row) in l.iter_mut().enumerate().take(D::N) {
        row[k] = rate * if k == axis { 1.0 } else { lateral };
    }
    affine_step(&mut s, &l)?;
    let mut e = [[0.0; 3]; 3];
    for k in 0..3 {
        e[k][k] = l[k][k] * scene.dt;
    }
    let expect = continuum(&scene, &e);
    let x = &scene.packing.positions;
    let (lo, hi): (Vec<Real>, Vec<Real>) = (0..D::N)
        .map(|k| {
            x.iter().fold((Real::MAX, Real::MIN), |(a, b), p| {
                (a.min(p.get(k)), b.max(p.get(k)))
            })
        })
        .unzip();
    let d = case.spacing;
    let flag: Vec<bool> = x
        .iter()
        .map(|p| {
            let along = (p.get(axis) - lo[axis]) / (hi[axis] - lo[axis]);
            let faces = (0..D::N)
                .filter(|&k| k != axis)
                .filter(|&k| p.get(k) < lo[k] + 0.3 * d || p.get(k) > hi[k] - 0.3 * d)
                .count();
            faces == 1 && (1.0 / 3.0..=2.0 / 3.0).contains(&along)
        })
        .collect();
    let count = flag.iter().filter(|&&f| f).count();
    let (es, ef) = deviation(&s, &expect, &flag);
    Ok((es, ef, count))
}

/// The geometric term of one step of strain `STRAIN`, relative (as in the patch test).
const GEOMETRIC: Real = 5.0 * STRAIN;

#[test]
fn corrected_hexagonal_rows_carry_the_continuum_stress() -> TestResult {
    // Rows along x: the y faces are close-packed rows, loaded along them. A long strip,
    // so that the pivot disturbance of its ends (contracting by about 0.43 a layer)
    // has died out in its middle third.
    for mode in [StressMode::PlaneStress, StressMode::PlaneStrain] {
        let sides = [60.0, 8.0, 1.0];
        let (es0, ef0, n) = face_deviation::<mca_core::math::D2>(1, sides, 0, false, mode)?;
        let (es, ef, _) = face_deviation::<mca_core::math::D2>(1, sides, 0, true, mode)?;
        report("hexagonal rows, uncorrected: stress deviation", es0);
        report("hexagonal rows, corrected: stress deviation", es);
        report("hexagonal rows, corrected: force / (|sigma| S)", ef);
        // Measured: 0.21 and 4.9e-2 uncorrected, 3.4e-8 and 4.7e-8 corrected.
        proptest::prop_assert!(n >= 30, "{n} face automata");
        proptest::prop_assert!(es0 > 0.1 && ef0 > 0.01, "uncorrected {es0:e} {ef0:e}");
        proptest::prop_assert!(
            es < GEOMETRIC && ef < GEOMETRIC,
            "{mode:?}: corrected rows deviate by {es:e} in stress, {ef:e} in force"
        );
    }
    Ok(())
}

#[test]
fn corrected_fcc_faces_are_near_the_continuum_stress() -> TestResult {
    // A bar along y: its x and z faces are (001) faces loaded along them.
    let sides = [8.0, 24.0, 8.0];
    let (es0, ef0, n) =
        face_deviation::<mca_core::math::D3>(1, sides, 1, false, StressMode::ThreeD)?;
    let (es, ef, _) = face_deviation::<mca_core::math::D3>(1, sides, 1, true, StressMode::ThreeD)?;
    report("FCC faces, uncorrected: stress deviation", es0);
    report("FCC faces, uncorrected: force / (|sigma| S)", ef0);
    report("FCC faces, corrected: stress deviation", es);
    report("FCC faces, corrected: force / (|sigma| S)", ef);
    proptest::prop_assert!(n >= 100, "{n} face automata");
    proptest::prop_assert!(es0 > 0.2, "uncorrected {es0:e}");
    // Measured: 0.32 and 0.22 uncorrected, 2.0e-2 and 5.6e-2 corrected.
    proptest::prop_assert!(
        es < 0.1 * es0 && ef < 0.5 * ef0,
        "corrected {es:e}, {ef:e} against {es0:e}, {ef0:e}"
    );
    Ok(())
}
