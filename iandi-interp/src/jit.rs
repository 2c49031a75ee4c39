//! The tape compiled to machine code at run time with Cranelift.
//!
//! Each [`Tape`] operation becomes the same IEEE operation in Cranelift IR, in
//! the same order; values live in SSA registers (Cranelift allocates machine
//! registers), constants are immediates, and only the inputs are loaded from
//! memory and only the outputs stored. Semantics are the tape's
//! ([`crate::tape`]), which are the emitted Rust's:
//!
//! - `+ - * /`, negation, `abs` and `sqrt` are native instructions (IEEE
//!   correctly rounded, as Rust's);
//! - `powi`, `sign`, `min`, `max`, `sat` and `ite` are the rules of
//!   `iandi_expr::semantics`, written by that module's generic definitions on a
//!   [`Machine`] whose primitives are Cranelift's IEEE instructions (`fmul`,
//!   ordered `fcmp`, `select`, the sign bit by `bitcast`): branch-free selects,
//!   `powi` unrolled for its constant exponent;
//! - `exp ln sin cos tan atan asin acos tanh atan2 powf` are calls to
//!   `extern "C"` wrappers of the `f64` methods (registered as symbols with the
//!   JIT), so results are bit-identical with the compiled loop.
//!
//! A compiled function has the signature `(t: f64, x: *const f64, regs: *const
//! f64, out: *mut f64)`: each input register is read from `t`, from `x` (the
//! closed state) or from `regs` (the rest of the register file), as the caller's
//! [`Inputs`] says. [`Code`] owns the machine code and frees it when dropped.

use crate::tape::{Op, Reg, Tape, F1};
use cranelift_codegen::ir::condcodes::{FloatCC, IntCC};
use cranelift_codegen::ir::{
    types, AbiParam, FuncRef, InstBuilder, MemFlagsData, Signature, Value,
};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, FuncId, Linkage, Module};
use iandi_expr::semantics::{self, Machine};
use iandi_expr::Cmp;
use std::collections::HashMap;
use std::sync::Mutex;

/// Where an input register lives when a compiled function runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Src {
    /// The `t` argument.
    T,
    /// `x[i]`.
    X(usize),
    /// `regs[i]`.
    Regs(usize),
}

/// The inputs of a compiled function: where each input register is read from
/// (`None`: not an input; reading it before an operation writes it is an error).
pub type Inputs<'a> = &'a dyn Fn(Reg) -> Option<Src>;

/// Why a program was not compiled (the caller falls back to the tape).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("JIT: {0}")]
pub struct JitError(pub String);

fn err(e: impl std::fmt::Display) -> JitError {
    JitError(e.to_string())
}

/// One function to compile: operations (parts run in order) and the registers
/// stored to `out[0..]`.
pub struct Spec<'a> {
    pub ops: Vec<&'a [Op]>,
    pub outputs: &'a [Reg],
    pub inputs: Inputs<'a>,
}

/// A compiled function. Not `Clone`: it can only be called through the
/// [`Code`] that owns its memory.
#[derive(Debug)]
pub struct Function {
    /// The entry address (exposed provenance of the finalized code).
    addr: usize,
    n_x: usize,
    n_regs: usize,
    n_out: usize,
}

type Entry = unsafe extern "C" fn(f64, *const f64, *const f64, *mut f64);

impl Function {
    /// Runs the function: reads `t`, `x` and `regs`, writes `out[..outputs]`.
    /// Panics when a slice is shorter than the function reads or writes.
    #[inline]
    #[allow(unsafe_code)]
    pub fn call(&self, t: f64, x: &[f64], regs: &[f64], out: &mut [f64]) {
        assert!(
            x.len() >= self.n_x && regs.len() >= self.n_regs && out.len() >= self.n_out,
            "compiled function called with short slices"
        );
        // SAFETY: `addr` is the entry of a function that `compile` defined
        // with the signature `Entry` in the host's default calling convention
        // (the C one, which `extern "C"` names), finalized (executable) by
        // its JITModule. The function reads only `x[..n_x]` and
        // `regs[..n_regs]` and writes only `out[..n_out]` (the offsets
        // `compile` emitted; the lengths are checked above, and `out` is a
        // unique borrow so it overlaps neither input), calls only the
        // `extern "C"` wrappers of this module (which neither panic nor
        // unwind), and touches no other memory. The code stays mapped while
        // `self` is borrowed: a `Function` lives only inside a `Code`, whose
        // `Drop` is the only place the memory is freed.
        unsafe {
            let f = std::mem::transmute::<*const u8, Entry>(std::ptr::with_exposed_provenance(
                self.addr,
            ));
            f(t, x.as_ptr(), regs.as_ptr(), out.as_mut_ptr())
        }
    }

    /// Number of outputs written.
    pub fn n_out(&self) -> usize {
        self.n_out
    }
}

/// Machine code of one or more functions, freed on drop.
pub struct Code {
    module: Mutex<Option<JITModule>>,
    functions: Vec<Function>,
    /// Bytes of machine code.
    pub code_bytes: usize,
}

impl std::fmt::Debug for Code {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Code")
            .field("functions", &self.functions)
            .field("code_bytes", &self.code_bytes)
            .finish()
    }
}

impl Code {
    /// The `i`-th compiled function (in `compile`'s order).
    pub fn function(&self, i: usize) -> &Function {
        &self.functions[i]
    }
}

impl Drop for Code {
    #[allow(unsafe_code)]
    fn drop(&mut self) {
        let module = match self.module.get_mut() {
            Ok(m) => m.take(),
            Err(p) => p.into_inner().take(),
        };
        if let Some(m) = module {
            // SAFETY: the functions of this module are only reachable through
            // `self.functions` (a `Function` is neither `Clone` nor `Copy` and
            // is only handed out borrowed from its `Code`), which is being
            // dropped: none is running (a call borrows `self`) and none can be
            // called afterwards.
            unsafe { m.free_memory() }
        }
    }
}

// The wrappers the compiled code calls: the std `f64` methods the emitted Rust
// calls, so the results are bit-identical.
extern "C" fn w_exp(a: f64) -> f64 {
    a.exp()
}
extern "C" fn w_ln(a: f64) -> f64 {
    a.ln()
}
extern "C" fn w_sin(a: f64) -> f64 {
    a.sin()
}
extern "C" fn w_cos(a: f64) -> f64 {
    a.cos()
}
extern "C" fn w_tan(a: f64) -> f64 {
    a.tan()
}
extern "C" fn w_atan(a: f64) -> f64 {
    a.atan()
}
extern "C" fn w_asin(a: f64) -> f64 {
    a.asin()
}
extern "C" fn w_acos(a: f64) -> f64 {
    a.acos()
}
extern "C" fn w_tanh(a: f64) -> f64 {
    a.tanh()
}
extern "C" fn w_atan2(y: f64, x: f64) -> f64 {
    y.atan2(x)
}
extern "C" fn w_powf(a: f64, b: f64) -> f64 {
    a.powf(b)
}

/// The called functions: symbol name, address, arity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Lib {
    F1(F1),
    Atan2,
    Powf,
}

fn lib_symbol(l: Lib) -> (&'static str, *const u8, usize) {
    type U = extern "C" fn(f64) -> f64;
    type B = extern "C" fn(f64, f64) -> f64;
    let u = |f: U| f as *const u8;
    let b = |f: B| f as *const u8;
    match l {
        Lib::F1(F1::Exp) => ("iandi_exp", u(w_exp), 1),
        Lib::F1(F1::Ln) => ("iandi_ln", u(w_ln), 1),
        Lib::F1(F1::Sin) => ("iandi_sin", u(w_sin), 1),
        Lib::F1(F1::Cos) => ("iandi_cos", u(w_cos), 1),
        Lib::F1(F1::Tan) => ("iandi_tan", u(w_tan), 1),
        Lib::F1(F1::Atan) => ("iandi_atan", u(w_atan), 1),
        Lib::F1(F1::Asin) => ("iandi_asin", u(w_asin), 1),
        Lib::F1(F1::Acos) => ("iandi_acos", u(w_acos), 1),
        Lib::F1(F1::Tanh) => ("iandi_tanh", u(w_tanh), 1),
        // native instructions; never called
        Lib::F1(F1::Abs) | Lib::F1(F1::Sqrt) => unreachable!("abs and sqrt are native"),
        Lib::Atan2 => ("iandi_atan2", b(w_atan2), 2),
        Lib::Powf => ("iandi_powf", b(w_powf), 2),
    }
}

const LIBS: [Lib; 11] = [
    Lib::F1(F1::Exp),
    Lib::F1(F1::Ln),
    Lib::F1(F1::Sin),
    Lib::F1(F1::Cos),
    Lib::F1(F1::Tan),
    Lib::F1(F1::Atan),
    Lib::F1(F1::Asin),
    Lib::F1(F1::Acos),
    Lib::F1(F1::Tanh),
    Lib::Atan2,
    Lib::Powf,
];

/// Whether this host has a Cranelift backend.
pub fn host_supported() -> bool {
    cranelift_native::builder().is_ok()
}

fn new_module() -> Result<JITModule, JitError> {
    let mut flags = settings::builder();
    flags.set("opt_level", "speed").map_err(err)?;
    flags.set("is_pic", "false").map_err(err)?;
    flags.set("use_colocated_libcalls", "false").map_err(err)?;
    // The verifier checks Cranelift's own invariants; keep it in debug builds.
    let verify = if cfg!(debug_assertions) {
        "true"
    } else {
        "false"
    };
    flags.set("enable_verifier", verify).map_err(err)?;
    let isa = cranelift_native::builder()
        .map_err(err)?
        .finish(settings::Flags::new(flags))
        .map_err(err)?;
    let mut jb = JITBuilder::with_isa(isa, default_libcall_names());
    for l in LIBS {
        let (name, ptr, _) = lib_symbol(l);
        jb.symbol(name, ptr);
    }
    Ok(JITModule::new(jb))
}

/// Compiles every spec into one module; the functions come in order.
pub fn compile(specs: &[Spec<'_>], consts: &[(Reg, f64)]) -> Result<Code, JitError> {
    let mut module = new_module()?;
    let consts: HashMap<Reg, f64> = consts.iter().copied().collect();
    let ptr = module.target_config().pointer_type();
    let cc = module.isa().default_call_conv();
    let mut lib_ids: HashMap<Lib, FuncId> = HashMap::new();
    for l in LIBS {
        let (name, _, arity) = lib_symbol(l);
        let mut sig = Signature::new(cc);
        for _ in 0..arity {
            sig.params.push(AbiParam::new(types::F64));
        }
        sig.returns.push(AbiParam::new(types::F64));
        let id = module
            .declare_function(name, Linkage::Import, &sig)
            .map_err(err)?;
        lib_ids.insert(l, id);
    }
    let mut sig = Signature::new(cc);
    sig.params.push(AbiParam::new(types::F64));
    for _ in 0..3 {
        sig.params.push(AbiParam::new(ptr));
    }
    let mut ctx = module.make_context();
    let mut fbc = FunctionBuilderContext::new();
    let mut ids = Vec::with_capacity(specs.len());
    let mut sizes = Vec::with_capacity(specs.len());
    let mut code_bytes = 0;
    for (k, spec) in specs.iter().enumerate() {
        ctx.func.signature = sig.clone();
        let sizes_of = {
            let mut fb = FunctionBuilder::new(&mut ctx.func, &mut fbc);
            let mut e = Emitter {
                vals: HashMap::new(),
                consts: &consts,
                inputs: spec.inputs,
                libs: HashMap::new(),
                lib_ids: &lib_ids,
                n_x: 0,
                n_regs: 0,
                t: None,
                xp: None,
                rp: None,
            };
            let block = fb.create_block();
            fb.append_block_params_for_function_params(block);
            fb.switch_to_block(block);
            fb.seal_block(block);
            let params = fb.block_params(block).to_vec();
            e.t = Some(params[0]);
            e.xp = Some(params[1]);
            e.rp = Some(params[2]);
            let op_out = params[3];
            for part in &spec.ops {
                for op in part.iter() {
                    e.op(&mut fb, &mut module, *op)?;
                }
            }
            for (i, &o) in spec.outputs.iter().enumerate() {
                let v = e.get(&mut fb, o)?;
                fb.ins()
                    .store(MemFlagsData::trusted(), v, op_out, (8 * i) as i32);
            }
            fb.ins().return_(&[]);
            fb.finalize(module.target_config());
            (e.n_x, e.n_regs, spec.outputs.len())
        };
        let id = module
            .declare_function(&format!("iandi_fn{k}"), Linkage::Local, &sig)
            .map_err(err)?;
        module.define_function(id, &mut ctx).map_err(err)?;
        if let Some(c) = ctx.compiled_code() {
            code_bytes += c.code_buffer().len();
        }
        module.clear_context(&mut ctx);
        ids.push(id);
        sizes.push(sizes_of);
    }
    module.finalize_definitions().map_err(err)?;
    let functions = ids
        .iter()
        .zip(&sizes)
        .map(|(&id, &(n_x, n_regs, n_out))| Function {
            addr: module.get_finalized_function(id).expose_provenance(),
            n_x,
            n_regs,
            n_out,
        })
        .collect();
    Ok(Code {
        module: Mutex::new(Some(module)),
        functions,
        code_bytes,
    })
}

/// Compiles `tape` alone: input registers `0..inputs` are read from `regs`,
/// the `outputs` registers are stored to `out` (call with `t` = 0 and an empty
/// `x`). For tests and tools; the [`crate::Model`] lays out its own inputs.
pub fn compile_tape(tape: &Tape, inputs: usize, outputs: &[Reg]) -> Result<Code, JitError> {
    let src = move |r: Reg| ((r as usize) < inputs).then_some(Src::Regs(r as usize));
    compile(
        &[Spec {
            ops: vec![tape.ops()],
            outputs,
            inputs: &src,
        }],
        tape.consts(),
    )
}

struct Emitter<'a> {
    vals: HashMap<Reg, Value>,
    consts: &'a HashMap<Reg, f64>,
    inputs: Inputs<'a>,
    libs: HashMap<Lib, FuncRef>,
    lib_ids: &'a HashMap<Lib, FuncId>,
    n_x: usize,
    n_regs: usize,
    t: Option<Value>,
    xp: Option<Value>,
    rp: Option<Value>,
}

fn pvalue(v: Option<Value>) -> Result<Value, JitError> {
    v.ok_or_else(|| JitError("parameter missing".into()))
}

impl Emitter<'_> {
    /// The value of register `r`: written before, a constant or an input.
    fn get(&mut self, fb: &mut FunctionBuilder, r: Reg) -> Result<Value, JitError> {
        if let Some(&v) = self.vals.get(&r) {
            return Ok(v);
        }
        let v = if let Some(&c) = self.consts.get(&r) {
            fb.ins().f64const(c)
        } else {
            let load = |fb: &mut FunctionBuilder, p: Value, i: usize| {
                fb.ins().load(
                    types::F64,
                    MemFlagsData::trusted().with_readonly(),
                    p,
                    (8 * i) as i32,
                )
            };
            match (self.inputs)(r) {
                Some(Src::T) => pvalue(self.t)?,
                Some(Src::X(i)) => {
                    self.n_x = self.n_x.max(i + 1);
                    load(fb, pvalue(self.xp)?, i)
                }
                Some(Src::Regs(i)) => {
                    self.n_regs = self.n_regs.max(i + 1);
                    load(fb, pvalue(self.rp)?, i)
                }
                None => return Err(JitError(format!("register {r} read before it is written"))),
            }
        };
        self.vals.insert(r, v);
        Ok(v)
    }

    fn call(
        &mut self,
        fb: &mut FunctionBuilder,
        module: &mut JITModule,
        l: Lib,
        args: &[Value],
    ) -> Value {
        let fr = *self.libs.entry(l).or_insert_with(|| {
            let id = self.lib_ids[&l];
            module.declare_func_in_func(id, fb.func)
        });
        let inst = fb.ins().call(fr, args);
        fb.inst_results(inst)[0]
    }

    fn op(
        &mut self,
        fb: &mut FunctionBuilder,
        module: &mut JITModule,
        op: Op,
    ) -> Result<(), JitError> {
        let (d, v) = match op {
            Op::Copy(d, a) => (d, self.get(fb, a)?),
            Op::Add(d, a, b) => {
                let (a, b) = (self.get(fb, a)?, self.get(fb, b)?);
                (d, fb.ins().fadd(a, b))
            }
            Op::Sub(d, a, b) => {
                let (a, b) = (self.get(fb, a)?, self.get(fb, b)?);
                (d, fb.ins().fsub(a, b))
            }
            Op::Mul(d, a, b) => {
                let (a, b) = (self.get(fb, a)?, self.get(fb, b)?);
                (d, fb.ins().fmul(a, b))
            }
            // written only where `iandi_runtime::fma` fuses (a build with the
            // instruction, so the host has it): one rounding, as `mul_add`
            Op::Fma(d, a, b, c) => {
                let (a, b, c) = (self.get(fb, a)?, self.get(fb, b)?, self.get(fb, c)?);
                (d, fb.ins().fma(a, b, c))
            }
            Op::Div(d, a, b) => {
                let (a, b) = (self.get(fb, a)?, self.get(fb, b)?);
                (d, fb.ins().fdiv(a, b))
            }
            Op::Neg(d, a) => {
                let a = self.get(fb, a)?;
                (d, fb.ins().fneg(a))
            }
            Op::Square(d, a) => {
                let a = self.get(fb, a)?;
                (d, fb.ins().fmul(a, a))
            }
            Op::Powi(d, a, n) => {
                let a = self.get(fb, a)?;
                (d, semantics::powi(&mut Cl(fb), a, n))
            }
            Op::Powf(d, a, b) => {
                let (a, b) = (self.get(fb, a)?, self.get(fb, b)?);
                (d, self.call(fb, module, Lib::Powf, &[a, b]))
            }
            Op::Call(f, d, a) => {
                let a = self.get(fb, a)?;
                let v = match f {
                    F1::Abs => fb.ins().fabs(a),
                    F1::Sqrt => fb.ins().sqrt(a),
                    g => self.call(fb, module, Lib::F1(g), &[a]),
                };
                (d, v)
            }
            Op::Atan2(d, y, x) => {
                let (y, x) = (self.get(fb, y)?, self.get(fb, x)?);
                (d, self.call(fb, module, Lib::Atan2, &[y, x]))
            }
            Op::Min(d, a, b) => {
                let (a, b) = (self.get(fb, a)?, self.get(fb, b)?);
                (d, semantics::min(&mut Cl(fb), a, b))
            }
            Op::Max(d, a, b) => {
                let (a, b) = (self.get(fb, a)?, self.get(fb, b)?);
                (d, semantics::max(&mut Cl(fb), a, b))
            }
            Op::Sat(d, v, lo, hi) => {
                let (v, lo, hi) = (self.get(fb, v)?, self.get(fb, lo)?, self.get(fb, hi)?);
                (d, semantics::sat(&mut Cl(fb), v, lo, hi))
            }
            Op::Sign(d, a) => {
                let a = self.get(fb, a)?;
                (d, semantics::sign(&mut Cl(fb), a))
            }
            Op::Ite(c, d, a, b, th, el) => {
                let (a, b) = (self.get(fb, a)?, self.get(fb, b)?);
                let (th, el) = (self.get(fb, th)?, self.get(fb, el)?);
                (d, semantics::ite(&mut Cl(fb), c, a, b, th, el))
            }
        };
        self.vals.insert(d, v);
        Ok(())
    }
}

/// The rules of `iandi_expr::semantics` written as Cranelift instructions:
/// each primitive is the IEEE instruction of the same meaning.
struct Cl<'a, 'b>(&'a mut FunctionBuilder<'b>);

impl Machine for Cl<'_, '_> {
    type V = Value;
    type M = Value;
    fn lit(&mut self, v: f64) -> Value {
        self.0.ins().f64const(v)
    }
    fn mul(&mut self, a: Value, b: Value) -> Value {
        self.0.ins().fmul(a, b)
    }
    fn div(&mut self, a: Value, b: Value) -> Value {
        self.0.ins().fdiv(a, b)
    }
    fn cmp(&mut self, c: Cmp, a: Value, b: Value) -> Value {
        let cc = match c {
            Cmp::Lt => FloatCC::LessThan,
            Cmp::Le => FloatCC::LessThanOrEqual,
            Cmp::Gt => FloatCC::GreaterThan,
            Cmp::Ge => FloatCC::GreaterThanOrEqual,
        };
        self.0.ins().fcmp(cc, a, b)
    }
    fn eq(&mut self, a: Value, b: Value) -> Value {
        self.0.ins().fcmp(FloatCC::Equal, a, b)
    }
    fn is_nan(&mut self, a: Value) -> Value {
        self.0.ins().fcmp(FloatCC::Unordered, a, a)
    }
    fn sign_bit(&mut self, a: Value) -> Value {
        let bits = self.0.ins().bitcast(types::I64, MemFlagsData::new(), a);
        self.0.ins().icmp_imm_s(IntCC::SignedLessThan, bits, 0)
    }
    fn and(&mut self, a: Value, b: Value) -> Value {
        self.0.ins().band(a, b)
    }
    fn select(&mut self, m: Value, a: Value, b: Value) -> Value {
        self.0.ins().select(m, a, b)
    }
}
