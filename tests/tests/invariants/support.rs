//! Shared set-up of the solver property tests (formulation 11): random specimens,
//! materials and initial states in 2D and 3D, kinematic driving, and the
//! [`invariant!`] macro that instantiates one generic check per stress mode.
//!
//! Every random quantity of a case comes from the proptest strategy [`cases`]: lattice
//! kind, spacing, specimen size and offset, lattice orientation, material
//! (`E`, `nu in (-0.5, 0.45)`, `rho`) and a seed for the per-automaton velocities and
//! spins ([`Rng`], so that a failing case is reproduced from its printed seed). The time
//! step is `0.3 d / c_P` (formulation 10.2), damping is off and there is no boundary
//! condition.

use mca_core::lattice::Lattice;
use mca_core::material::{IsotropicElastic, StressMode};
use mca_core::math::{Dim, Real, SymTensor, VectorSpace, D2, D3};
use mca_core::packing::Packing;
use mca_core::response::ResponseFunction;
use mca_core::solver::{Solver, SolverConfig};
use mca_core::switching::{Never, SwitchingCriterion};
use mca_lattice::{Fcc, Hcp, Hexagonal, Sc, Shape, SpecimenBuilder, Square};
use mca_models::{HardeningSlope, LinearElastic, LinearHardening, VonMisesWilkins};
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;
pub use proptest::prop_assert;
use proptest::test_runner::Config;
pub use proptest::test_runner::TestCaseError;

/// Result of one property check.
pub type TestResult = Result<(), TestCaseError>;

/// Unit round-off of `f64`.
pub const EPS: Real = Real::EPSILON;

/// Proptest settings: `cases` cases, bounded shrinking (each case runs hundreds of
/// solver steps, so unbounded shrinking of a failure would take minutes).
pub fn config(cases: u32) -> Config {
    Config {
        cases,
        max_shrink_iters: 24,
        ..Config::default()
    }
}

/// Instantiates a generic check `fn check<D: Setup>(&Case, StressMode) -> TestResult`
/// as one proptest per stress mode, in a module `name`: `three_d` (`D3`, SC/FCC/HCP),
/// `plane_strain` and `plane_stress` (`D2`, square/hexagonal). An explicit list of
/// `test: Dim Mode` entries (each optionally with attributes) replaces the default three.
macro_rules! invariant {
    ($name:ident, $check:ident, $cases:expr) => {
        invariant!($name, $check, $cases;
            three_d: D3 ThreeD,
            plane_strain: D2 PlaneStrain,
            plane_stress: D2 PlaneStress);
    };
    ($name:ident, $check:ident, $cases:expr; $($(#[$meta:meta])* $test:ident: $dim:ident $mode:ident),+ $(,)?) => {
        mod $name {
            #[allow(unused_imports)]
            use super::*;
            proptest::proptest! {
                #![proptest_config($crate::support::config($cases))]
                $(
                    $(#[$meta])*
                    #[test]
                    fn $test(case in $crate::support::cases::<mca_core::math::$dim>()) {
                        super::$check::<mca_core::math::$dim>(
                            &case,
                            mca_core::material::StressMode::$mode,
                        )?;
                    }
                )+
            }
        }
    };
}
pub(crate) use invariant;

/// What the tests need of a dimension beyond [`Dim`].
pub trait Setup: Dim {
    /// Number of lattice kinds of the dimension.
    const KINDS: usize;
    /// Range of the specimen sides in units of `d` (a few hundred automata).
    const SIDES: (Real, Real);
    /// Lattice `kind` (3D: 0 SC, 1 FCC, 2 HCP; 2D: 0 square, 1 hexagonal) of spacing
    /// `d` and thickness `h` (2D only).
    fn lattice(kind: usize, d: Real, h: Real) -> Box<dyn Lattice<Self>>;
    /// Vector from the first `N` of three components.
    fn from3(c: [Real; 3]) -> Self::Vector;
    /// Angular vector from three components (2D: the `z` component).
    fn ang3(c: [Real; 3]) -> Self::AngVector;
    /// Lattice orientation from `[z, y, x]` Tait-Bryan angles in degrees (2D: `z` only).
    fn orientation(angles: [Real; 3]) -> Self::Rotation;
    /// Rotation by `angle` (rad) about the angular vector `axis` (unit in 3D; `+-1` in
    /// 2D, where it gives the sense of rotation about `z`).
    fn rotation(axis: &Self::AngVector, angle: Real) -> Self::Rotation;
}

impl Setup for D3 {
    const KINDS: usize = 3;
    const SIDES: (Real, Real) = (4.5, 6.5);
    fn lattice(kind: usize, d: Real, _h: Real) -> Box<dyn Lattice<D3>> {
        match kind {
            0 => Box::new(Sc::new(d).unwrap()),
            1 => Box::new(Fcc::new(d).unwrap()),
            _ => Box::new(Hcp::new(d).unwrap()),
        }
    }
    fn from3(c: [Real; 3]) -> Vector3<Real> {
        Vector3::from(c)
    }
    fn ang3(c: [Real; 3]) -> Vector3<Real> {
        Vector3::from(c)
    }
    fn orientation(angles: [Real; 3]) -> Self::Rotation {
        D3::rotation_from_degrees(&angles).unwrap()
    }
    fn rotation(axis: &Vector3<Real>, angle: Real) -> Self::Rotation {
        D3::rotation_about(axis, angle)
    }
}

impl Setup for D2 {
    const KINDS: usize = 2;
    const SIDES: (Real, Real) = (9.0, 16.0);
    fn lattice(kind: usize, d: Real, h: Real) -> Box<dyn Lattice<D2>> {
        match kind {
            0 => Box::new(Square::new(d, h).unwrap()),
            _ => Box::new(Hexagonal::new(d, h).unwrap()),
        }
    }
    fn from3(c: [Real; 3]) -> Vector2<Real> {
        Vector2::new(c[0], c[1])
    }
    fn ang3(c: [Real; 3]) -> Real {
        c[2]
    }
    fn orientation(angles: [Real; 3]) -> Self::Rotation {
        D2::rotation_from_degrees(&[angles[0]]).unwrap()
    }
    fn rotation(axis: &Real, angle: Real) -> Self::Rotation {
        D2::rotation_about(&1.0, axis.signum() * angle)
    }
}

/// One random case.
#[derive(Clone, Debug)]
pub struct Case {
    /// Lattice kind (see [`Setup::lattice`]).
    pub kind: usize,
    /// Nearest-neighbour distance `d`, m.
    pub spacing: Real,
    /// 2D thickness over `d`.
    pub thickness: Real,
    /// Box sides over `d`.
    pub sides: [Real; 3],
    /// Lower box corner over `d`.
    pub corner: [Real; 3],
    /// Lattice orientation, degrees.
    pub angles: [Real; 3],
    /// Young's modulus, Pa.
    pub young: Real,
    /// Poisson's ratio.
    pub poisson: Real,
    /// Density, kg/m^3.
    pub density: Real,
    /// Seed of the per-automaton random state.
    pub seed: u64,
}

/// Random cases of dimension `D`.
pub fn cases<D: Setup>() -> impl Strategy<Value = Case> {
    let (s0, s1) = D::SIDES;
    (
        0..D::KINDS,
        -4.0..-2.0f64,
        0.2..3.0f64,
        [s0..s1, s0..s1, s0..s1],
        [-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64],
        [-180.0..180.0f64, -90.0..90.0f64, -180.0..180.0f64],
        9.0..11.7f64,
        -0.499..0.45f64,
        1e3..2e4f64,
        any::<u64>(),
    )
        .prop_map(
            |(kind, log_d, thickness, sides, corner, angles, log_e, poisson, density, seed)| Case {
                kind,
                spacing: 10f64.powf(log_d),
                thickness,
                sides,
                corner,
                angles,
                young: 10f64.powf(log_e),
                poisson,
                density,
                seed,
            },
        )
}

/// Small deterministic generator (splitmix64) for per-automaton random values.
pub struct Rng(u64);

impl Rng {
    /// From a seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[-1, 1)`.
    pub fn uniform(&mut self) -> Real {
        (self.next_u64() >> 11) as Real / (1u64 << 52) as Real - 1.0
    }
    /// Vector with components uniform in `[-1, 1)`.
    pub fn vector<D: Setup>(&mut self) -> D::Vector {
        D::from3([self.uniform(), self.uniform(), self.uniform()])
    }
    /// Angular vector with components uniform in `[-1, 1)`.
    pub fn ang<D: Setup>(&mut self) -> D::AngVector {
        D::ang3([self.uniform(), self.uniform(), self.uniform()])
    }
    /// Random unit rotation axis (2D: `+-1`).
    pub fn axis<D: Setup>(&mut self) -> D::AngVector {
        loop {
            let a = self.ang::<D>();
            let n = a.norm();
            if n > 0.2 && n <= 1.0 {
                return a * (1.0 / n);
            }
        }
    }
    /// Random symmetric `N x N` matrix with entries in `[-1, 1)` (upper-left block of a
    /// 3x3 array).
    pub fn symmetric<D: Setup>(&mut self) -> [[Real; 3]; 3] {
        let mut l = [[0.0; 3]; 3];
        for r in 0..D::N {
            for c in r..D::N {
                let v = self.uniform();
                l[r][c] = v;
                l[c][r] = v;
            }
        }
        l
    }
}

/// A generated specimen with its material and time step.
pub struct Scene<D: Setup> {
    /// The packing.
    pub packing: Packing<D>,
    /// The material.
    pub material: IsotropicElastic,
    /// Stress mode.
    pub mode: StressMode,
    /// Spacing `d`, m.
    pub d: Real,
    /// P-wave speed of the mode, m/s.
    pub cp: Real,
    /// Time step `0.3 d / c_P`, s.
    pub dt: Real,
}

impl<D: Setup> Scene<D> {
    /// Builds the specimen of a case.
    pub fn new(case: &Case, mode: StressMode) -> Self {
        let d = case.spacing;
        let lattice = D::lattice(case.kind, d, case.thickness * d);
        let lo = D::from3(case.corner) * d;
        let hi = lo + D::from3(case.sides) * d;
        let packing = SpecimenBuilder::new(lattice.as_ref(), Shape::cuboid(lo, hi))
            .orientation(D::orientation(case.angles))
            .build()
            .expect("specimen");
        let material = IsotropicElastic::new(case.young, case.poisson, case.density).unwrap();
        let cp = material.split(mode).p_wave;
        Scene {
            packing,
            material,
            mode,
            d,
            cp,
            dt: 0.3 * d / cp,
        }
    }

    /// Default solver settings of the mode and time step (converged pivot, no damping).
    pub fn config(&self) -> SolverConfig {
        SolverConfig::new(self.mode, self.dt)
    }

    /// Linear elastic solver on the packing.
    pub fn elastic(&self, config: SolverConfig) -> Solver<D, LinearElastic> {
        self.elastic_on(&self.packing, config)
    }

    /// Linear elastic solver on another packing with this scene's material.
    pub fn elastic_on(
        &self,
        packing: &Packing<D>,
        config: SolverConfig,
    ) -> Solver<D, LinearElastic> {
        Solver::new(packing, LinearElastic::single(self.material), Never, config).unwrap()
    }
}

/// Mean of points.
pub fn centroid<D: Dim>(points: &[D::Vector]) -> D::Vector {
    let mut c = D::Vector::zero();
    for p in points {
        c += *p;
    }
    c * (1.0 / points.len() as Real)
}

/// A random initial state: per-automaton velocities of magnitude up to `v_rand` (m/s)
/// and spins up to `w_rand` (rad/s) on top of a rigid translation of speed `v_rigid`
/// (random direction) and a rigid rotation of rate `omega` (rad/s, random axis) about
/// the centroid, the automata spinning with it.
pub struct Motion {
    /// Random velocity amplitude, m/s.
    pub v_rand: Real,
    /// Random spin amplitude, rad/s.
    pub w_rand: Real,
    /// Rigid translation speed, m/s.
    pub v_rigid: Real,
    /// Rigid rotation rate, rad/s.
    pub omega: Real,
}

impl Motion {
    /// The usual random state of a scene running `steps` steps: random velocities of
    /// `1e-3 c_P` (strains of order 1e-3, linear regime), spins `1e-3 c_P / d`, a rigid
    /// drift of `1e-3 c_P` and a rigid rotation of 0.3 rad over the run.
    pub fn typical<D: Setup>(scene: &Scene<D>, steps: u64) -> Self {
        let v = 1e-3 * scene.cp;
        Motion {
            v_rand: v,
            w_rand: v / scene.d,
            v_rigid: v,
            omega: 0.3 / (steps as Real * scene.dt),
        }
    }

    /// Applies the state to a solver.
    pub fn apply<D: Setup, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
        &self,
        s: &mut Solver<D, R, S>,
        rng: &mut Rng,
    ) {
        let n = s.automata.owned;
        let c = centroid::<D>(&s.automata.pos[..n]);
        let axis = rng.axis::<D>();
        let mut drift = rng.vector::<D>();
        drift = drift * (self.v_rigid / drift.norm().max(1e-3));
        let spin = axis * self.omega;
        for i in 0..n {
            let r = s.automata.pos[i] - c;
            s.automata.vel[i] = rng.vector::<D>() * self.v_rand + drift + D::ang_cross(&spin, &r);
            s.automata.angvel[i] = rng.ang::<D>() * self.w_rand + spin;
        }
    }
}

/// One solver step, any error turned into a test failure.
pub fn advance<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    s: &mut Solver<D, R, S>,
) -> TestResult {
    s.advance()
        .map_err(|e| TestCaseError::fail(format!("step {}: {e}", s.step + 1)))
}

/// `sum_i m_i |v_i|`, the round-off scale of the momentum, kg m/s.
pub fn abs_momentum<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    s: &Solver<D, R, S>,
) -> Real {
    let a = &s.automata;
    (0..a.owned).map(|i| a.mass[i] * a.vel[i].norm()).sum()
}

/// Makes every automaton kinematic: infinite mass and inertia, so that the forces and
/// torques of a step do not change the velocities set before it.
pub fn make_kinematic<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    s: &mut Solver<D, R, S>,
) {
    for i in 0..s.automata.len() {
        s.automata.inv_mass[i] = 0.0;
        s.automata.inertia[i] = Real::INFINITY;
    }
}

/// `L x` for the upper-left `N x N` block of `l`.
pub fn mat_vec<D: Dim>(l: &[[Real; 3]; 3], x: &D::Vector) -> D::Vector {
    let mut v = D::Vector::zero();
    for r in 0..D::N {
        let mut c = 0.0;
        for q in 0..D::N {
            c += l[r][q] * x.get(q);
        }
        v.set(r, c);
    }
    v
}

/// Drives kinematic automata (see [`make_kinematic`]) along an exact rigid motion
/// `x_i(t) = c + V t + R(omega t) (x_i(0) - c)` about the centroid `c` of the
/// positions at construction: before each step, each velocity is set to the chord
/// `(x_i(t + dt) - x_i) / dt` from the current position (so that positions follow the
/// motion to round-off without accumulating errors) and each spin to `omega`.
pub struct RigidDrive<D: Setup> {
    centre: D::Vector,
    arm: Vec<D::Vector>,
    /// Unit rotation axis (2D: `+-1`).
    pub axis: D::AngVector,
    /// Rotation rate, rad/s.
    pub omega: Real,
    /// Translation velocity, m/s.
    pub velocity: D::Vector,
    /// Steps driven.
    pub steps: u64,
}

impl<D: Setup> RigidDrive<D> {
    /// A drive of the current positions of a solver.
    pub fn new<R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
        s: &Solver<D, R, S>,
        axis: D::AngVector,
        omega: Real,
        velocity: D::Vector,
    ) -> Self {
        let n = s.automata.owned;
        let centre = centroid::<D>(&s.automata.pos[..n]);
        let arm = s.automata.pos[..n].iter().map(|x| *x - centre).collect();
        RigidDrive {
            centre,
            arm,
            axis,
            omega,
            velocity,
            steps: 0,
        }
    }

    /// Rotation after `steps` steps of `dt`.
    pub fn rotation(&self, steps: u64, dt: Real) -> D::Rotation {
        D::rotation(&self.axis, self.omega * dt * steps as Real)
    }

    /// Largest distance of the automata from the exact rigid motion with rotation
    /// `rot`, after [`RigidDrive::steps`] steps, m.
    pub fn position_error<R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
        &self,
        s: &Solver<D, R, S>,
        rot: &D::Rotation,
    ) -> Real {
        let shift = self.centre + self.velocity * (s.config.dt * self.steps as Real);
        self.arm
            .iter()
            .enumerate()
            .map(|(i, arm)| (shift + D::rotate(rot, arm) - s.automata.pos[i]).norm())
            .fold(0.0, Real::max)
    }

    /// Sets the velocities and spins of the next step and advances the solver.
    pub fn step<R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
        &mut self,
        s: &mut Solver<D, R, S>,
    ) -> TestResult {
        let dt = s.config.dt;
        let next = self.steps + 1;
        let rot = self.rotation(next, dt);
        let shift = self.centre + self.velocity * (dt * next as Real);
        let spin = self.axis * self.omega;
        for (i, arm) in self.arm.iter().enumerate() {
            let target = shift + D::rotate(&rot, arm);
            s.automata.vel[i] = (target - s.automata.pos[i]) * (1.0 / dt);
            s.automata.angvel[i] = spin;
        }
        advance(s)?;
        self.steps = next;
        Ok(())
    }
}

/// `sum_j S_ij q0_ij / Omega_i` over the pairs of each automaton: the weight of the
/// pair forces in the average stress (`tr A_i`, at most `N` for a consistent lattice),
/// so that `|sigma_i|_F <= W_i max_j |sigma_p n + tau_p|` (`|sym(n (x) f)|_F <= |f|`).
pub fn stress_weights<D: Dim>(packing: &Packing<D>) -> Vec<Real> {
    let mut w = vec![0.0; packing.len()];
    for p in &packing.pairs {
        w[p.i as usize] += p.area * p.q0[0] / packing.volumes[p.i as usize];
        w[p.j as usize] += p.area * p.q0[1] / packing.volumes[p.j as usize];
    }
    w
}

/// Largest `|x_i|` of the positions (the absolute round-off scale of positions), m.
pub fn max_abs<D: Dim>(points: &[D::Vector]) -> Real {
    points.iter().map(|p| p.norm()).fold(0.0, Real::max)
}

/// Prints a measured quantity when `MCA_INVARIANT_REPORT` is set (to see how close the
/// cases come to their tolerances: `MCA_INVARIANT_REPORT=1 cargo test -p mca-tests
/// --release -- --nocapture`).
pub fn report(what: &str, value: Real) {
    if std::env::var_os("MCA_INVARIANT_REPORT").is_some() {
        eprintln!("{what}: {value:e}");
    }
}

/// Von Mises plasticity of `m` with linear hardening: yield stress `yield_ratio E`,
/// tangent modulus `0.1 E`.
pub fn von_mises(m: IsotropicElastic, yield_ratio: Real) -> VonMisesWilkins<LinearHardening> {
    let hardening = LinearHardening::new(
        yield_ratio * m.young,
        HardeningSlope::Tangent(0.1 * m.young),
        &m,
    )
    .unwrap();
    VonMisesWilkins::single(m, hardening).unwrap()
}

/// A [`von_mises`] solver on `scene` in the random state of [`Motion::typical`] drawn
/// from `seed`, whose stresses reach about `1e-2 E`: most automata yield, many far
/// beyond.
pub fn violent_plastic<D: Setup>(
    scene: &Scene<D>,
    seed: u64,
    yield_ratio: Real,
    config: SolverConfig,
) -> Solver<D, VonMisesWilkins<LinearHardening>> {
    let response = von_mises(scene.material, yield_ratio);
    let mut s = Solver::new(&scene.packing, response, Never, config).unwrap();
    Motion::typical(scene, 100).apply(&mut s, &mut Rng::new(seed));
    s
}

/// Continuum stress of the symmetric strain `e` (upper-left `N x N` block) in `mode`,
/// as `[[Real; 3]; 3]` including `zz`, Pa.
pub fn continuum<D: Setup>(scene: &Scene<D>, e: &[[Real; 3]; 3]) -> [[Real; 3]; 3] {
    let g = scene.material.shear();
    let lam = scene.material.lambda();
    let lam_d = if scene.mode == StressMode::PlaneStress {
        2.0 * g * lam / (lam + 2.0 * g)
    } else {
        lam
    };
    let tr: Real = (0..D::N).map(|k| e[k][k]).sum();
    let mut s = [[0.0; 3]; 3];
    for a in 0..D::N {
        for b in 0..D::N {
            s[a][b] = 2.0 * g * e[a][b] + if a == b { lam_d * tr } else { 0.0 };
        }
    }
    if scene.mode == StressMode::PlaneStrain {
        s[2][2] = lam * tr;
    }
    s
}

/// Sets `v = L x`, `omega = skew L` on every automaton of a kinematic solver and
/// advances one step.
pub fn affine_step<D: Setup, R: ResponseFunction<D>, Sw: SwitchingCriterion<D>>(
    s: &mut Solver<D, R, Sw>,
    l: &[[Real; 3]; 3],
) -> TestResult {
    let w = [
        0.5 * (l[2][1] - l[1][2]),
        0.5 * (l[0][2] - l[2][0]),
        0.5 * (l[1][0] - l[0][1]),
    ];
    for i in 0..s.automata.owned {
        s.automata.vel[i] = mat_vec::<D>(l, &s.automata.pos[i]);
        s.automata.angvel[i] = D::ang3(w);
    }
    advance(s)
}

/// Largest relative deviation of the average stress from `expect` over the flagged
/// automata, and the largest force over `|sigma| S`.
pub fn deviation<D: Setup, R: ResponseFunction<D>, Sw: SwitchingCriterion<D>>(
    s: &Solver<D, R, Sw>,
    expect: &[[Real; 3]; 3],
    flag: &[bool],
) -> (Real, Real) {
    let scale = expect
        .iter()
        .flatten()
        .fold(0.0, |m: Real, v| m.max(v.abs()));
    let area = s
        .pairs
        .per_pair(|c| c.area)
        .into_iter()
        .fold(0.0, Real::max);
    let (mut es, mut ef): (Real, Real) = (0.0, 0.0);
    for i in (0..s.automata.owned).filter(|&i| flag[i]) {
        let t = s.stress_of(i).to_sym3();
        for a in 0..3 {
            for b in 0..3 {
                es = es.max((t.get(a, b) - expect[a][b]).abs() / scale);
            }
        }
        ef = ef.max(s.automata.force[i].norm() / (scale * area));
    }
    (es, ef)
}
