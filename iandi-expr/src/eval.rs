//! Numeric evaluation (the interpreter the emitted code is checked against).

use crate::arena::Ctx;
use crate::arena::FxMap;
use crate::error::ExprError;
use crate::node::{Func, Id, Node};
use crate::num::Rational;
use crate::semantics;

/// `v^r` with the same operation choice as the emitted Rust: `powi` for
/// integer exponents, `sqrt` for `1/2`, `powf` otherwise.
pub(crate) fn pow_f64(v: f64, r: Rational) -> f64 {
    match r.as_integer() {
        Some(k) if (i32::MIN as i64..=i32::MAX as i64).contains(&k) => {
            semantics::scalar::powi(v, k as i32)
        }
        _ if r == Rational::HALF => v.sqrt(),
        _ => v.powf(r.to_f64()),
    }
}

/// Apply a function to float arguments, as [`crate::semantics`] defines it.
pub fn apply_f64(f: Func, a: &[f64]) -> f64 {
    semantics::apply(f, a)
}

impl Ctx {
    /// Evaluate `e`, looking symbols up with `env`; `Err(UnboundSymbol)` names
    /// the first symbol `env` does not know. Shared subexpressions are
    /// evaluated once.
    pub fn eval(&self, e: Id, env: &dyn Fn(&str) -> Option<f64>) -> Result<f64, ExprError> {
        let mut memo = FxMap::default();
        self.eval_rec(e, env, &mut memo)
    }

    /// Evaluate several expressions with one shared memo.
    pub fn eval_many(
        &self,
        es: &[Id],
        env: &dyn Fn(&str) -> Option<f64>,
    ) -> Result<Vec<f64>, ExprError> {
        let mut memo = FxMap::default();
        es.iter()
            .map(|&e| self.eval_rec(e, env, &mut memo))
            .collect()
    }

    fn eval_rec(
        &self,
        e: Id,
        env: &dyn Fn(&str) -> Option<f64>,
        memo: &mut FxMap<Id, f64>,
    ) -> Result<f64, ExprError> {
        if let Some(&v) = memo.get(&e) {
            return Ok(v);
        }
        let v = match self.node(e) {
            Node::Num(n) => n.to_f64(),
            Node::Sym(s) => env(s).ok_or_else(|| ExprError::UnboundSymbol {
                name: s.to_string(),
            })?,
            Node::Add { constant, terms } => {
                let mut acc = constant.to_f64();
                for &(t, c) in terms {
                    acc += c.to_f64() * self.eval_rec(t, env, memo)?;
                }
                acc
            }
            Node::Mul { coeff, factors } => {
                let mut acc = coeff.to_f64();
                for &(b, r) in factors {
                    acc *= pow_f64(self.eval_rec(b, env, memo)?, r);
                }
                acc
            }
            Node::Pow { base, exp } => {
                let b = self.eval_rec(*base, env, memo)?;
                let x = self.eval_rec(*exp, env, memo)?;
                b.powf(x)
            }
            Node::Func { func, args } => {
                let mut vals = [0.0f64; 4];
                for (i, &a) in args.iter().enumerate() {
                    vals[i] = self.eval_rec(a, env, memo)?;
                }
                apply_f64(*func, &vals[..args.len()])
            }
        };
        memo.insert(e, v);
        Ok(v)
    }
}
