//! Solver settings.

use crate::material::StressMode;
use crate::math::Real;
use serde::{Deserialize, Serialize};

/// How the implicit pivot (mean-stress) coupling of a step is solved (formulation 4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum MeanStressScheme {
    /// The default: `Chebyshev` (default settings) for a scene whose coefficients stay
    /// valid between steps (no switching), `Converged` (default settings) otherwise.
    #[default]
    Auto,
    /// `dp = K_d dtheta` from the kinematic split (4.3): no iteration; exact only for
    /// complete neighbourhoods in homogeneous states.
    Explicit,
    /// The seed's scheme: local predictor and one corrector sweep (4.2).
    PredictorCorrector,
    /// Diagonal-solved Jacobi sweeps from the local predictor until the relative change
    /// is below `tol` or `max_sweeps` sweeps were made (4.2).
    Converged {
        /// Relative stopping tolerance (default 1e-4).
        #[serde(default = "default_tol")]
        tol: Real,
        /// Sweep limit (default 50).
        #[serde(default = "default_max_sweeps")]
        max_sweeps: u32,
    },
    /// The sweeps of `Converged`, accelerated by Chebyshev semi-iteration on an upper
    /// bound of the sweep's spectral radius, with the same stopping test (4.2). It
    /// converges to the same solution; its last change overstates its error less than
    /// the plain sweeps' does, so a looser `tol` gives the same accuracy.
    Chebyshev {
        /// Relative stopping tolerance (default 3e-4).
        #[serde(default = "default_chebyshev_tol")]
        tol: Real,
        /// Sweep limit (default 50).
        #[serde(default = "default_max_sweeps")]
        max_sweeps: u32,
    },
}

fn default_tol() -> Real {
    1e-4
}

fn default_chebyshev_tol() -> Real {
    3e-4
}

fn default_max_sweeps() -> u32 {
    50
}

impl MeanStressScheme {
    /// The scheme a step runs: `Auto` made concrete for a scene whose coefficients are
    /// `kept` between steps (no switching) or not; every other scheme as it is.
    pub fn resolved(self, kept: bool) -> MeanStressScheme {
        match self {
            // Measured on the bundled FCC tension scene: `Converged` to 1e-4 is within
            // 5e-6 of the fully converged E and nu at 9 sweeps a step; the seed's
            // predictor-corrector is 0.3 % off in E and 1.4 % in nu; 1e-6 costs 15
            // sweeps for no visible gain. `Chebyshev` to 3e-4 is as accurate in 7
            // sweeps. Scenes with switching keep the plain sweeps: their spectral bound
            // is the looser row-sum bound of each step, and the chaotic part of
            // fracture runs (the peak load after the first break of the Brazilian disc
            // case, which moves by 4 % between plain sweeps to 1e-6 and to 1e-8) would
            // move across that case's 5 % bound.
            MeanStressScheme::Auto if kept => MeanStressScheme::Chebyshev {
                tol: default_chebyshev_tol(),
                max_sweeps: default_max_sweeps(),
            },
            MeanStressScheme::Auto => MeanStressScheme::Converged {
                tol: default_tol(),
                max_sweeps: default_max_sweeps(),
            },
            other => other,
        }
    }
}

/// Where the pivot sweeps of a step start (`Converged` and `Chebyshev` schemes; the
/// seed's predictor-corrector always starts from the local predictor).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PivotStart {
    /// The local predictor plus the correction of the last two steps extrapolated in
    /// time (see the solver's `pivot_history` module). Same fixed point and stopping
    /// test, fewer sweeps.
    #[default]
    Extrapolated,
    /// The local predictor alone, exact for uniform increments (4.2).
    Local,
}

/// Damping for quasi-static runs (formulation 10.3). All zero by default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Damping {
    /// Cundall local non-viscous damping `alpha` in `[0, 1)`: each force component is
    /// scaled by `1 - alpha sgn(F v)`. Does not move equilibria; quasi-static use only.
    #[serde(default)]
    pub local: Real,
    /// Global viscous damping rate `gamma`, 1/s: `F -= gamma m v`, `T -= gamma J omega`.
    #[serde(default)]
    pub viscous: Real,
}

/// Stopping rule of the consistent plastic return (formulation 6.3 iterated to
/// consistency; see the solver's `plastic` module).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlasticIteration {
    /// Largest accepted relative difference between an automaton's gathered deviator
    /// magnitude and its returned one (for von Mises, `|sigma_int / sigma_y - 1|`).
    pub tol: Real,
    /// Corrector passes (pair re-split, gather, return) at most per step; 1 is the
    /// single corrector pass of formulation 6.3.
    pub max_passes: u32,
    /// Start the first re-split of a step from the factor predicted with each
    /// automaton's last converged ratio `(1 - M) / (1 - M_0)` instead of its pass-0 factor
    /// `M_0` (only with `max_passes > 1`). It changes where the iteration starts, not
    /// its fixed point: the converged state agrees within `tol`, in fewer passes.
    pub predict: bool,
}

impl Default for PlasticIteration {
    fn default() -> Self {
        PlasticIteration {
            // Measured on the plastic cases of `mca verify` (full sizes): against 1e-6,
            // 1e-5 moves every value by at most 5e-4 relative (the tangent moduli; the
            // yield stresses by at most 3e-4), a fifteenth of their errors against the
            // analytic values or less, with 0.6 of the passes on the bench blocks.
            // 1e-4 moves the tangent moduli by 3e-3 and doubles the error of the FCC
            // one.
            tol: 1e-5,
            max_passes: 50,
            predict: true,
        }
    }
}

/// Settings of the explicit solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverConfig {
    /// Stress-state mode (3D, plane strain, plane stress).
    pub mode: StressMode,
    /// Time step, s.
    pub dt: Real,
    /// Pivot coupling scheme.
    pub mean_stress: MeanStressScheme,
    /// Start of the pivot sweeps.
    pub pivot_start: PivotStart,
    /// Damping.
    pub damping: Damping,
    /// Bending and torsion couple factors `[beta_b, beta_t]` (formulation 7.2).
    pub couple_factors: [Real; 2],
    /// Run the blow-up watch (non-finite values, energy growth, overlap) every this
    /// many steps (0: never).
    pub check_every: u64,
    /// Limits of the blow-up watch.
    pub watch: super::WatchLimits,
    /// Coulomb friction of unlinked contacts (used only with a switching criterion).
    pub friction: super::contact::Friction,
    /// Search for new contacts between automata that are not pairs (used only with a
    /// switching criterion; off by default).
    pub new_contacts: super::contact_search::NewContacts,
    /// Stopping rule of the consistent plastic return.
    pub plastic: PlasticIteration,
}

impl SolverConfig {
    /// Defaults for a mode and time step: converged pivot, no damping, couples on.
    pub fn new(mode: StressMode, dt: Real) -> Self {
        SolverConfig {
            mode,
            dt,
            mean_stress: MeanStressScheme::default(),
            pivot_start: PivotStart::default(),
            damping: Damping::default(),
            couple_factors: [1.0, 1.0],
            check_every: 100,
            watch: super::WatchLimits::default(),
            friction: super::contact::Friction::default(),
            new_contacts: super::contact_search::NewContacts::default(),
            plastic: PlasticIteration::default(),
        }
    }
}
