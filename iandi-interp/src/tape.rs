//! A flat register tape: `iandi_expr::emit::Program`s compiled to three-address
//! operations over one `f64` register file.
//!
//! Every operation evaluates what the emitted Rust evaluates, in the same
//! order (`iandi-expr/src/emit/lower.rs`): sums and products fold from the
//! left, `(n1·n2)/(d1·d2)`, an empty numerator is `1.0`; `powi`, `sign`,
//! `min`, `max`, `sat` and `ite` are the rules of `iandi_expr::semantics`,
//! called, not restated. Both branches of an `ite` are computed (they have no
//! side effects) and one is selected.

use iandi_expr::emit::{binding_latency, fma_split, FmaSplit, IrExpr, Program};
use iandi_expr::semantics::scalar as rule;
use iandi_expr::{Cmp, Func, Num};
use iandi_runtime::{fma, FMA_FUSED as FUSED};
use std::collections::HashMap;

/// A register index.
pub type Reg = u32;

/// A one-argument `f64` method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum F1 {
    Abs,
    Sqrt,
    Exp,
    Ln,
    Sin,
    Cos,
    Tan,
    Atan,
    Asin,
    Acos,
    Tanh,
}

/// One operation: the destination register first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    Copy(Reg, Reg),
    Add(Reg, Reg, Reg),
    Sub(Reg, Reg, Reg),
    Mul(Reg, Reg, Reg),
    /// `d = fma(a, b, c)` = `a·b + c` as [`iandi_runtime::fma`] computes it:
    /// one rounding where the build has the instruction. Only written where
    /// the emitted code fuses ([`iandi_runtime::FMA_FUSED`]).
    Fma(Reg, Reg, Reg, Reg),
    Div(Reg, Reg, Reg),
    Neg(Reg, Reg),
    Square(Reg, Reg),
    Powi(Reg, Reg, i32),
    Powf(Reg, Reg, Reg),
    Call(F1, Reg, Reg),
    Atan2(Reg, Reg, Reg),
    Min(Reg, Reg, Reg),
    Max(Reg, Reg, Reg),
    Sat(Reg, Reg, Reg, Reg),
    Sign(Reg, Reg),
    /// `d = if a cmp b { th } else { el }`.
    Ite(Cmp, Reg, Reg, Reg, Reg, Reg),
}

/// What went wrong compiling a program (an internal error of the layout).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TapeError {
    /// A symbol the layout does not bind.
    #[error("the closed loop reads `{0}`, which the run-time layout does not bind")]
    Unbound(String),
    /// A binding read before it is defined.
    #[error("binding __t{0} read before it is defined")]
    Tmp(usize),
}

/// Builds a tape: a register file whose first registers the caller lays out
/// (inputs), then constants and temporaries, and the operations.
#[derive(Debug, Clone)]
pub struct Builder {
    n_regs: u32,
    consts: Vec<(Reg, f64)>,
    const_of: HashMap<u64, Reg>,
    ops: Vec<Op>,
    /// Readiness of the current program's bindings, as the fused lowering
    /// of the emitter tracks it (to fuse the same sums the same way).
    depth: Vec<u32>,
}

impl Builder {
    /// A builder whose registers `0..inputs` are the caller's.
    pub fn new(inputs: usize) -> Builder {
        Builder {
            n_regs: inputs as u32,
            consts: Vec::new(),
            const_of: HashMap::new(),
            ops: Vec::new(),
            depth: Vec::new(),
        }
    }

    /// A fresh register.
    pub fn reg(&mut self) -> Reg {
        let r = self.n_regs;
        self.n_regs += 1;
        r
    }

    /// The register holding the constant `v` (one per distinct bit pattern).
    pub fn constant(&mut self, v: f64) -> Reg {
        if let Some(&r) = self.const_of.get(&v.to_bits()) {
            return r;
        }
        let r = self.reg();
        self.consts.push((r, v));
        self.const_of.insert(v.to_bits(), r);
        r
    }

    /// Appends `op`.
    pub fn push(&mut self, op: Op) {
        self.ops.push(op);
    }

    /// Compiles `p`: symbols through `sym`; returns the output registers.
    pub fn program(
        &mut self,
        p: &Program,
        sym: &mut dyn FnMut(&str) -> Option<Reg>,
    ) -> Result<Vec<Reg>, TapeError> {
        let mut tmps: HashMap<usize, Reg> = HashMap::new();
        self.depth.clear();
        for (k, v) in &p.assigns {
            let r = self.expr(v, &tmps, sym)?;
            tmps.insert(*k, r);
            if FUSED {
                // the readiness the emitter's fused lowering tracks, in the same order
                let d = binding_latency(v, &self.depth);
                if self.depth.len() < k + 1 {
                    self.depth.resize(k + 1, 0);
                }
                self.depth[*k] = d;
            }
        }
        p.outputs.iter().map(|o| self.expr(o, &tmps, sym)).collect()
    }

    fn bin(&mut self, f: fn(Reg, Reg, Reg) -> Op, a: Reg, b: Reg) -> Reg {
        let d = self.reg();
        self.push(f(d, a, b));
        d
    }

    fn un(&mut self, f: fn(Reg, Reg) -> Op, a: Reg) -> Reg {
        let d = self.reg();
        self.push(f(d, a));
        d
    }

    /// A two-term sum the emitter writes as `fma(±a, b, ±c)`, the same way
    /// (negation is exact, so the operands are bit for bit the emitted ones).
    fn fused_sum(
        &mut self,
        f: FmaSplit<'_>,
        tmps: &HashMap<usize, Reg>,
        sym: &mut dyn FnMut(&str) -> Option<Reg>,
    ) -> Result<Reg, TapeError> {
        let mut a = self.expr(f.a, tmps, sym)?;
        if f.neg_product {
            a = self.un(Op::Neg, a);
        }
        let b = self.expr(f.b, tmps, sym)?;
        let mut c = self.expr(f.c, tmps, sym)?;
        if f.neg_c {
            c = self.un(Op::Neg, c);
        }
        let d = self.reg();
        self.push(Op::Fma(d, a, b, c));
        Ok(d)
    }

    fn fold_mul(
        &mut self,
        items: &[IrExpr],
        tmps: &HashMap<usize, Reg>,
        sym: &mut dyn FnMut(&str) -> Option<Reg>,
    ) -> Result<Reg, TapeError> {
        let mut it = items.iter();
        let Some(first) = it.next() else {
            return Ok(self.constant(1.0));
        };
        let mut acc = self.expr(first, tmps, sym)?;
        for x in it {
            let r = self.expr(x, tmps, sym)?;
            acc = self.bin(Op::Mul, acc, r);
        }
        Ok(acc)
    }

    fn expr(
        &mut self,
        e: &IrExpr,
        tmps: &HashMap<usize, Reg>,
        sym: &mut dyn FnMut(&str) -> Option<Reg>,
    ) -> Result<Reg, TapeError> {
        Ok(match e {
            IrExpr::Lit(n) => {
                let v = lit_value(*n);
                self.constant(v)
            }
            IrExpr::Sym(s) => sym(s).ok_or_else(|| TapeError::Unbound(s.clone()))?,
            IrExpr::Tmp(k) => *tmps.get(k).ok_or(TapeError::Tmp(*k))?,
            IrExpr::Neg(a) => {
                let a = self.expr(a, tmps, sym)?;
                self.un(Op::Neg, a)
            }
            IrExpr::Sum(parts) => {
                let split = if FUSED {
                    fma_split(parts, &self.depth)
                } else {
                    None
                };
                if let Some(f) = split {
                    return self.fused_sum(f, tmps, sym);
                }
                let mut acc: Option<Reg> = None;
                for (neg, p) in parts {
                    let r = self.expr(p, tmps, sym)?;
                    acc = Some(match (acc, neg) {
                        (None, false) => r,
                        (None, true) => self.un(Op::Neg, r),
                        (Some(a), false) => self.bin(Op::Add, a, r),
                        (Some(a), true) => self.bin(Op::Sub, a, r),
                    });
                }
                match acc {
                    Some(a) => a,
                    None => self.constant(0.0),
                }
            }
            IrExpr::Prod(num, den) => {
                let n = self.fold_mul(num, tmps, sym)?;
                if den.is_empty() {
                    n
                } else {
                    let d = self.fold_mul(den, tmps, sym)?;
                    self.bin(Op::Div, n, d)
                }
            }
            IrExpr::Powi(b, k) => {
                let b = self.expr(b, tmps, sym)?;
                let d = self.reg();
                self.push(if *k == 2 {
                    Op::Square(d, b)
                } else {
                    Op::Powi(d, b, *k)
                });
                d
            }
            IrExpr::Sqrt(b) => {
                let b = self.expr(b, tmps, sym)?;
                let d = self.reg();
                self.push(Op::Call(F1::Sqrt, d, b));
                d
            }
            IrExpr::Powf(b, x) => {
                let b = self.expr(b, tmps, sym)?;
                let x = self.expr(x, tmps, sym)?;
                self.bin(Op::Powf, b, x)
            }
            IrExpr::Call(f, args) => {
                let mut a = Vec::with_capacity(args.len());
                for x in args {
                    a.push(self.expr(x, tmps, sym)?);
                }
                let d = self.reg();
                let f1 = |g: F1| Op::Call(g, d, a[0]);
                let op = match f {
                    Func::Abs => f1(F1::Abs),
                    Func::Sqrt => f1(F1::Sqrt),
                    Func::Exp => f1(F1::Exp),
                    Func::Ln => f1(F1::Ln),
                    Func::Sin => f1(F1::Sin),
                    Func::Cos => f1(F1::Cos),
                    Func::Tan => f1(F1::Tan),
                    Func::Atan => f1(F1::Atan),
                    Func::Asin => f1(F1::Asin),
                    Func::Acos => f1(F1::Acos),
                    Func::Tanh => f1(F1::Tanh),
                    Func::Sign => Op::Sign(d, a[0]),
                    Func::Atan2 => Op::Atan2(d, a[0], a[1]),
                    Func::Min => Op::Min(d, a[0], a[1]),
                    Func::Max => Op::Max(d, a[0], a[1]),
                    Func::Sat => Op::Sat(d, a[0], a[1], a[2]),
                    Func::Ite(c) => Op::Ite(*c, d, a[0], a[1], a[2], a[3]),
                };
                self.push(op);
                d
            }
        })
    }

    /// Takes the operations pushed so far (one part of a tape; registers and
    /// constants stay shared).
    pub fn cut(&mut self) -> Vec<Op> {
        std::mem::take(&mut self.ops)
    }

    /// The register file template (constants loaded) and one tape per part,
    /// each over the whole file.
    pub fn finish_parts(self, parts: Vec<Vec<Op>>) -> (Vec<f64>, Vec<Tape>) {
        let n_regs = self.n_regs as usize;
        let mut template = vec![0.0; n_regs];
        for &(k, v) in &self.consts {
            template[k as usize] = v;
        }
        let tapes = parts
            .into_iter()
            .map(|ops| Tape {
                n_regs,
                consts: self.consts.clone(),
                ops,
            })
            .collect();
        (template, tapes)
    }

    /// The finished tape.
    pub fn finish(self) -> Tape {
        Tape {
            n_regs: self.n_regs as usize,
            consts: self.consts,
            ops: self.ops,
        }
    }
}

/// The value the emitted literal denotes: `p.0_f64 / q.0_f64` for a rational.
fn lit_value(n: Num) -> f64 {
    match n {
        Num::Float(f) => f,
        Num::Rat(r) => {
            let p = r.numer().unsigned_abs() as f64;
            let v = if r.is_integer() {
                p
            } else {
                p / (r.denom() as f64)
            };
            if r.is_negative() {
                -v
            } else {
                v
            }
        }
    }
}

/// A compiled tape: its register count, the constants to load once, the operations.
#[derive(Debug, Clone)]
pub struct Tape {
    n_regs: usize,
    consts: Vec<(Reg, f64)>,
    ops: Vec<Op>,
}

impl Tape {
    /// Number of registers.
    pub fn n_regs(&self) -> usize {
        self.n_regs
    }

    /// Number of operations.
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// Whether there are no operations.
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// The operations, in order.
    pub fn ops(&self) -> &[Op] {
        &self.ops
    }

    /// The constant registers and their values.
    pub fn consts(&self) -> &[(Reg, f64)] {
        &self.consts
    }

    /// A register file with the constants loaded (inputs zero).
    pub fn registers(&self) -> Vec<f64> {
        let mut r = vec![0.0; self.n_regs];
        for &(k, v) in &self.consts {
            r[k as usize] = v;
        }
        r
    }

    /// Runs every operation on `r` (a file from [`Tape::registers`]).
    #[inline]
    pub fn run(&self, r: &mut [f64]) {
        let r = &mut r[..self.n_regs];
        for op in &self.ops {
            match *op {
                Op::Copy(d, a) => r[d as usize] = r[a as usize],
                Op::Add(d, a, b) => r[d as usize] = r[a as usize] + r[b as usize],
                Op::Sub(d, a, b) => r[d as usize] = r[a as usize] - r[b as usize],
                Op::Mul(d, a, b) => r[d as usize] = r[a as usize] * r[b as usize],
                Op::Fma(d, a, b, c) => {
                    r[d as usize] = fma(r[a as usize], r[b as usize], r[c as usize]);
                }
                Op::Div(d, a, b) => r[d as usize] = r[a as usize] / r[b as usize],
                Op::Neg(d, a) => r[d as usize] = -r[a as usize],
                Op::Square(d, a) => {
                    let v = r[a as usize];
                    r[d as usize] = v * v;
                }
                Op::Powi(d, a, n) => r[d as usize] = rule::powi(r[a as usize], n),
                Op::Powf(d, a, b) => r[d as usize] = r[a as usize].powf(r[b as usize]),
                Op::Call(f, d, a) => {
                    let v = r[a as usize];
                    r[d as usize] = match f {
                        F1::Abs => v.abs(),
                        F1::Sqrt => v.sqrt(),
                        F1::Exp => v.exp(),
                        F1::Ln => v.ln(),
                        F1::Sin => v.sin(),
                        F1::Cos => v.cos(),
                        F1::Tan => v.tan(),
                        F1::Atan => v.atan(),
                        F1::Asin => v.asin(),
                        F1::Acos => v.acos(),
                        F1::Tanh => v.tanh(),
                    };
                }
                Op::Atan2(d, y, x) => r[d as usize] = r[y as usize].atan2(r[x as usize]),
                Op::Min(d, a, b) => r[d as usize] = rule::min(r[a as usize], r[b as usize]),
                Op::Max(d, a, b) => r[d as usize] = rule::max(r[a as usize], r[b as usize]),
                Op::Sat(d, v, lo, hi) => {
                    r[d as usize] = rule::sat(r[v as usize], r[lo as usize], r[hi as usize]);
                }
                Op::Sign(d, a) => r[d as usize] = rule::sign(r[a as usize]),
                Op::Ite(c, d, a, b, th, el) => {
                    let (x, y) = (r[a as usize], r[b as usize]);
                    r[d as usize] = rule::ite(c, x, y, r[th as usize], r[el as usize]);
                }
            }
        }
    }
}
