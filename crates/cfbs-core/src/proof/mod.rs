//! Proofs through the code: the closed loop's own [`ClosedLoop::field`],
//! [`ClosedLoop::lyapunov`], [`ClosedLoop::decrease`], [`Structured::errors`] and
//! [`Structured::sigma`], evaluated over an exact scalar, prove two identities of a
//! behavior on the path the code takes at a proof point:
//!
//! - **the derivative identity** `V' + W = 0`, for every state at which the code decides
//!   its branches as at the proof point (no saturation, no filter limit, the kinematics'
//!   branch), not only at the states a run visits;
//! - **the structure** the behavior declares ([`Structured::structure`]): `nu' = (-K + S_0 +
//!   sum_j sigma_j S_j) nu` with the code's own `nu` and `sigma`, and `V = 1/2 nu^T P nu`,
//!   so that the certificates, which are about the declared structure, are about the loop
//!   that runs.
//!
//! **Method** (randomized polynomial-identity testing). On one path the code computes
//! rational functions of the state, of fresh indeterminates for the sines, cosines and
//! other functions it calls ([`exact`]), and of its constants (read as the fractions they
//! round, [`constant`]). [`Exact`] evaluates them at a uniformly random point of `F_p^k`
//! for a random prime `p` in `[2^61, 2^62)`, with the tangent along the field for the time
//! derivatives, while an `f64` shadow at the proof point decides every branch. A rational
//! function whose numerator, of total degree at most `d`, is not the zero polynomial
//! vanishes there with probability at most `d / p` (Schwartz-Zippel); the evaluation
//! carries `d`. Each identity is tested at [`TRIALS`] independent points: a claim that is
//! false passes all with probability at most `(d / p)^TRIALS`, the figure each proof
//! states. A nonzero value at any point refutes it exactly.
//!
//! **Side conditions.** Every site at which the code read a value to decide
//! ([`crate::real::Real::value`], a comparison, `abs`, a clip) is recorded with the values
//! read there at the proof point: the proof holds wherever the code decides those as it
//! did there. A function the proof does not model, or a value the code reads and feeds
//! back into its arithmetic (rather than to branch), is outside it: the first fails the
//! proof by name, the second is the caller's to avoid (see [`crate::real::Real::value`]).

pub mod constant;
pub mod degree;
mod derive;
pub mod exact;
pub use cfbs_kernel::modp;
mod naming;
pub mod tape;

use crate::system::{Behavior, ClosedLoop, Structured};
use cfbs_kernel::structure::ErrorStructure;
pub use exact::Exact;
use serde::Serialize;
use tape::{Reads, Site};

/// Independent random points each identity is tested at.
pub const TRIALS: usize = 2;

/// Draws of a point that divided by zero before a proof gives up.
const MAX_DRAWS: usize = 8;

/// An identity's outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "status", content = "reason", rename_all = "snake_case")]
pub enum Outcome {
    /// It holds at every trial point: the claim is proved (with the failure probability
    /// stated beside it).
    Proved,
    /// It fails at a point, exactly: the reason names what differs.
    Refuted(String),
    /// Neither (a function the proof does not model, a division by zero at every draw).
    NotProved(String),
}

impl Outcome {
    /// Whether it is [`Outcome::Proved`].
    pub fn proved(&self) -> bool {
        matches!(self, Outcome::Proved)
    }
}

pub use cfbs_kernel::code::PointValues;

/// The proofs of one behavior at one proof point.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CodeProof {
    /// The behavior.
    pub behavior: String,
    /// `V' + W = 0` on the path.
    pub identity: Outcome,
    /// The declared structure and `V = 1/2 nu^T P nu` on the path (`None` for a loop that
    /// declares none).
    pub structure: Option<Outcome>,
    /// The prime.
    pub prime: u64,
    /// Degree bound of the identity's numerator `V' + W`.
    pub identity_degree: u32,
    /// Degree bound of the structure's numerators (the largest over its rows and `V`).
    pub structure_degree: u32,
    /// `(d / p)^TRIALS` of the larger degree: the probability that a claim that is false
    /// passes every trial.
    pub failure_probability: f64,
    /// The sites where the code decided, with the values read there: the side conditions.
    pub sites: Vec<(Site, Reads)>,
    /// How many fresh indeterminates (sines and cosines, roots, arc tangents) the
    /// evaluation drew at a point.
    pub fresh: usize,
    /// The values at each trial point, for the kernel.
    pub points: Vec<PointValues>,
    /// The proof point (the state the shadow ran at).
    pub at: Vec<f64>,
    /// Where the code's path approximates, if it does ([`crate::real::Real::approximation`]):
    /// then neither identity is proved there, and a run looks for another proof point.
    pub approximation: Option<String>,
}

/// A 64-bit hash of `words` (SplitMix64 folded): seeds from a behavior and a point.
pub fn seed_of(words: &[u64]) -> u64 {
    words.iter().fold(0x243F_6A88_85A3_08D3u64, |h, &w| {
        let mut x = h ^ w.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        x = (x ^ (x >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        x ^ (x >> 31)
    })
}

/// One trial's evaluation.
struct Trial {
    values: PointValues,
    /// `V' + W` (value) and its degree bound.
    identity: (u64, u32),
    /// For each structure row, `nu_i' - ((-K + S(sigma)) nu)_i` and the degree bound.
    rows: Vec<(u64, u32)>,
    /// `V - 1/2 nu^T P nu` and its degree bound.
    quadratic: (u64, u32),
    tape: tape::Tape,
}

/// The structure's entries as field elements: `-K + S_0` and each `S_j`.
struct FieldStructure {
    base: Vec<Vec<u64>>,
    sigma: Vec<Vec<Vec<u64>>>,
    half_p: Vec<u64>,
}

#[allow(clippy::needless_range_loop)] // (a matrix's entries by row and column)
fn field_structure(st: &ErrorStructure, p: u64) -> Option<FieldStructure> {
    let q = |x: &cfbs_kernel::rational::Q| modp::of_rational(x, p);
    let n = st.p.len();
    let mut base = vec![vec![0; n]; n];
    for i in 0..n {
        for j in 0..n {
            base[i][j] = q(&st.constant[i][j])?;
        }
        base[i][i] = modp::sub(base[i][i], q(&st.k[i])?, p);
    }
    let sigma = st
        .sigma
        .iter()
        .map(|(_, m)| {
            m.iter()
                .map(|row| row.iter().map(q).collect::<Option<Vec<_>>>())
                .collect::<Option<Vec<_>>>()
        })
        .collect::<Option<Vec<_>>>()?;
    let half = modp::inv(2, p)?;
    let half_p =
        st.p.iter()
            .map(|x| q(x).map(|v| modp::mul(v, half, p)))
            .collect::<Option<Vec<_>>>()?;
    Some(FieldStructure { base, sigma, half_p })
}

/// The structure's side of a trial: its rows' residuals, `V - 1/2 nu^T P nu`, and the
/// code's `nu`, `nu'` and `sigma` at the point.
struct StructureEval {
    rows: Vec<(u64, u32)>,
    quadratic: (u64, u32),
    nu: Vec<Exact>,
    sigma: Vec<Exact>,
}

#[allow(clippy::needless_range_loop)] // (a matrix's entries by row and column)
fn structure_eval<S: Structured>(
    sys: &S,
    behavior: S::Behavior,
    fs: &FieldStructure,
    z: &[Exact],
    along: &[Exact],
    v: Exact,
) -> StructureEval {
    use degree::Degree;
    let nu = sys.errors(behavior, along);
    let sigma = sys.sigma(behavior, z);
    let n = nu.len();
    if n != fs.base.len() || sigma.len() != fs.sigma.len() {
        return StructureEval {
            rows: Vec::new(),
            quadratic: (0, 0),
            nu,
            sigma,
        };
    }
    let mut rows = Vec::with_capacity(n);
    for i in 0..n {
        // nu_i' - (-K + S_0 + sum_j sigma_j S_j)_i . nu, degrees as a sum of products
        let mut acc = nu[i].tangent();
        let mut deg = acc.dv;
        for j in 0..n {
            let mut coef = Exact::field_constant(fs.base[i][j]);
            for (s, m) in sigma.iter().zip(&fs.sigma) {
                if m[i][j] != 0 {
                    coef += *s * Exact::field_constant(m[i][j]);
                }
            }
            if coef.v != 0 || coef.dv != Degree::CONSTANT {
                let term = coef * nu[j];
                acc -= term;
                deg = deg.plus(term.dv);
            }
        }
        rows.push((acc.v, deg.num));
    }
    let (mut quad, mut qdeg) = (v, v.dv);
    for (x, h) in nu.iter().zip(&fs.half_p) {
        let term = Exact::field_constant(*h) * *x * *x;
        quad -= term;
        qdeg = qdeg.plus(term.dv);
    }
    StructureEval {
        rows,
        quadratic: (quad.v, qdeg.num),
        nu,
        sigma,
    }
}

/// The structure's side of a trial from the state, the state along the field and `V`.
type StructureOf<'a> = dyn Fn(&[Exact], &[Exact], Exact) -> StructureEval + 'a;

/// One trial of `behavior` at the proof point `(mode, t, at)`: the state's entries drawn
/// uniformly, the field, `V` along it and `W`; `structure` adds the structure's side.
#[allow(clippy::too_many_arguments)] // (one evaluation's inputs, each used once)
fn trial<S: ClosedLoop>(
    sys: &S,
    behavior: S::Behavior,
    mode: &S::Mode,
    t: f64,
    at: &[f64],
    p: u64,
    seed: u64,
    structure: Option<&StructureOf>,
) -> Trial {
    let (mut trial, tape) = tape::record(p, seed, || {
        use degree::Degree;
        let z: Vec<Exact> = at
            .iter()
            .map(|&x| Exact::indeterminate(tape::draw(), x, 0, Degree::CONSTANT))
            .collect();
        let mut f = vec![Exact::constant(0.0); z.len()];
        sys.field(mode, t, &z, &mut f);
        let along: Vec<Exact> = z
            .iter()
            .zip(&f)
            .map(|(x, fx)| Exact::indeterminate(x.v, x.shadow, fx.v, fx.dv))
            .collect();
        let v = sys.lyapunov(behavior, &along);
        let w = sys.decrease(behavior, &z);
        let identity = (modp::add(v.t, w.v, p), v.dt.plus(w.dv).num);
        let st = structure.map(|f| f(&z, &along, v));
        let (nu, sigma) = st.as_ref().map_or((Vec::new(), Vec::new()), |s| (s.nu.clone(), s.sigma.clone()));
        Trial {
            values: PointValues {
                nu: nu.iter().map(|x| x.v).collect(),
                nu_dot: nu.iter().map(|x| x.t).collect(),
                sigma: sigma.iter().map(|x| x.v).collect(),
                v: v.v,
                v_dot: v.t,
                w: w.v,
            },
            identity,
            rows: st.as_ref().map_or(Vec::new(), |s| s.rows.clone()),
            quadratic: st.as_ref().map_or((0, 0), |s| s.quadratic),
            tape: tape::Tape::default(),
        }
    });
    trial.tape = tape;
    trial
}

/// The trials of one proof: [`TRIALS`] points that divided by nothing, drawing again
/// (up to [`MAX_DRAWS`] each) where one did; fewer if the code calls a function the proof
/// does not model. Returns them and the number drawn.
fn trials<S: ClosedLoop>(
    sys: &S,
    mode: &S::Mode,
    t: f64,
    at: &[f64],
    p: u64,
    seed: u64,
    structure: Option<&StructureOf>,
) -> (Vec<Trial>, usize) {
    let behavior = sys.behavior_of(mode);
    let mut out = Vec::new();
    let mut draws = 0;
    while out.len() < TRIALS && draws < MAX_DRAWS * TRIALS {
        let tr = trial(sys, behavior, mode, t, at, p, seed_of(&[seed, draws as u64]), structure);
        draws += 1;
        let unmodelled = !tr.tape.unmodelled.is_empty();
        if tr.tape.zero_divisions.is_empty() || unmodelled {
            out.push(tr);
        }
        if unmodelled {
            break;
        }
    }
    (out, draws)
}

/// The proof's record from its trials, with the identity judged; `None` (and the
/// outcome set) where the trials do not decide.
fn judge_identity<S: ClosedLoop>(
    sys: &S,
    mode: &S::Mode,
    t: f64,
    at: &[f64],
    proof: &mut CodeProof,
    trials: &[Trial],
    draws: usize,
) -> bool {
    let Some(first) = trials.first() else {
        proof.identity = Outcome::NotProved("the code divides by zero at every point drawn".into());
        return false;
    };
    proof.sites = first.tape.reads.iter().map(|(s, r)| (*s, *r)).collect();
    proof.fresh = first.tape.fresh_count;
    proof.identity_degree = trials.iter().map(|t| t.identity.1).max().unwrap_or(0);
    proof.structure_degree = trials
        .iter()
        .flat_map(|t| t.rows.iter().map(|r| r.1).chain([t.quadratic.1]))
        .max()
        .unwrap_or(0);
    let d = proof.identity_degree.max(proof.structure_degree) as f64;
    proof.failure_probability = (d / proof.prime as f64).min(1.0).powi(TRIALS as i32);
    proof.points = trials.iter().map(|t| t.values.clone()).collect();
    if let Some((site, what)) = first.tape.approximations.iter().next() {
        let why = format!("the code approximates on this path ({what}, at {site})");
        proof.identity = Outcome::NotProved(why.clone());
        proof.approximation = Some(why);
        return false;
    }
    if let Some((site, name)) = first.tape.unmodelled.iter().next() {
        proof.identity = Outcome::NotProved(format!("the code calls {name} at {site}, which the proof does not model"));
        return false;
    }
    if trials.len() < TRIALS {
        proof.identity = Outcome::NotProved(format!(
            "the code divides by zero at {} of {draws} points drawn",
            draws - trials.len()
        ));
        return false;
    }
    proof.identity = if trials.iter().all(|t| t.identity.0 == 0) {
        Outcome::Proved
    } else {
        match naming::identity_failure(sys, mode, t, at) {
            (why, true) => Outcome::NotProved(why),
            (why, false) => Outcome::Refuted(why),
        }
    };
    true
}

fn blank(behavior: &str, p: u64, at: &[f64]) -> CodeProof {
    CodeProof {
        behavior: behavior.to_string(),
        identity: Outcome::NotProved("not evaluated".into()),
        structure: None,
        prime: p,
        identity_degree: 0,
        structure_degree: 0,
        failure_probability: 1.0,
        sites: Vec::new(),
        fresh: 0,
        points: Vec::new(),
        at: at.to_vec(),
        approximation: None,
    }
}

/// Proves the derivative identity `V' + W = 0` of the behavior `mode` runs, on the path
/// its code takes at the proof point `(mode, t, at)` (a state inside the theorem's
/// assumptions), from the random seed `seed`, for any closed loop: the structure is not
/// judged ([`prove`] does, for a loop that declares one). Evaluate a loop's nominal form:
/// the identity is the controller's claim about it.
pub fn prove_identity<S: ClosedLoop>(sys: &S, mode: &S::Mode, t: f64, at: &[f64], seed: u64) -> CodeProof {
    let p = modp::prime_at_least(seed_of(&[seed, 0x5052_494d]));
    let mut proof = blank(sys.behavior_of(mode).name(), p, at);
    let (trials, draws) = trials(sys, mode, t, at, p, seed, None);
    judge_identity(sys, mode, t, at, &mut proof, &trials, draws);
    proof
}

/// [`prove_identity`], and the behavior's declared structure ([`Structured::structure`]):
/// `nu' = (-K + S(sigma)) nu` and `V = 1/2 nu^T P nu` with the code's `nu` and `sigma`, on
/// the same path. A refuted structure names the entry that differs and both values.
pub fn prove<S: Structured>(sys: &S, mode: &S::Mode, t: f64, at: &[f64], seed: u64) -> CodeProof {
    prove_against(sys, mode, t, at, seed, &sys.structure(sys.behavior_of(mode)))
}

/// [`prove`] against the structure `st` instead of the one the loop declares (a derived one,
/// [`derive_structure`]).
pub fn prove_against<S: Structured>(sys: &S, mode: &S::Mode, t: f64, at: &[f64], seed: u64, st: &ErrorStructure) -> CodeProof {
    let behavior = sys.behavior_of(mode);
    let st = st.clone();
    let p = modp::prime_at_least(seed_of(&[seed, 0x5052_494d]));
    let mut proof = blank(behavior.name(), p, at);
    let Some(fs) = field_structure(&st, p) else {
        proof.structure = Some(Outcome::NotProved(
            "a declared entry's denominator is a multiple of the prime".into(),
        ));
        return proof;
    };
    let eval = |z: &[Exact], along: &[Exact], v: Exact| structure_eval(sys, behavior, &fs, z, along, v);
    let (trials, draws) = trials(sys, mode, t, at, p, seed, Some(&eval));
    if !judge_identity(sys, mode, t, at, &mut proof, &trials, draws) {
        proof.structure = Some(proof.identity.clone());
        return proof;
    }
    let first = &trials[0];
    proof.structure = Some(if first.rows.is_empty() {
        Outcome::Refuted(format!(
            "the code's nu has {} coordinates and sigma {}, the declared structure {} and {}",
            first.values.nu.len(),
            first.values.sigma.len(),
            st.names.len(),
            st.sigma.len()
        ))
    } else if let Some(i) = (0..st.names.len()).find(|&i| trials.iter().any(|t| t.rows[i].0 != 0)) {
        match naming::structure_at_rounding(sys, mode, t, at, &st) {
            Some(worst) => Outcome::NotProved(format!(
                "the code's {}' differs from the declared row, but by at most {worst:.1e} relative at the proof point and around it: the size of rounding. A constant the structure needs exactly is formed in f64 (for example T::c(a * b)), or the declaration builds an entry from a gain other than as the code reads it (cfbs::proof::constant::read)",
                st.names[i]
            )),
            None => Outcome::Refuted(naming::structure_failure(sys, mode, t, at, &st, i)),
        }
    } else if trials.iter().any(|t| t.quadratic.0 != 0) {
        Outcome::Refuted("V is not the declared 1/2 nu^T P nu".into())
    } else {
        Outcome::Proved
    });
    proof
}

/// [`prove`] for each behavior, at the proof points `points` (one or more per behavior;
/// a behavior without one is not proved).
pub fn prove_all<S: Structured>(sys: &S, points: &[(S::Mode, f64, Vec<f64>)], seed: u64) -> Vec<CodeProof> {
    points
        .iter()
        .enumerate()
        .map(|(k, (mode, t, z))| prove(sys, mode, *t, z, seed_of(&[seed, k as u64])))
        .collect()
}

/// The structure of the behavior `mode` runs, derived from its code at the proof point
/// `(t, at)`, for a loop that declares none: coordinates named `names` (as many as
/// [`Structured::errors`] gives), `-K + S_0` the code's `nu'`-matrix at the state nearest
/// `at` with `nu = 0` (its negated diagonal `K`), `P` from the code's `V` along each
/// coordinate, every entry the simplest fraction within `1e-9` of what `f64` reads, and no
/// state-dependent coefficients; returned only once proved exactly through the code
/// ([`prove_against`]). `Err` says why there is none: the code's matrix depends on the state
/// (declare its coefficients `sigma`), or the candidate is not the code's.
pub fn derive_structure<S: Structured>(sys: &S, mode: &S::Mode, t: f64, at: &[f64], names: &[&str]) -> Result<ErrorStructure, String> {
    let st = derive::candidate(sys, mode, t, at, names)?;
    let proof = prove_against(sys, mode, t, at, seed_of(&[0x00de_717e, names.len() as u64]), &st);
    match proof.structure {
        Some(Outcome::Proved) => Ok(st),
        Some(Outcome::Refuted(why) | Outcome::NotProved(why)) => Err(format!("the derived structure is not the code's: {why}")),
        None => Err("not proved".into()),
    }
}
