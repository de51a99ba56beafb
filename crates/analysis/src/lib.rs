//! # hunting-analysis
//!
//! Dynamics of the models, generic over the model traits ([`hunting_ode::System`],
//! [`hunting_models::Parametric`], [`hunting_models::Symmetry`]):
//! - [`bifurcation`]: Hopf start, classification of special points of periodic branches, branch switching;
//! - [`critical`]: critical speeds of a parameter set (V_L, V_NL, bistable range) and two-parameter curves;
//! - [`continuation`]: pseudo-arclength continuation with located test-function zeros;
//! - [`diagram`]: whole diagrams: Hopf start, following, switching, seeded branches;
//! - [`flow`]: flows, variational flows and orbit profiles with a run-time chosen method;
//! - [`floquet`]: Floquet multipliers from segment matrices in product (periodic Schur) form;
//! - [`periodic`]: periodic orbits by simple/multiple shooting (symmetric or general), with multipliers;
//! - [`equilibrium`]: eigenvalues of equilibria and the Hopf point (Knudsen et al. 1992, §5);
//! - [`timeseries`]: sampled solutions with the located flange crossings;
//! - [`symbolic`]: symbolic dynamics of subshifts of finite type (§6, table 2);
//! - [`symbolic_flow`]: partition, transition matrix, slopes and expansion checks of the computed return map (§6);
//! - [`orbits`]: the unstable periodic orbits of every admissible itinerary of the return map (§6, beyond the paper);
//! - [`lyapunov`]: Lyapunov spectra from the variational equations (Benettin/QR), parallel scans;
//! - [`section`]: Poincare sections x2 = 0, first return maps, flange-contact words (§5, §6);
//! - [`attractor`]: classification of attractors (periodic, symmetric, not periodic);
//! - [`stability_map`]: two-parameter brute-force stability maps (V and one parameter), bistability, agreement with critical curves;
//! - [`study`]: parameter studies of the critical speeds: designs (Monte Carlo, scrambled Sobol, Saltelli), statistics, Sobol indices;
//! - [`sweep`]: parallel, deterministic, resumable brute-force amplitude diagrams (figs 3-13).

pub mod attractor;
pub mod bifurcation;
pub mod continuation;
pub mod critical;
pub mod diagram;
pub mod equilibrium;
mod error;
pub mod floquet;
pub mod flow;
pub mod journal;
pub mod lyapunov;
pub mod orbits;
pub mod periodic;
pub mod section;
pub mod stability_map;
pub mod study;
pub mod sweep;
pub mod symbolic;
pub mod symbolic_flow;
pub mod timeseries;

pub use error::{
    AnalysisError, ErrorChain, InvalidInput, NewtonFailure, NoHopf, NonFiniteMatrix, RangeFault,
};
