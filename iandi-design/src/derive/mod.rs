//! The I&I construction (`docs/theory.md`, "1 The construction" and "2 The
//! update law and ż") on `iandi-expr`.
//!
//! Laws are built over *atomic* estimate symbols `E_i = est(θ)_i` (printed
//! `theta_est_0`, ...); the map `E_i = θ̂_i + β_i(y, r)` is kept separately
//! (`beta`). With θ = [unknowns..., unmeasured states...] (dimension Q):
//!
//! ```text
//! w   = g(E)|nom − ∂β/∂y · f_y(y, u, E)|nom − ∂β/∂r · ṙ
//! ż   = w − g(θ) + ∂β/∂y · f_y(y, u, θ) + ∂β/∂r · ṙ,      θ = E − z, uncertain kept
//! der(e) = ∂e/∂y · f_y(y,u,E)|nom + ∂e/∂E · Ė + ∂e/∂r · ṙ,  Ė = w + ∂β/∂y f_y|nom + ∂β/∂r ṙ
//! diff(e, x) = ∂e/∂x + ∂e/∂E · ∂β/∂x                     (total partial through est)
//! ```
//!
//! `g` is the plant equation of an unmeasured state (0 for a constant parameter).
//!
//! The stages (`laws.rs`) hand their results on as values (`stages.rs`):
//! naming → plant → β and ∂β/∂y → w and Ė → manifolds → control
//! (`control.rs`, `solving.rs`) → outputs → ż → the derivation record
//! (`record.rs`, forms chosen in `forms.rs`) → the checks (`checks.rs`,
//! sampling in `numeric.rs`, verdicts in `verdict.rs`) → the closed-loop
//! candidates (`closed.rs`). Lowering (`lower.rs`) and naming (`symbols.rs`)
//! serve every stage; `integrability.rs` builds the `potential(..)` β and the
//! record's `integrability[i]` lines.

use crate::ast::*;
use crate::naming::{elem_name, ref_level_name};
use crate::validate::{Kind, Resolved};
use iandi_expr::{Cmp, Ctx, Id};
use std::collections::BTreeMap;

mod checks;
mod closed;
mod control;
mod forms;
mod integrability;
mod laws;
#[allow(clippy::needless_range_loop)] // the matrix product of `binop`
mod lower;
mod numeric;
mod record;
#[allow(clippy::needless_range_loop)] // index loops over F, Φ and Δ together
mod scaling;
mod sign;
mod solving;
mod stages;
mod symbols;
mod target;
pub mod verdict;

pub use target::TargetReport;
pub use verdict::{Invariance, Structure};

/// A shaped value of expression ids.
#[derive(Clone, Debug)]
pub enum Val {
    S(Id),
    V(Vec<Id>),
    M(Vec<Vec<Id>>),
}

impl Val {
    pub fn flat(&self) -> Vec<Id> {
        match self {
            Val::S(a) => vec![*a],
            Val::V(v) => v.clone(),
            Val::M(m) => m.iter().flatten().copied().collect(),
        }
    }
}

/// One plant state element.
#[derive(Clone, Debug)]
pub struct StateSym {
    pub sym: String,
    pub measured: bool,
    pub decl: String,
    pub elem: usize,
}

/// One estimated element (θ_i, E_i, z_i).
#[derive(Clone, Debug)]
pub struct EstSym {
    pub group: String,
    pub elem: usize,
    pub theta: String,
    pub est: String,
    pub hat: String,
    pub z: String,
    /// Index into the state vector when this is an unmeasured state.
    pub state_index: Option<usize>,
}

#[derive(Clone, Debug)]
pub struct RefSym {
    pub name: String,
    pub elem: usize,
    pub level: usize,
    pub order: usize,
    pub sym: String,
}

/// Symbol naming of a design.
#[derive(Clone, Debug, Default)]
pub struct Names {
    pub states: Vec<StateSym>,
    pub inputs: Vec<String>,
    pub est: Vec<EstSym>,
    /// (true symbol, nominal symbol)
    pub uncertain: Vec<(String, String)>,
    pub refs: Vec<RefSym>,
    pub knowns: Vec<String>,
    pub gains: Vec<String>,
    /// Indices into `states` of the controller states a `scaled(..)` β adds
    /// (filter copies, then the log scale; empty otherwise): measured states
    /// whose equations read the estimates (`derive/scaling.rs`).
    pub controller_states: Vec<usize>,
}

impl Names {
    pub fn measured(&self) -> impl Iterator<Item = (usize, &StateSym)> {
        self.states.iter().filter(|s| s.measured).enumerate()
    }
}

/// One entry of the derivation record.
#[derive(Clone, Debug)]
pub struct Law {
    pub name: String,
    pub what: String,
    pub id: Id,
}

/// A field of the generated struct: a known constant, a gain or the nominal
/// value of an uncertain constant, with its default.
#[derive(Clone, Debug)]
pub struct Parameter {
    pub name: String,
    pub role: Role,
    /// The declared default, folded (`1.0 / 15.0`); NaN if it is not a constant.
    pub default: f64,
    /// Where the name is declared (the field's span).
    pub span: proc_macro2::Span,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Role {
    Known,
    Gain,
    /// The nominal value of the uncertain constant named here.
    Nominal {
        of: String,
    },
}

/// One form of the update law for the closed loop: the same values as `w`
/// (the control law, bounds included, in place of the inputs), up to rounding.
#[derive(Clone, Debug)]
pub struct UpdateForm {
    /// w_i, reading the inputs (defined as the control law) and the `lets`.
    pub w: Vec<Id>,
    /// `let` entries this form reads as atoms, `(name, value)`.
    pub lets: Vec<(String, Id)>,
}

/// Everything derived from a design: the laws the emitter prints, the
/// derivation record and the verdicts of the checks.
pub struct Derived {
    pub cx: Ctx,
    pub names: Names,
    /// Known constants, gains, nominals: the fields of the generated struct.
    pub parameters: Vec<Parameter>,
    /// f(x, u, θ, uncertain, r): N entries, unmeasured states are their symbols.
    pub plant: Vec<Id>,
    /// β_i(y, r): Q entries.
    pub beta: Vec<Id>,
    /// ∂β_i/∂y_j.
    pub dbeta_dy: Vec<Vec<Id>>,
    /// w_i(y, E, u, r).
    pub w: Vec<Id>,
    /// ż_i(y, E, z, u, uncertain, r), each entry with the factors common to
    /// its terms pulled out ([`iandi_expr::Ctx::factor_terms`]; the record
    /// shows the shortest form).
    pub zdot: Vec<Id>,
    /// Control law u_j(y, E, r), bounds applied.
    pub control: Vec<Id>,
    /// Input bounds (lo, hi) per input element, expressions of constants.
    pub bounds: Vec<Option<(Id, Id)>>,
    /// Manifolds (flattened entries).
    pub manifolds: Vec<(String, Vec<Id>)>,
    pub outputs: Vec<(String, Vec<Id>)>,
    /// The update law in the closed loop: `w` as written first, then (where w
    /// reads the inputs) the control law substituted and simplified, plain and
    /// with the `let` entries as atoms. The emitter keeps the cheapest.
    pub closed_update: Vec<UpdateForm>,
    /// The derivation record, in report order.
    pub laws: Vec<Law>,
    pub symbols: Vec<(String, String)>,
    pub invariance: Invariance,
    pub structure: Structure,
    /// The target form's π, c, φ and verdicts (`None` without a `target`).
    pub target: Option<TargetReport>,
}

#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Debug)]
enum Mode {
    /// True plant: unknowns, unmeasured states, uncertain constants as themselves.
    Plant,
    /// Controller: est(·) atoms, nominals.
    Law,
}

struct Eng<'a> {
    d: &'a Design,
    c: &'a Resolved,
    cx: Ctx,
    names: Names,
    syms: BTreeMap<String, Id>,
    let_cache: BTreeMap<(String, Mode), Val>,
    /// `let` names bound to atoms while integrating w.r.t. them (bypasses the cache).
    let_override: BTreeMap<String, Val>,
    /// The body of every `let` and manifold by name (lowering looks them up).
    definitions: BTreeMap<&'a str, &'a Expr>,
    /// (symbol id, next-level symbol id or None)
    ref_next: Vec<(Id, Option<Id>)>,
    measured_ids: Vec<Id>,
    est_ids: Vec<Id>,
    theta_ids: Vec<Id>,
    z_ids: Vec<Id>,
    input_ids: Vec<Id>,
    // What lowering's `der()` and `diff()` read, installed by `run` as the
    // stages derive it (empty / `None` before: β and w cannot use them).
    /// f_y as the controller sees it (the plant stage).
    fy_est: Vec<Id>,
    /// ∂β_i/∂y_j (the β stage).
    dbeta: Vec<Vec<Id>>,
    /// Ė as the controller computes it (the update stage).
    edot: Option<Vec<Id>>,
    /// The target's manifold coordinate ζ = φ(x, θ_est), read by `name_val`.
    target_defs: BTreeMap<String, Val>,
    /// The target control c(ξ(x), θ_est) per input element.
    target_control: Option<Vec<Id>>,
    target_report: Option<TargetReport>,
    /// `potential(..)` β: the group being lowered, the rows verified.
    integ: integrability::Integ,
    /// The `scaled(..)` β, its filter states and record lines.
    scaled: Option<scaling::ScaledBeta>,
    /// The readable forms found so far (the record's, reused by the
    /// closed-loop candidates).
    forms: forms::FormMemo,
    /// Threads the record's readable forms may use (1: this one only).
    threads: usize,
    errors: Vec<syn::Error>,
}

pub fn derive(d: &Design, c: &Resolved) -> Result<Derived, Vec<syn::Error>> {
    derive_with(d, c, 1)
}

/// [`derive`], letting the record's readable forms (most of a large design's
/// derivation) use up to `threads` threads. The laws, the record and every
/// text are the same for any `threads`; only the context's node numbering
/// differs. `design!` derives on one thread (it runs inside rustc, beside
/// cargo's other jobs); `iandi derive` uses the machine's cores.
pub fn derive_with(d: &Design, c: &Resolved, threads: usize) -> Result<Derived, Vec<syn::Error>> {
    let mut e = Eng::new(d, c);
    e.threads = threads.max(1);
    let r = e.run();
    match r {
        Some(derived) if e.errors.is_empty() => {
            // The last guard: no law holds a constant that overflowed f64
            // (an expansion's coefficients, a power of a folded `let`).
            // One walk over the record's DAG; the laws one by one only to
            // name the one that holds it.
            let roots: Vec<Id> = derived.laws.iter().map(|l| l.id).collect();
            let bad = derived.cx.non_finite(&roots).is_some();
            for l in derived.laws.iter().filter(|_| bad) {
                if let Some(n) = derived.cx.non_finite(&[l.id]) {
                    let mut at = derived.cx.to_text(n);
                    if at.chars().count() > 120 {
                        at = at.chars().take(117).collect::<String>() + "...";
                    }
                    return Err(vec![syn::Error::new(
                        proc_macro2::Span::call_site(),
                        format!(
                            "the law `{}` holds a constant that is not finite (in `{}`): its constants (or the coefficients of an expansion) overflow f64; write it with smaller powers, or as a power of an affine form, which stays factored",
                            l.name, at
                        ),
                    )]);
                }
            }
            Ok(derived)
        }
        _ => {
            if e.errors.is_empty() {
                e.errors.push(syn::Error::new(
                    proc_macro2::Span::call_site(),
                    "design! could not derive the laws (internal error)",
                ));
            }
            Err(e.errors)
        }
    }
}

impl<'a> Eng<'a> {
    pub(super) fn new(d: &'a Design, c: &'a Resolved) -> Eng<'a> {
        Eng {
            d,
            c,
            cx: Ctx::new(),
            names: Names::default(),
            syms: BTreeMap::new(),
            let_cache: BTreeMap::new(),
            let_override: BTreeMap::new(),
            definitions: d
                .lets
                .iter()
                .chain(&d.manifolds)
                .rev()
                .map(|l| (l.name.as_str(), &l.value))
                .collect(),
            ref_next: Vec::new(),
            measured_ids: Vec::new(),
            est_ids: Vec::new(),
            theta_ids: Vec::new(),
            z_ids: Vec::new(),
            input_ids: Vec::new(),
            fy_est: Vec::new(),
            dbeta: Vec::new(),
            edot: None,
            target_defs: BTreeMap::new(),
            target_control: None,
            target_report: None,
            integ: Default::default(),
            scaled: None,
            forms: Default::default(),
            threads: 1,
            errors: Vec::new(),
        }
    }

    pub(super) fn sym(&mut self, name: &str) -> Id {
        if let Some(id) = self.syms.get(name) {
            return *id;
        }
        let id = self.cx.sym(name);
        self.syms.insert(name.to_string(), id);
        id
    }

    pub(super) fn err(&mut self, sp: Sp, msg: impl std::fmt::Display) {
        self.errors.push(sp.error(msg));
    }
}
