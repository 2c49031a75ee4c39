//! Conformance: every evaluator and printer of the code IR computes what
//! `iandi_expr::semantics` defines, bit for bit, at the edges.
//!
//! The rows are every operation of the IR (sums and products in their fold
//! order, the integer powers, every function, `sign`/`min`/`max`/`sat`/`ite`
//! with all four comparisons), the compositions whose edges once disagreed
//! between back-ends, and a fixed batch of random programs. The points are
//! every pair of the edge values (NaN, ±∞, ±0, subnormals, ±1e308, the
//! smallest normal, ordinary numbers) in the first two arguments, with the
//! others drawn from the same list.
//!
//! The back-ends, each against the reference evaluator
//! ([`iandi_expr::semantics::run_program`]):
//!
//! * the tape and its JIT (in process);
//! * the Rust that `design!` emits, in `f64` and on four lanes — the text of
//!   `tests/conformance/generated.rs`, which [`generated_rust_is_the_lowering`]
//!   checks is exactly what the emitter writes today (`IANDI_BLESS=1`
//!   rewrites it), so the compiled functions are the compiled `design!` code;
//! * the C printer, compiled by gcc (`-std=c99 -O2`), in `double` and in
//!   `float` (against the reference in `f32`);
//! * the `no_std` Rust printer, compiled by rustc, with a `libm` module that
//!   forwards to the platform's math library (the suite checks the printed
//!   rules, not a particular `libm`'s rounding of `sin`).
//!
//! A back-end joins by one line in [`F64_BACKENDS`] or [`F32_BACKENDS`].
//!
//! Where the build fuses multiply-adds (`iandi_runtime::FMA_FUSED`), the rows
//! whose lowering fuses a sum are compared among the back-ends that fuse (the
//! tape, the JIT, the emitted Rust) only.

use iandi_expr::emit::c::{self, Dialect, Lang, Precision};
use iandi_expr::emit::{lower_program_fma, lower_program_lanes, optimize, program, Program};
use iandi_expr::semantics::{run_program_with, Rule};
use iandi_expr::Ctx;
use iandi_interp::jit::compile_tape;
use iandi_interp::tape::{Builder, Reg};
use iandi_runtime::{Lanes, FMA_FUSED};
use proc_macro2::TokenStream;
use proptest::prelude::*;
use quote::{format_ident, quote};
use std::path::{Path, PathBuf};
use std::process::Command;

#[allow(
    unused_variables,
    unused_parens,
    invalid_nan_comparisons,
    clippy::all,
    clippy::pedantic
)]
mod generated {
    include!("conformance/generated.rs");
}

/// The argument names of every row.
const ARGS: [&str; 4] = ["a", "b", "c", "d"];

/// Every operation of the IR, and the compositions whose edges once differed
/// between back-ends.
const OPERATIONS: &[&str] = &[
    // sums and products, in their fold order
    "a + b",
    "a - b",
    "a + b - c + d",
    "-a",
    "a * b",
    "a / b",
    "a * b * c / d",
    "a * b / (c * d)",
    "a * b + c",
    "c - a * b",
    "1 / 3 * a",
    "0.1 + a",
    // integer powers
    "a^0",
    "a^1",
    "a^2",
    "a^3",
    "a^5",
    "a^(-1)",
    "a^(-2)",
    "a^(-3)",
    "a^13",
    "(a + b)^2",
    // the functions
    "sqrt(a)",
    "pow(a, b)",
    "a^0.5",
    "abs(a)",
    "exp(a)",
    "ln(a)",
    "sin(a)",
    "cos(a)",
    "tan(a)",
    "atan(a)",
    "asin(a)",
    "acos(a)",
    "tanh(a)",
    "atan2(a, b)",
    // the rules with edges of their own
    "sign(a)",
    "sign(a - b)",
    "min(a, b)",
    "max(a, b)",
    "min(a, b) * 2 + max(a, 1)",
    "sat(a, b, c)",
    "sat(a, -1, 1)",
    "sat(a, 0, 1)",
    "sat(a, 2, 1)",
    "ite(a < b, c, d)",
    "ite(a <= b, c, d)",
    "ite(a > b, c, d)",
    "ite(a >= b, c, d)",
    // compositions that disagreed: a NaN law is not masked as a bound, and
    // the sign of a saturated zero
    "sat(sqrt(a), -1, 2)",
    "ite(sat(ln(a), -1, 2) > b, 1, 0)",
    "1 / sat(a, 0, 1)",
    "1 / min(a, b)",
    "1 / max(a, b)",
    "1 / sign(a)",
];

/// How many random programs join the rows (fixed seed: the generated Rust is
/// checked in).
const RANDOM_PROGRAMS: usize = 96;

/// The edge values.
const EDGES: [f64; 17] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    5e-324,
    -1e-310,
    f64::MIN_POSITIVE,
    1e308,
    -1e308,
    1.0,
    -1.0,
    0.5,
    2.5,
    -0.75,
    3.0,
    1e-3,
];

/// One back-end: every row at every point (`values[row][point]`, `f32`
/// results widened to `f64`, which is exact).
trait Backend {
    fn name(&self) -> &'static str;
    /// Whether it fuses multiply-adds where the emitted Rust does.
    fn fuses(&self) -> bool {
        false
    }
    fn eval(&self, rows: &Rows, points: &[[f64; 4]]) -> Vec<Vec<f64>>;
}

/// The back-ends in `f64`, each compared with the reference in `f64`.
const F64_BACKENDS: &[&dyn Backend] = &[
    &Tape,
    &Jit,
    &EmittedRust,
    &EmittedLanes,
    &Printed(Lang::C, Precision::F64),
    &Printed(Lang::RustLibm, Precision::F64),
];

/// The back-ends in `f32`, each compared with the reference in `f32`.
const F32_BACKENDS: &[&dyn Backend] = &[
    &Printed(Lang::C, Precision::F32),
    &Printed(Lang::RustLibm, Precision::F32),
];

/// The rows: their text and their optimised programs.
struct Rows {
    text: Vec<String>,
    programs: Vec<Program>,
}

impl Rows {
    fn new() -> Rows {
        let mut text: Vec<String> = OPERATIONS.iter().map(|s| s.to_string()).collect();
        let mut rng = XorShift(0x9e37_79b9_7f4a_7c15);
        text.extend((0..RANDOM_PROGRAMS).map(|_| random_program(&mut rng, 4)));
        Rows::from_text(text)
    }

    fn from_text(text: Vec<String>) -> Rows {
        let programs = text
            .iter()
            .map(|t| {
                let mut cx = Ctx::new();
                let e = cx.parse(t).unwrap_or_else(|e| panic!("{t}: {e}"));
                optimize(&program(&cx, &[e]))
            })
            .collect();
        Rows { text, programs }
    }

    fn len(&self) -> usize {
        self.programs.len()
    }

    /// Every rule some row calls, once.
    fn rules(&self) -> Vec<Rule> {
        let mut all: Vec<Rule> = self.programs.iter().flat_map(Rule::used_by).collect();
        all.sort();
        all.dedup();
        all
    }

    /// Whether the emitted Rust fuses a sum of row `k`.
    fn fused(&self, k: usize) -> bool {
        rust_row(&self.programs[k], &format_ident!("row"))
            .to_string()
            .contains("fma")
    }
}

/// The points: every pair of edges in `(a, b)`, `c` and `d` from the same list
/// on strides, and each of `c`, `d` at every edge with the others ordinary.
fn points() -> Vec<[f64; 4]> {
    let n = EDGES.len();
    let mut out: Vec<[f64; 4]> = (0..n * n)
        .map(|k| {
            [
                EDGES[k % n],
                EDGES[k / n],
                EDGES[(7 * k + 3) % n],
                EDGES[(11 * k + 5) % n],
            ]
        })
        .collect();
    for pos in 2..4 {
        for &e in &EDGES {
            let mut p = [0.25, -0.5, 0.75, 2.0];
            p[pos] = e;
            out.push(p);
        }
    }
    out
}

/// The reference: `semantics::run_program` in `f64`.
fn reference_f64(rows: &Rows, points: &[[f64; 4]]) -> Vec<Vec<f64>> {
    rows.programs
        .iter()
        .map(|p| {
            points
                .iter()
                .map(|x| run_program_with(p, &|s| x[arg(s)])[0])
                .collect()
        })
        .collect()
}

/// The reference in `f32` (inputs rounded to `f32`).
fn reference_f32(rows: &Rows, points: &[[f64; 4]]) -> Vec<Vec<f64>> {
    rows.programs
        .iter()
        .map(|p| {
            points
                .iter()
                .map(|x| f64::from(run_program_with(p, &|s| x[arg(s)] as f32)[0]))
                .collect()
        })
        .collect()
}

fn arg(s: &str) -> usize {
    ARGS.iter()
        .position(|a| *a == s)
        .unwrap_or_else(|| panic!("unknown symbol {s}"))
}

struct Tape;
impl Backend for Tape {
    fn name(&self) -> &'static str {
        "tape"
    }
    fn fuses(&self) -> bool {
        true
    }
    fn eval(&self, rows: &Rows, points: &[[f64; 4]]) -> Vec<Vec<f64>> {
        rows.programs
            .iter()
            .map(|p| {
                let (tape, out) = tape_of(p);
                points
                    .iter()
                    .map(|x| {
                        let mut r = tape.registers();
                        r[..4].copy_from_slice(x);
                        tape.run(&mut r);
                        r[out[0] as usize]
                    })
                    .collect()
            })
            .collect()
    }
}

fn tape_of(p: &Program) -> (iandi_interp::tape::Tape, Vec<Reg>) {
    let mut b = Builder::new(4);
    let out = b
        .program(p, &mut |s| Some(arg(s) as Reg))
        .unwrap_or_else(|e| panic!("tape: {e}"));
    (b.finish(), out)
}

struct Jit;
impl Backend for Jit {
    fn name(&self) -> &'static str {
        "JIT"
    }
    fn fuses(&self) -> bool {
        true
    }
    fn eval(&self, rows: &Rows, points: &[[f64; 4]]) -> Vec<Vec<f64>> {
        rows.programs
            .iter()
            .map(|p| {
                let (tape, out) = tape_of(p);
                let code = compile_tape(&tape, 4, &out).unwrap_or_else(|e| panic!("JIT: {e}"));
                let f = code.function(0);
                let mut regs = tape.registers();
                let mut got = [0.0];
                points
                    .iter()
                    .map(|x| {
                        regs[..4].copy_from_slice(x);
                        f.call(0.0, &[], &regs, &mut got);
                        got[0]
                    })
                    .collect()
            })
            .collect()
    }
}

struct EmittedRust;
impl Backend for EmittedRust {
    fn name(&self) -> &'static str {
        "emitted Rust"
    }
    fn fuses(&self) -> bool {
        true
    }
    fn eval(&self, rows: &Rows, points: &[[f64; 4]]) -> Vec<Vec<f64>> {
        assert_eq!(generated::ROWS.len(), rows.len(), "{STALE}");
        generated::ROWS
            .iter()
            .map(|f| points.iter().map(|x| f(x[0], x[1], x[2], x[3])).collect())
            .collect()
    }
}

struct EmittedLanes;
impl Backend for EmittedLanes {
    fn name(&self) -> &'static str {
        "emitted Rust on 4 lanes"
    }
    fn fuses(&self) -> bool {
        true
    }
    fn eval(&self, rows: &Rows, points: &[[f64; 4]]) -> Vec<Vec<f64>> {
        assert_eq!(generated::LANES.len(), rows.len(), "{STALE}");
        generated::LANES
            .iter()
            .map(|f| {
                let mut out = Vec::with_capacity(points.len());
                for chunk in points.chunks(4) {
                    // a short last chunk is padded with its first point
                    let lane = |i: usize| Lanes::<4>::from_fn(|l| chunk[l.min(chunk.len() - 1)][i]);
                    let v = f(lane(0), lane(1), lane(2), lane(3));
                    out.extend_from_slice(&v.0[..chunk.len()]);
                }
                out
            })
            .collect()
    }
}

const STALE: &str = "tests/conformance/generated.rs is stale: run the suite with IANDI_BLESS=1";

/// The C or `no_std` Rust printer in one precision, compiled and run.
struct Printed(Lang, Precision);
impl Backend for Printed {
    fn name(&self) -> &'static str {
        match (self.0, self.1) {
            (Lang::C, Precision::F64) => "C (double, gcc)",
            (Lang::C, Precision::F32) => "C (float, gcc)",
            (Lang::RustLibm, Precision::F64) => "no_std Rust (f64, rustc)",
            (Lang::RustLibm, Precision::F32) => "no_std Rust (f32, rustc)",
        }
    }
    fn eval(&self, rows: &Rows, points: &[[f64; 4]]) -> Vec<Vec<f64>> {
        let d = Dialect {
            lang: self.0,
            precision: self.1,
        };
        let dir = scratch(self.name());
        let exe = match d.lang {
            Lang::C => {
                let src = dir.join("rows.c");
                std::fs::write(&src, c_source(rows, d)).unwrap();
                compile(
                    "gcc",
                    &["-std=c99", "-O2", "-o"],
                    &dir.join("rows"),
                    &src,
                    &["-lm"],
                )
            }
            Lang::RustLibm => {
                let src = dir.join("rows.rs");
                std::fs::write(&src, no_std_source(rows, d)).unwrap();
                let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
                compile(
                    &rustc,
                    &["--edition", "2021", "-O", "-o"],
                    &dir.join("rows"),
                    &src,
                    &[],
                )
            }
        };
        let input: Vec<u8> = points
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let out = run_with_input(&exe, &input);
        let width = if d.precision == Precision::F64 { 8 } else { 4 };
        assert_eq!(
            out.len(),
            rows.len() * points.len() * width,
            "{}",
            self.name()
        );
        let values: Vec<f64> = out
            .chunks(width)
            .map(|b| match width {
                8 => f64::from_le_bytes(b.try_into().unwrap()),
                _ => f64::from(f32::from_le_bytes(b.try_into().unwrap())),
            })
            .collect();
        values.chunks(points.len()).map(<[f64]>::to_vec).collect()
    }
}

fn scratch(name: &str) -> PathBuf {
    let tag: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("conformance-{tag}"));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn compile(tool: &str, flags: &[&str], exe: &Path, src: &Path, libs: &[&str]) -> PathBuf {
    let out = Command::new(tool)
        .args(flags)
        .arg(exe)
        .arg(src)
        .args(libs)
        .output()
        .unwrap_or_else(|e| panic!("{tool} could not be started: {e}"));
    assert!(
        out.status.success(),
        "{tool} failed on {}:\n{}",
        src.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    exe.to_path_buf()
}

fn run_with_input(exe: &Path, input: &[u8]) -> Vec<u8> {
    use std::io::Write;
    let mut child = Command::new(exe)
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(input).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{} failed", exe.display());
    out.stdout
}

/// A C program: the helpers, one function per row, and a `main` that reads
/// points (four `double`s each) on stdin and writes every row's value at
/// every point on stdout.
fn c_source(rows: &Rows, d: Dialect) -> String {
    let real = d.real();
    let mut s = String::from("#include <math.h>\n#include <stdio.h>\n#include <stdlib.h>\n\n");
    s.push_str(&c::helpers(d, &rows.rules()));
    for (k, p) in rows.programs.iter().enumerate() {
        let t = c::print_program(p, d, &|s| Some(s.to_string())).unwrap();
        s.push_str(&format!(
            "\nstatic {real} row_{k}({real} a, {real} b, {real} c, {real} d) {{\n"
        ));
        for b in &t.bindings {
            s.push_str(&format!("    {b}\n"));
        }
        s.push_str(&format!("    return {};\n}}\n", t.outputs[0]));
    }
    let table: Vec<String> = (0..rows.len()).map(|k| format!("row_{k}")).collect();
    s.push_str(&format!(
        "\ntypedef {real} (*row_fn)({real}, {real}, {real}, {real});\n\
         static const row_fn ROWS[] = {{ {} }};\n\
         int main(void) {{\n\
         \x20   size_t cap = 1024, n = 0;\n\
         \x20   double *x = malloc(cap * sizeof *x);\n\
         \x20   while (fread(x + n, sizeof *x, 4, stdin) == 4) {{\n\
         \x20       n += 4;\n\
         \x20       if (n + 4 > cap) {{ cap *= 2; x = realloc(x, cap * sizeof *x); }}\n\
         \x20   }}\n\
         \x20   for (size_t r = 0; r < sizeof ROWS / sizeof ROWS[0]; r++)\n\
         \x20       for (size_t i = 0; i < n; i += 4) {{\n\
         \x20           {real} v = ROWS[r](({real})x[i], ({real})x[i + 1], ({real})x[i + 2], ({real})x[i + 3]);\n\
         \x20           fwrite(&v, sizeof v, 1, stdout);\n\
         \x20       }}\n\
         \x20   free(x);\n\
         \x20   return 0;\n\
         }}\n",
        table.join(", ")
    ));
    s
}

/// The `no_std` Rust the exporter prints, as a program: a `libm` module that
/// forwards to the platform's math library, the helpers, one function per
/// row and a `main` like the C one's.
fn no_std_source(rows: &Rows, d: Dialect) -> String {
    let real = d.real();
    let mut s = String::from("#![allow(unused, clippy::all)]\n\nmod libm {\n");
    let one = [
        ("fabs", "abs"),
        ("sqrt", "sqrt"),
        ("exp", "exp"),
        ("log", "ln"),
        ("sin", "sin"),
        ("cos", "cos"),
        ("tan", "tan"),
        ("atan", "atan"),
        ("asin", "asin"),
        ("acos", "acos"),
        ("tanh", "tanh"),
    ];
    for (t, suffix) in [("f64", ""), ("f32", "f")] {
        for (c_name, method) in one {
            s.push_str(&format!(
                "    pub fn {c_name}{suffix}(x: {t}) -> {t} {{ x.{method}() }}\n"
            ));
        }
        s.push_str(&format!(
            "    pub fn atan2{suffix}(y: {t}, x: {t}) -> {t} {{ y.atan2(x) }}\n\
             \x20   pub fn pow{suffix}(x: {t}, e: {t}) -> {t} {{ x.powf(e) }}\n"
        ));
    }
    s.push_str("}\n\n");
    s.push_str(&c::helpers(d, &rows.rules()));
    for (k, p) in rows.programs.iter().enumerate() {
        let t = c::print_program(p, d, &|s| Some(s.to_string())).unwrap();
        s.push_str(&format!(
            "\nfn row_{k}(a: {real}, b: {real}, c: {real}, d: {real}) -> {real} {{\n"
        ));
        for b in &t.bindings {
            s.push_str(&format!("    {b}\n"));
        }
        s.push_str(&format!("    {}\n}}\n", t.outputs[0]));
    }
    let table: Vec<String> = (0..rows.len()).map(|k| format!("row_{k}")).collect();
    s.push_str(&format!(
        "\nconst ROWS: &[fn({real}, {real}, {real}, {real}) -> {real}] = &[{}];\n\
         fn main() {{\n\
         \x20   use std::io::{{Read, Write}};\n\
         \x20   let mut input = Vec::new();\n\
         \x20   std::io::stdin().read_to_end(&mut input).unwrap();\n\
         \x20   let x: Vec<f64> = input.chunks(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect();\n\
         \x20   let mut out = Vec::new();\n\
         \x20   for f in ROWS {{\n\
         \x20       for p in x.chunks(4) {{\n\
         \x20           let v = f(p[0] as {real}, p[1] as {real}, p[2] as {real}, p[3] as {real});\n\
         \x20           out.extend_from_slice(&v.to_le_bytes());\n\
         \x20       }}\n\
         \x20   }}\n\
         \x20   std::io::stdout().write_all(&out).unwrap();\n\
         }}\n",
        table.join(", ")
    ));
    s
}

/// Row `p` as the `f64` function `design!` would emit for it (the emitter's
/// fused lowering, the rules and `fma` through the runtime's paths).
fn rust_row(p: &Program, name: &syn::Ident) -> TokenStream {
    let sym = |s: &str| {
        let id = format_ident!("{s}");
        quote!(#id)
    };
    let code = lower_program_fma(
        p,
        &sym,
        &quote!(::iandi_runtime::fma),
        &quote!(::iandi_runtime::semantics),
    );
    let (bindings, out) = (&code.bindings, &code.outputs[0]);
    quote! {
        pub fn #name(a: f64, b: f64, c: f64, d: f64) -> f64 { #(#bindings)* #out }
    }
}

/// Row `p` on lanes, as `design!` emits a closed loop's `rhs_lanes`.
fn lanes_row(p: &Program, name: &syn::Ident) -> TokenStream {
    let sym = |s: &str| {
        let id = format_ident!("{s}");
        quote!(#id)
    };
    let code = lower_program_lanes(
        p,
        &sym,
        &quote!(::iandi_runtime::fma),
        &quote!(::iandi_runtime::semantics),
        &quote!(::iandi_runtime::lanes::fma),
        &quote!(::iandi_runtime::Lanes::<W>),
    );
    let (bindings, out) = (&code.bindings, &code.outputs[0]);
    quote! {
        pub fn #name<const W: usize>(
            a: ::iandi_runtime::Lanes<W>,
            b: ::iandi_runtime::Lanes<W>,
            c: ::iandi_runtime::Lanes<W>,
            d: ::iandi_runtime::Lanes<W>,
        ) -> ::iandi_runtime::Lanes<W> { #(#bindings)* #out }
    }
}

/// The text of `tests/conformance/generated.rs` for `rows`.
fn generated_source(rows: &Rows) -> String {
    let mut items = Vec::new();
    let mut f64_names = Vec::new();
    let mut lane_names = Vec::new();
    for (k, p) in rows.programs.iter().enumerate() {
        let (r, l) = (format_ident!("row_{k}"), format_ident!("lanes_{k}"));
        items.push(rust_row(p, &r));
        items.push(lanes_row(p, &l));
        f64_names.push(r);
        lane_names.push(quote!(#l::<4>));
    }
    let n = rows.len();
    let file: syn::File = syn::parse2(quote! {
        #(#items)*
        pub const ROWS: [fn(f64, f64, f64, f64) -> f64; #n] = [#(#f64_names),*];
        pub type L4 = ::iandi_runtime::Lanes<4>;
        pub const LANES: [fn(L4, L4, L4, L4) -> L4; #n] = [#(#lane_names),*];
    })
    .expect("the emitted rows parse");
    let mut text = String::from(
        "// @generated by iandi-interp/tests/conformance.rs (IANDI_BLESS=1): the\n\
         // emitter's Rust for every conformance row. Do not edit.\n",
    );
    for (k, t) in rows.text.iter().enumerate() {
        text.push_str(&format!("// row {k}: {t}\n"));
    }
    text.push('\n');
    text.push_str(&prettyplease::unparse(&file));
    text
}

#[test]
fn generated_rust_is_the_lowering() {
    let rows = Rows::new();
    let want = generated_source(&rows);
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance/generated.rs");
    if std::env::var_os("IANDI_BLESS").is_some() {
        std::fs::write(&path, &want).unwrap();
        return;
    }
    let have = std::fs::read_to_string(&path).unwrap();
    assert!(have == want, "{STALE}");
}

/// Same bits, or both NaN (a NaN's payload and sign are not specified).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Every back-end of `backends` against `reference`, every row at every
/// point; the mismatches reported together.
fn conform(backends: &[&dyn Backend], reference: &[Vec<f64>], rows: &Rows, points: &[[f64; 4]]) {
    let fused: Vec<bool> = (0..rows.len())
        .map(|k| FMA_FUSED && rows.fused(k))
        .collect();
    let emitted = FMA_FUSED.then(|| EmittedRust.eval(rows, points));
    let mut bad = Vec::new();
    for b in backends {
        let got = b.eval(rows, points);
        for (k, row) in got.iter().enumerate() {
            let want = match (&emitted, fused[k]) {
                (Some(e), true) if b.fuses() => &e[k],
                (_, true) => continue,
                _ => &reference[k],
            };
            for (i, (g, w)) in row.iter().zip(want).enumerate() {
                if !same(*g, *w) {
                    bad.push(format!(
                        "{}: row {k} `{}` at {:?}: {g:e}, reference {w:e}",
                        b.name(),
                        rows.text[k],
                        points[i]
                    ));
                }
            }
        }
    }
    assert!(
        bad.is_empty(),
        "{} mismatches:\n{}",
        bad.len(),
        bad[..bad.len().min(40)].join("\n")
    );
}

#[test]
fn every_back_end_computes_the_reference_in_f64() {
    let rows = Rows::new();
    let points = points();
    conform(F64_BACKENDS, &reference_f64(&rows, &points), &rows, &points);
}

#[test]
fn the_f32_printers_compute_the_reference_in_f32() {
    let rows = Rows::new();
    let points = points();
    conform(F32_BACKENDS, &reference_f32(&rows, &points), &rows, &points);
}

/// The suite would catch a back-end that drifts: a reference with the old C
/// `sat` (a NaN value gives `lo`) disagrees with every back-end.
#[test]
fn a_drifted_rule_is_caught() {
    let rows = Rows::from_text(vec!["sat(a, -1, 2)".into()]);
    let pts = [[f64::NAN, 0.0, 0.0, 0.0]];
    let drifted = vec![vec![-1.0]];
    let r = std::panic::catch_unwind(|| conform(&[&Tape, &Jit], &drifted, &rows, &pts));
    assert!(r.is_err(), "a NaN saturated to lo went unnoticed");
}

/// A small xorshift generator: the random rows are the same on every machine.
struct XorShift(u64);
impl XorShift {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// A random expression over `a, b, c` of at most `depth` levels, drawing on
/// every operation of the language.
/// A random expression the parser accepts: one it refuses (a literal `0 / 0`
/// is a design error) is drawn again, so every row is a program a design
/// could hold.
fn random_program(rng: &mut XorShift, depth: usize) -> String {
    loop {
        let t = random_expr(rng, depth);
        if Ctx::new().parse(&t).is_ok() {
            return t;
        }
    }
}

fn random_expr(rng: &mut XorShift, depth: usize) -> String {
    const LEAVES: [&str; 10] = ["a", "b", "c", "a", "b", "c", "0", "1", "(-0.5)", "2.5"];
    if depth == 0 || rng.below(4) == 0 {
        return LEAVES[rng.below(LEAVES.len())].to_string();
    }
    let sub = |rng: &mut XorShift| random_expr(rng, depth - 1);
    const ONE: [&str; 12] = [
        "sqrt", "abs", "exp", "ln", "sin", "cos", "tan", "atan", "asin", "acos", "tanh", "sign",
    ];
    match rng.below(12) {
        0 => format!("({} + {})", sub(rng), sub(rng)),
        1 => format!("({} - {})", sub(rng), sub(rng)),
        2 => format!("({} * {})", sub(rng), sub(rng)),
        3 => format!("({} / {})", sub(rng), sub(rng)),
        4 => format!("(-{})", sub(rng)),
        5 => format!("({})^({})", sub(rng), rng.below(9) as i32 - 3),
        6 => format!("{}({})", ONE[rng.below(ONE.len())], sub(rng)),
        7 => {
            let f = ["pow", "atan2", "min", "max"][rng.below(4)];
            format!("{f}({}, {})", sub(rng), sub(rng))
        }
        8 => format!("sat({}, {}, {})", sub(rng), sub(rng), sub(rng)),
        9 => {
            let c = ["<", "<=", ">", ">="][rng.below(4)];
            format!(
                "ite({} {c} {}, {}, {})",
                sub(rng),
                sub(rng),
                sub(rng),
                sub(rng)
            )
        }
        10 => format!("sat({}, -1, 1)", sub(rng)),
        _ => format!("({} * {} + {})", sub(rng), sub(rng), sub(rng)),
    }
}

/// Any edge value or any `f64` at all.
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![proptest::sample::select(EDGES.to_vec()), any::<f64>()]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Random programs of the IR, at random points: the in-process back-ends
    /// (the out-of-process ones run the fixed random batch above).
    #[test]
    fn random_programs_agree_in_process(
        seed in any::<u64>(),
        points in proptest::collection::vec(proptest::array::uniform4(value()), 1..24),
    ) {
        let mut rng = XorShift(seed | 1);
        let rows = Rows::from_text((0..6).map(|_| random_program(&mut rng, 5)).collect());
        conform(&[&Tape, &Jit], &reference_f64(&rows, &points), &rows, &points);
    }
}
