//! Elastic verification cases (formulation 12.1-12.3): uniaxial tension and
//! compression, pure shear, hydrostatic compression, a two-material bar in series.
//!
//! All run the seed's quasi-static set-up: faces driven by smooth velocity ramps
//! (`(1 - cos)` over 20 wave transits), then held while Cundall local damping removes
//! the kinetic energy, lateral faces free. Aluminium: E = 70 GPa, nu = 0.3,
//! rho = 2700 kg/m^3.

use super::{CaseResult, Figure};
use crate::build::{build, Built, SceneDim};
use crate::runner::{self, RunOptions, RunReport};
use crate::scene::{Scene, SolverKind};
use anyhow::{anyhow, Result};
use mca_core::math::{D2, D3};
use mca_core::switching::Never;
use mca_models::LinearElastic;

const E: f64 = 70e9;
/// Poisson's ratio of the aluminium of every case but the Poisson sweep.
pub(crate) const NU: f64 = 0.3;
const RHO: f64 = 2700.0;
const D: f64 = 1e-3;
const STRAIN: f64 = 1e-4;
/// Series column prefixes `(strain, stress)` of the gauge section (interior planes, core
/// stress) and of the specimen (end groups, end reaction over the cross-section).
const GAUGE: (&str, &str) = ("gauge_eps_", "gauge_sig_");
const SPECIMEN: (&str, &str) = ("eps_", "sig_");

/// What a case loads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Load {
    /// Uniaxial along y, tension (+1) or compression (-1), lateral faces free.
    Uniaxial(f64),
    /// `eps_yy = +e`, `eps_xx = -e`, other faces free: pure shear on the 45 deg planes.
    PureShear,
    /// Equal compression of every face pair (equibiaxial in 2D).
    Hydrostatic,
    /// Uniaxial tension of a bar whose upper half has half the modulus.
    Bimaterial,
}

/// One verification case.
#[derive(Clone, Debug)]
pub struct Case {
    /// Name.
    pub name: String,
    /// 2 or 3.
    pub dim: u8,
    /// `plane-strain`, `plane-stress` or none.
    pub mode: Option<&'static str>,
    /// Lattice name.
    pub lattice: &'static str,
    /// Loading.
    pub load: Load,
    /// Specimen size in automaton sizes `[x, y, z]`.
    pub size: [usize; 3],
    /// Tolerances on E (or G, K) and nu; `None`: report only.
    pub tol: [Option<f64>; 2],
    /// Poisson's ratio of the material (the aluminium's 0.3 but in the Poisson sweep).
    pub nu: f64,
    /// `[specimen] surface_correction`.
    pub surface: bool,
}

/// The elastic cases.
pub fn cases(quick: bool) -> Vec<Case> {
    let s3 = if quick { [8, 16, 8] } else { [16, 32, 16] };
    let s2 = if quick { [20, 40, 1] } else { [40, 80, 1] };
    let c3 = if quick { [8, 8, 8] } else { [14, 14, 14] };
    let c2 = if quick { [20, 20, 1] } else { [40, 40, 1] };
    let mut v = Vec::new();
    let e_tol = Some(0.01);
    let nu_tol = Some(0.02);
    for (lat, tol) in [
        ("fcc", [e_tol, nu_tol]),
        ("hcp", [e_tol, nu_tol]),
        ("sc", [e_tol, nu_tol]),
    ] {
        v.push(Case {
            name: format!("tension-{lat}"),
            dim: 3,
            mode: None,
            lattice: lat,
            load: Load::Uniaxial(1.0),
            size: s3,
            tol,
            nu: NU,
            surface: false,
        });
    }
    // Convergence with resolution: the same tension at 8 and 12 automata across (16 is
    // `tension-fcc` of the full suite), reported only.
    if !quick {
        for w in [8, 12] {
            v.push(Case::tension_fcc(&format!("convergence-fcc-w{w}"), w));
        }
    }
    v.push(Case {
        name: "compression-fcc".into(),
        dim: 3,
        mode: None,
        lattice: "fcc",
        load: Load::Uniaxial(-1.0),
        size: s3,
        tol: [e_tol, nu_tol],
        nu: NU,
        surface: false,
    });
    for (mode, short) in [("plane-strain", "pe"), ("plane-stress", "ps")] {
        v.push(Case {
            name: format!("tension-hex-{short}"),
            dim: 2,
            mode: Some(mode),
            lattice: "hex",
            load: Load::Uniaxial(1.0),
            size: s2,
            tol: [e_tol, nu_tol],
            nu: NU,
            surface: false,
        });
        v.push(Case {
            name: format!("compression-hex-{short}"),
            dim: 2,
            mode: Some(mode),
            lattice: "hex",
            load: Load::Uniaxial(-1.0),
            size: s2,
            tol: [e_tol, nu_tol],
            nu: NU,
            surface: false,
        });
        v.push(Case {
            name: format!("tension-square-{short}"),
            dim: 2,
            mode: Some(mode),
            lattice: "square",
            load: Load::Uniaxial(1.0),
            size: s2,
            tol: [e_tol, nu_tol],
            nu: NU,
            surface: false,
        });
        v.push(Case {
            name: format!("shear-hex-{short}"),
            dim: 2,
            mode: Some(mode),
            lattice: "hex",
            load: Load::PureShear,
            size: c2,
            tol: [Some(0.02), None],
            nu: NU,
            surface: false,
        });
        for load in [Load::PureShear, Load::Hydrostatic] {
            v.push(Case::cell(load, 2, Some(mode), "square", c2));
        }
        v.push(Case {
            name: format!("hydrostatic-hex-{short}"),
            dim: 2,
            mode: Some(mode),
            lattice: "hex",
            load: Load::Hydrostatic,
            size: c2,
            tol: [Some(0.01), None],
            nu: NU,
            surface: false,
        });
    }
    v.push(Case {
        name: "shear-fcc".into(),
        dim: 3,
        mode: None,
        lattice: "fcc",
        load: Load::PureShear,
        size: c3,
        tol: [Some(0.02), None],
        nu: NU,
        surface: false,
    });
    v.push(Case {
        name: "hydrostatic-fcc".into(),
        dim: 3,
        mode: None,
        lattice: "fcc",
        load: Load::Hydrostatic,
        size: c3,
        tol: [Some(0.01), None],
        nu: NU,
        surface: false,
    });
    // The other 3D lattices in shear and hydrostatic compression.
    for lattice in ["sc", "hcp"] {
        for load in [Load::PureShear, Load::Hydrostatic] {
            v.push(Case::cell(load, 3, None, lattice, c3));
        }
    }
    v.extend(poisson_sweep(quick, [s3, s2, c3, c2], [e_tol, nu_tol]));
    v.push(Case {
        name: "bimaterial-fcc".into(),
        dim: 3,
        mode: None,
        lattice: "fcc",
        load: Load::Bimaterial,
        // Slender, so that the lateral constraint at the interface (the halves contract
        // differently) disturbs a small part of the gauge length.
        size: if quick { [6, 48, 6] } else { [8, 96, 8] },
        tol: [Some(0.01), None],
        nu: NU,
        surface: false,
    });
    // The tensions with the surface correction (`docs/surface-correction.md`), reported
    // only; the quick suite leaves out SC and square, whose faces it leaves as they are.
    let corrected: Vec<Case> = v
        .iter()
        .filter(|c| c.name.starts_with("tension-") && c.nu == NU)
        .filter(|c| !quick || !matches!(c.lattice, "sc" | "square"))
        .map(|c| Case {
            name: format!("{}-surface", c.name),
            tol: [None, None],
            surface: true,
            ..c.clone()
        })
        .collect();
    v.extend(corrected);
    v
}

/// Poisson's ratios of the sweep: auxetic and nearly incompressible, on either side of
/// the aluminium's 0.3.
const SWEEP_NU: [f64; 2] = [-0.3, 0.45];

/// The elastic constants at the Poisson's ratios of [`SWEEP_NU`]
/// (`<load>-<lattice>-nu<nu>`), with the tolerances of the aluminium cases of the same
/// load and lattice (`tol`: uniaxial E and nu).
/// - Quick: uniaxial tension of SC (checked, as `tension-sc`), hexagonal plane strain
///   and plane stress, and FCC, reported only (at 8 automata across, the compliant layer
///   of its free faces puts E off by 1.6e-2 at nu = 0.45 and nu by 2.8e-2 at nu = -0.3,
///   errors that halve at 16 across, as `convergence-fcc-w*` shows at nu = 0.3). Pure
///   shear of hexagonal plane strain and plane stress and of FCC. Hydrostatic compression
///   of hexagonal plane strain and plane stress, and of FCC, reported only (its 4-automaton
///   core is 2.1e-2 soft at nu = 0.45, 4.6e-4 at the full size).
/// - Full: tension of FCC and hexagonal plane strain, shear and hydrostatic compression
///   of FCC, at the full sizes.
fn poisson_sweep(
    quick: bool,
    [s3, s2, c3, c2]: [[usize; 3]; 4],
    tol: [Option<f64>; 2],
) -> Vec<Case> {
    let mut v = Vec::new();
    for nu in SWEEP_NU {
        let mut push = |load: Load, lattice: &'static str, mode: Option<&'static str>, tol| {
            let short = super::mode_suffix(mode);
            let dim = if mode.is_some() { 2 } else { 3 };
            let (kind, size) = match load {
                Load::PureShear => ("shear", [c3, c2]),
                Load::Hydrostatic => ("hydrostatic", [c3, c2]),
                _ => ("tension", [s3, s2]),
            };
            v.push(Case {
                name: format!("{kind}-{lattice}{short}-nu{nu}"),
                dim,
                mode,
                lattice,
                load,
                size: size[3 - dim as usize],
                tol,
                nu,
                surface: false,
            });
        };
        let (tension, shear, hydrostatic) =
            (Load::Uniaxial(1.0), Load::PureShear, Load::Hydrostatic);
        let (shear_tol, bulk_tol) = ([Some(0.02), None], [Some(0.01), None]);
        let (pe, ps) = (Some("plane-strain"), Some("plane-stress"));
        if quick {
            push(tension, "sc", None, tol);
            push(tension, "fcc", None, [None, None]);
            push(tension, "hex", pe, tol);
            push(tension, "hex", ps, tol);
            for mode in [pe, ps] {
                push(shear, "hex", mode, shear_tol);
                push(hydrostatic, "hex", mode, bulk_tol);
            }
            push(shear, "fcc", None, shear_tol);
            push(hydrostatic, "fcc", None, [None, None]);
        } else {
            push(tension, "fcc", None, tol);
            push(tension, "hex", pe, tol);
            push(shear, "fcc", None, shear_tol);
            push(hydrostatic, "fcc", None, bulk_tol);
        }
    }
    v
}

/// Velocity table of a smooth ramp to displacement `u` over `t` s, then rest.
fn ramp(u: f64, t: f64) -> String {
    let n = 24;
    let pts: Vec<String> = (0..=n)
        .map(|k| {
            let s = t * k as f64 / n as f64;
            let v = u / t * (1.0 - (2.0 * std::f64::consts::PI * s / t).cos());
            format!("[{s:e}, {v:e}]")
        })
        .collect();
    format!("[{}]", pts.join(", "))
}

impl Case {
    /// Pure shear or hydrostatic compression of the aluminium (`<load>-<lattice>[-pe|-ps]`)
    /// with the FCC and hexagonal cases' tolerances: G within 2e-2, K within 1e-2.
    fn cell(
        load: Load,
        dim: u8,
        mode: Option<&'static str>,
        lattice: &'static str,
        size: [usize; 3],
    ) -> Case {
        let (kind, tol) = match load {
            Load::PureShear => ("shear", Some(0.02)),
            _ => ("hydrostatic", Some(0.01)),
        };
        let short = super::mode_suffix(mode);
        Case {
            name: format!("{kind}-{lattice}{short}"),
            dim,
            mode,
            lattice,
            load,
            size,
            tol: [tol, None],
            nu: NU,
            surface: false,
        }
    }

    /// Uniaxial tension of an FCC block of `w x 2w x w` automaton sizes, report-only.
    pub fn tension_fcc(name: &str, w: usize) -> Case {
        Case {
            name: name.into(),
            dim: 3,
            mode: None,
            lattice: "fcc",
            load: Load::Uniaxial(1.0),
            size: [w, 2 * w, w],
            tol: [None, None],
            nu: NU,
            surface: false,
        }
    }

    fn dimension(&self) -> String {
        super::dimension_name(self.mode)
    }

    /// The scene text of the case.
    pub fn scene(&self) -> String {
        let dim = self.dim as usize;
        let ext: Vec<f64> = (0..dim).map(|k| self.size[k] as f64 * D).collect();
        let h = ext.iter().cloned().fold(0.0, f64::max);
        let cp = 6000.0;
        let t_ramp = 20.0 * h / cp;
        let t_hold = 20.0 * h / cp;
        let zeros = vec!["0.0"; dim].join(", ");
        let vec_s = |v: &[f64]| {
            v.iter()
                .map(|c| format!("{c:e}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let mode = self
            .mode
            .map(|m| format!("mode = \"{m}\"\n"))
            .unwrap_or_default();
        let mut s = format!(
            "[scene]\nname = \"{}\"\ndimension = {dim}\n{mode}\n\
             [[material]]\nname = \"al\"\nyoung = {E:e}\npoisson = {nu}\ndensity = {RHO}\n\n\
             [[material]]\nname = \"soft\"\nyoung = {:e}\npoisson = {nu}\ndensity = {RHO}\n\n\
             [lattice]\nkind = \"{}\"\nspacing = {D:e}\n\n\
             [specimen]\nshape = {{ type = \"box\", lo = [{zeros}], hi = [{}] }}\n\
             surface_correction = {}\n\n",
            self.name,
            E / 2.0,
            self.lattice,
            vec_s(&ext),
            self.surface,
            nu = self.nu,
        );
        if self.load == Load::Bimaterial {
            let mut lo = vec![-1.0; dim];
            lo[1] = ext[1] / 2.0;
            let hi = vec![1.0; dim];
            s += &format!(
                "[[region]]\nmaterial = \"soft\"\nshape = {{ type = \"box\", lo = [{}], hi = [{}] }}\n\n",
                vec_s(&lo),
                vec_s(&hi)
            );
        }
        let axes = ["x", "y", "z"];
        for ax in axes.iter().take(dim) {
            for side in ["min", "max"] {
                s += &format!("[[group]]\nname = \"{ax}-{side}\"\nside = \"{ax}-{side}\"\n\n");
            }
        }
        // Gauge section: interior planes at 1/4 and 3/4 of each extent, one automaton
        // size away from every free surface, and the core between them.
        for (k, ax) in axes.iter().enumerate().take(dim) {
            for (name, frac) in [("lo", 0.25), ("hi", 0.75)] {
                let mut lo: Vec<f64> = ext.iter().map(|e| 0.25 * e).collect();
                let mut hi: Vec<f64> = ext.iter().map(|e| 0.75 * e).collect();
                lo[k] = frac * ext[k] - 0.5 * D;
                hi[k] = frac * ext[k] + 0.5 * D;
                s += &format!(
                    "[[group]]\nname = \"gauge-{ax}-{name}\"\nshape = {{ type = \"box\", lo = [{}], hi = [{}] }}\n\n",
                    vec_s(&lo),
                    vec_s(&hi)
                );
            }
        }
        {
            let lo: Vec<f64> = ext.iter().map(|e| 0.25 * e).collect();
            let hi: Vec<f64> = ext.iter().map(|e| 0.75 * e).collect();
            s += &format!(
                "[[group]]\nname = \"core\"\nshape = {{ type = \"box\", lo = [{}], hi = [{}] }}\n\n",
                vec_s(&lo),
                vec_s(&hi)
            );
        }
        // Which axes are driven, by how much (strain; + stretches).
        let driven: Vec<(usize, f64)> = match self.load {
            Load::Uniaxial(sign) => vec![(1, sign * STRAIN)],
            Load::Bimaterial => vec![(1, STRAIN)],
            Load::PureShear => vec![(1, STRAIN), (0, -STRAIN)],
            Load::Hydrostatic => (0..dim).map(|k| (k, -STRAIN)).collect(),
        };
        for &(ax, strain) in &driven {
            let u = strain * ext[ax];
            for (side, sign) in [("min", -0.5), ("max", 0.5)] {
                let comps: Vec<String> = (0..dim)
                    .map(|k| {
                        if k == ax {
                            ramp(sign * u, t_ramp)
                        } else {
                            "\"free\"".into()
                        }
                    })
                    .collect();
                s += &format!(
                    "[[boundary]]\ngroup = \"{}-{side}\"\nvelocity = [{}]\n\n",
                    axes[ax],
                    comps.join(", ")
                );
            }
        }
        for ax in axes.iter().take(dim) {
            s += &format!("[[measure]]\nkind = \"strain\"\nname = \"eps_{ax}\"\ngroups = [\"{ax}-min\", \"{ax}-max\"]\naxis = \"{ax}\"\n\n");
            s += &format!("[[measure]]\nkind = \"strain\"\nname = \"gauge_eps_{ax}\"\ngroups = [\"gauge-{ax}-lo\", \"gauge-{ax}-hi\"]\naxis = \"{ax}\"\n\n");
            s += &format!("[[measure]]\nkind = \"group-stress\"\nname = \"gauge_sig_{ax}\"\ngroup = \"core\"\ncomponent = \"{ax}{ax}\"\n\n");
        }
        for &(ax, _) in &driven {
            let a = axes[ax];
            s += &format!("[[measure]]\nkind = \"stress\"\nname = \"sig_{a}\"\ngroup = \"{a}-max\"\naxis = \"{a}\"\n\n");
        }
        s += &format!(
            "[run]\nduration = {:e}\ndamping = {{ local = 0.3 }}\n\n[output]\nevery = 20\n",
            t_ramp + t_hold
        );
        let _ = cp;
        s
    }

    /// Runs the case and compares.
    pub fn run(&self, figures: &mut Vec<Figure>) -> Result<Vec<CaseResult>> {
        self.run_text(&self.scene(), figures)
    }

    /// Runs the case on a scene text (the case's own, or a variant of it, e.g. with
    /// another `[run] solver`) and compares.
    pub fn run_text(&self, text: &str, figures: &mut Vec<Figure>) -> Result<Vec<CaseResult>> {
        Ok(self.run_text_steps(text, figures)?.0)
    }

    /// As [`Case::run_text`], also returning the steps taken and the time step (s).
    pub fn run_text_steps(
        &self,
        text: &str,
        figures: &mut Vec<Figure>,
    ) -> Result<(Vec<CaseResult>, u64, f64)> {
        let scene: Scene = toml::from_str(text).map_err(|e| anyhow!("case {}: {e}", self.name))?;
        let start = std::time::Instant::now();
        let ((measured, automata, slope, curve), steps, dt) = match self.dim {
            2 => {
                let run = run_case::<D2>(&scene)?;
                (self.measure(&run), run.1.steps, run.1.dt)
            }
            _ => {
                let run = run_case::<D3>(&scene)?;
                (self.measure(&run), run.1.steps, run.1.dt)
            }
        };
        let eps_end = curve.last().map_or(0.0, |p| p.0);
        figures.push(Figure {
            case: self.name.clone(),
            x: "gauge strain eps_yy".into(),
            y: "core stress sigma_yy".into(),
            measured_label: format!("MCA, {} automata", self.lattice),
            measured: curve,
            analytic_label: "continuum (formulation 12)".into(),
            analytic: vec![(0.0, 0.0), (eps_end, slope * eps_end)],
        });
        let wall = start.elapsed().as_secs_f64();
        let dim = self.dimension();
        let mut out = Vec::new();
        for (quantity, expected, value, slot) in measured {
            let tol = slot.and_then(|k| self.tol[k]);
            out.push(CaseResult::new(
                &self.name,
                &dim,
                self.lattice,
                quantity,
                expected,
                value,
                tol,
                automata,
                wall,
            ));
            out.last_mut().expect("pushed").solver = scene.run.solver.name().into();
        }
        Ok((out, steps, dt))
    }

    /// Measured `(quantity, expected, value, tolerance slot)` from the final state, the
    /// automata, the analytic slope of core stress against gauge strain (Pa) and the
    /// measured curve of the two.
    /// Material constants come from the gauge section (interior planes and core
    /// stress); the specimen-level values (end-group displacements and reaction over
    /// the cross-section) are reported too: they carry the compliant surface layer of
    /// the free faces, an error that falls as the automata shrink.
    #[allow(clippy::type_complexity)]
    fn measure<Dm: mca_core::math::Dim>(
        &self,
        (built, report): &(Built<Dm>, RunReport),
    ) -> (
        Vec<(&'static str, f64, f64, Option<usize>)>,
        usize,
        f64,
        Vec<(f64, f64)>,
    ) {
        let last = |name: &str| -> f64 {
            let k = report.series.column(name).unwrap_or(0);
            report.series.rows.last().map_or(f64::NAN, |r| r[k])
        };
        let nu_m = self.nu;
        let g = E / (2.0 * (1.0 + nu_m));
        let lam = E * nu_m / ((1.0 + nu_m) * (1.0 - 2.0 * nu_m));
        let k3 = E / (3.0 * (1.0 - 2.0 * nu_m));
        let lateral = |prefix: &str| {
            if self.dim == 3 {
                0.5 * (last(&format!("{prefix}eps_x")) + last(&format!("{prefix}eps_z")))
            } else {
                last(&format!("{prefix}eps_x"))
            }
        };
        let plane_strain = self.mode == Some("plane-strain");
        let constants = |e_app: f64, nu_app: f64| {
            if plane_strain {
                // In-plane apparent constants are E/(1-nu^2) and nu/(1-nu).
                let nu = nu_app / (1.0 + nu_app);
                (e_app * (1.0 - nu * nu), nu)
            } else {
                (e_app, nu_app)
            }
        };
        let automata = built.packing.len();
        let (ge, gs) = (last("gauge_eps_y"), last("gauge_sig_y"));
        let curve = match (
            report.series.column("gauge_eps_y"),
            report.series.column("gauge_sig_y"),
        ) {
            (Some(kx), Some(ky)) => report.series.rows.iter().map(|r| (r[kx], r[ky])).collect(),
            _ => Vec::new(),
        };
        let slope: f64;
        let v = match self.load {
            Load::Uniaxial(_) => {
                slope = if plane_strain {
                    E / (1.0 - nu_m * nu_m)
                } else {
                    E
                };
                let (e, nu) = constants(gs / ge, -lateral("gauge_") / ge);
                let eps = last("eps_y");
                let (ea, nua) = constants(last("sig_y") / eps, -lateral("") / eps);
                vec![
                    ("youngs_modulus", E, e, Some(0)),
                    ("poisson_ratio", nu_m, nu, Some(1)),
                    ("apparent_youngs_modulus", E, ea, None),
                    ("apparent_poisson_ratio", nu_m, nua, None),
                ]
            }
            Load::PureShear => {
                slope = 2.0 * g;
                // The deviatoric difference `s_yy - s_xx = 2 G (e_yy - e_xx)` holds whatever
                // the volumetric strain: `s_yy / (2 e_yy)` would add `lambda e_v / (2 e_yy)`,
                // 5 % at nu = 0.45 in plane strain for `e_v = 1e-2 e_yy`. `(strain, stress)`
                // column prefixes: the gauge section's, or the specimen's.
                let shear = |(e, s): (&str, &str)| {
                    let de = last(&format!("{e}y")) - last(&format!("{e}x"));
                    (last(&format!("{s}y")) - last(&format!("{s}x"))) / (2.0 * de)
                };
                vec![
                    ("shear_modulus", g, shear(GAUGE), Some(0)),
                    ("apparent_shear_modulus", g, shear(SPECIMEN), None),
                ]
            }
            Load::Hydrostatic => {
                let (expected, d) = match self.mode {
                    None => (k3, 3.0),
                    Some("plane-strain") => (lam + g, 2.0),
                    Some(_) => (E / (2.0 * (1.0 - nu_m)), 2.0),
                };
                slope = d * expected;
                // Mean stress over volumetric strain, not `s_yy / (d e_yy)`, which assumes
                // equal strains along every axis.
                let axes = &["x", "y", "z"][..self.dim as usize];
                let bulk = |(e, s): (&str, &str)| {
                    let sum = |prefix: &str| -> f64 {
                        axes.iter().map(|a| last(&format!("{prefix}{a}"))).sum()
                    };
                    sum(s) / d / sum(e)
                };
                vec![
                    ("bulk_modulus", expected, bulk(GAUGE), Some(0)),
                    ("apparent_bulk_modulus", expected, bulk(SPECIMEN), None),
                ]
            }
            Load::Bimaterial => {
                // Series compliance of the layer intervals between the gauge planes;
                // an interval across the interface is half in each material.
                let tol = 1e-6 * built.packing.spacing;
                let h = built
                    .packing
                    .positions
                    .iter()
                    .map(|x| x.get_y())
                    .fold(0.0, f64::max);
                let (y_lo, y_hi) = (0.25 * h, 0.75 * h);
                let mut levels: Vec<(f64, u16)> = built
                    .packing
                    .positions
                    .iter()
                    .zip(&built.packing.materials)
                    .map(|(x, &m)| (x.get_y(), m))
                    .collect();
                levels.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
                levels.dedup_by(|a, b| (a.0 - b.0).abs() <= tol);
                let modulus = |m: u16| if m == 1 { E / 2.0 } else { E };
                let (mut len, mut compliance) = (0.0, 0.0);
                for w in levels.windows(2) {
                    let (a, b) = (w[0].0.max(y_lo), w[1].0.min(y_hi));
                    if b <= a {
                        continue;
                    }
                    let mid = 0.5 * (w[0].0 + w[1].0);
                    // Parts of the interval below and above its midpoint.
                    let below = (mid.min(b) - a).max(0.0);
                    let above = (b - mid.max(a)).max(0.0);
                    compliance += below / modulus(w[0].1) + above / modulus(w[1].1);
                    len += b - a;
                }
                let expected = len / compliance;
                slope = expected;
                vec![("youngs_modulus", expected, gs / ge, Some(0))]
            }
        };
        (v, automata, slope, curve)
    }
}

/// The y component of a position (for the layer count).
trait GetY {
    fn get_y(&self) -> f64;
}
impl<V: mca_core::math::VectorSpace> GetY for V {
    fn get_y(&self) -> f64 {
        self.get(1)
    }
}

/// Builds `scene` and runs it quietly without output files: the static solver for
/// `solver = "static"`, else the explicit elastic one.
pub(super) fn run_case<D: SceneDim>(scene: &Scene) -> Result<(Built<D>, RunReport)> {
    let b = build::<D>(scene)?;
    let opts = RunOptions {
        out: None,
        quiet: true,
        log_every: None,
        ..Default::default()
    };
    if scene.run.solver == SolverKind::Static {
        let settings = crate::static_run::StaticSettings::from_run(&scene.run)?;
        let report = crate::static_run::run(&b, &opts, &settings)?;
        return Ok((b, report));
    }
    let model = LinearElastic::new(b.materials.clone())?;
    let mut s = runner::solver(&b, model, Never)?;
    let report = runner::run(&b, &mut s, scene.output.every, &opts)?;
    Ok((b, report))
}
