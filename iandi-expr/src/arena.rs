//! The arena: nodes, per-node metadata, the hash-consing table and the
//! structural order that makes canonical forms independent of creation order.

use crate::node::{Func, Id, Node};
use crate::num::{Num, Rational};
use std::cmp::Ordering;
use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};

/// The multiply-rotate hash of rustc (`FxHasher`): the arena's tables are
/// keyed by small integers and nodes made of them, where SipHash (the std
/// default, built against collision attacks) cost a third of a derivation.
/// Deterministic (no random seed); no output depends on iteration order.
#[derive(Default, Clone, Copy)]
pub(crate) struct FxHasher {
    hash: u64,
}

const FX_SEED: u64 = 0x51_7c_c1_b7_27_22_0a_95;

impl FxHasher {
    #[inline]
    fn add(&mut self, word: u64) {
        self.hash = (self.hash.rotate_left(5) ^ word).wrapping_mul(FX_SEED);
    }
}

impl Hasher for FxHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.add(u64::from_le_bytes([
                c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7],
            ]));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut b = [0u8; 8];
            b[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(b));
        }
    }
    #[inline]
    fn write_u8(&mut self, i: u8) {
        self.add(i as u64);
    }
    #[inline]
    fn write_u32(&mut self, i: u32) {
        self.add(i as u64);
    }
    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    #[inline]
    fn write_i64(&mut self, i: i64) {
        self.add(i as u64);
    }
    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    #[inline]
    fn finish(&self) -> u64 {
        self.hash
    }
}

/// The [`FxHasher`] hash of `v`.
#[inline]
pub(crate) fn fx_hash<T: std::hash::Hash + ?Sized>(v: &T) -> u64 {
    use std::hash::BuildHasher;
    BuildHasherDefault::<FxHasher>::default().hash_one(v)
}

/// A hash map with [`FxHasher`].
pub(crate) type FxMap<K, V> = HashMap<K, V, BuildHasherDefault<FxHasher>>;
/// A hash set with [`FxHasher`].
pub(crate) type FxSet<K> = HashSet<K, BuildHasherDefault<FxHasher>>;

/// [`Meta::min_sym`] of a node that holds no symbol.
pub(crate) const NO_SYM: u32 = u32::MAX;

/// Cached facts about a node, computed once when it is interned.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Meta {
    /// The alphabetically smallest symbol in the node (its "main symbol"),
    /// as its slot in [`Ctx::sym_rank`] ([`NO_SYM`] for a node without one).
    pub min_sym: u32,
    /// Bloom mask of the symbols in the node (bit `sym.index() % 64`).
    pub mask: u64,
    /// The node's size written out as a tree ([`Ctx::tree_size`]).
    pub tree_size: u64,
    /// Which of `sin` ([`TRIG_SIN`]) and `cos` ([`TRIG_COS`]) occur in the
    /// node: the trigonometric rewrites skip a subtree that has neither.
    pub trig: u8,
}

/// [`Meta::trig`]: the node contains a `sin`.
pub(crate) const TRIG_SIN: u8 = 1;
/// [`Meta::trig`]: the node contains a `cos`.
pub(crate) const TRIG_COS: u8 = 2;

/// The expression context: an arena of hash-consed nodes plus memo tables for
/// the derived operations (derivatives, simplification, expansion).
///
/// All operations are deterministic: the same sequence of calls produces the
/// same ids, text and tokens; no hash-map iteration order reaches any output.
#[derive(Default, Clone)]
pub struct Ctx {
    pub(crate) nodes: Vec<Node>,
    pub(crate) meta: Vec<Meta>,
    /// The hash-consing table: each node's id, found by the node's hash
    /// ([`fx_hash`]) and compared against the arena's node (so a node is
    /// stored once, in `nodes`).
    memo: hashbrown::HashTable<Id>,
    pub(crate) diff_memo: FxMap<(Id, Id), Id>,
    pub(crate) simplify_memo: FxMap<Id, Id>,
    pub(crate) expand_memo: FxMap<Id, Id>,
    pub(crate) factor_memo: FxMap<Id, Id>,
    /// `mul(&[a, b])` of the products [`Ctx::expand`] distributes (the same
    /// pairs recur across the sums it expands).
    pub(crate) mul2_memo: FxMap<(Id, Id), Id>,
    pub(crate) fresh_counter: u64,
    /// The LaTeX of each symbol's name ([`crate::latex_name`]), made once when
    /// the symbol is interned: a law's LaTeX names its symbols at every leaf.
    pub(crate) sym_latex: FxMap<Id, Box<str>>,
    /// Each symbol's place in the alphabetical order of all symbols so far,
    /// by slot (the order symbols were interned in): [`Ctx::cmp_base`]
    /// compares main symbols as these integers instead of as strings. A new
    /// symbol moves the ranks after its place up by one, which keeps the
    /// relative order of all the others.
    sym_rank: Vec<u32>,
    /// The symbols' nodes in alphabetical order.
    syms_sorted: Vec<Id>,
    /// Node constructions requested (see [`Ctx::work`]).
    work: u64,
}

impl Ctx {
    /// An empty context.
    pub fn new() -> Ctx {
        Ctx::default()
    }

    /// Read-only view of a node.
    pub fn node(&self, id: Id) -> &Node {
        &self.nodes[id.index()]
    }

    /// Number of distinct nodes created so far.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether no node was created yet.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// The name of a symbol node, `None` for any other node.
    pub fn symbol_name(&self, id: Id) -> Option<&str> {
        match self.node(id) {
            Node::Sym(s) => Some(s),
            _ => None,
        }
    }

    /// The value of a numeric node, `None` for any other node.
    pub fn as_f64(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Num(n) => Some(n.to_f64()),
            _ => None,
        }
    }

    /// The numeric value of a node, if it is a number.
    pub fn as_num(&self, id: Id) -> Option<Num> {
        match self.node(id) {
            Node::Num(n) => Some(*n),
            _ => None,
        }
    }

    /// The exact rational value of a node, if it is one.
    pub fn as_rational(&self, id: Id) -> Option<Rational> {
        self.as_num(id).and_then(Num::as_rational)
    }

    /// Whether the node is the number zero (exact or float). Canonical forms
    /// make this a complete test for zero only after cancellation happened;
    /// call [`Ctx::expand`] or [`Ctx::simplify`] first for a stronger test.
    pub fn is_zero(&self, id: Id) -> bool {
        matches!(self.node(id), Node::Num(n) if n.is_zero())
    }

    /// Whether the node is the number one.
    pub fn is_one(&self, id: Id) -> bool {
        matches!(self.node(id), Node::Num(n) if n.is_one())
    }

    /// The number of node constructions requested so far (hash-consing
    /// lookups, hits included): a deterministic measure of the symbolic work
    /// done in this context, independent of the machine and its load, for
    /// tests of how that work grows.
    pub fn work(&self) -> u64 {
        self.work
    }

    /// Count `n` node constructions done elsewhere for this context (on a
    /// copy whose results were brought back with [`Ctx::import_many`]), so
    /// [`Ctx::work`] still measures all the work of a derivation.
    pub fn add_work(&mut self, n: u64) {
        self.work += n;
    }

    /// The nodes `roots` of `from` as nodes of this context, in order.
    ///
    /// `from` must be a copy ([`Clone`]) of this context made when it had
    /// `shared` nodes: those are the same in both (the arena only grows), and
    /// only `from`'s later nodes are copied, children first, without
    /// recursion. Nodes are canonical whatever order they were made in, so a
    /// copied node is the one this context would have built for the same
    /// expression (an existing node is found, not duplicated).
    pub fn import_many(&mut self, from: &Ctx, shared: usize, roots: &[Id]) -> Vec<Id> {
        let mut map: FxMap<Id, Id> = FxMap::default();
        let mut stack: Vec<(Id, bool)> = Vec::new();
        let mut out = Vec::with_capacity(roots.len());
        for &root in roots {
            stack.push((root, false));
            while let Some((n, children_done)) = stack.pop() {
                if n.index() < shared || map.contains_key(&n) {
                    continue;
                }
                if !children_done {
                    stack.push((n, true));
                    for c in from.children(n) {
                        if c.index() >= shared && !map.contains_key(&c) {
                            stack.push((c, false));
                        }
                    }
                    continue;
                }
                let get = |c: Id| if c.index() < shared { c } else { map[&c] };
                let node = match from.node(n) {
                    Node::Num(x) => Node::Num(*x),
                    Node::Sym(s) => Node::Sym(s.clone()),
                    Node::Add { constant, terms } => Node::Add {
                        constant: *constant,
                        terms: terms.iter().map(|&(t, c)| (get(t), c)).collect(),
                    },
                    Node::Mul { coeff, factors } => Node::Mul {
                        coeff: *coeff,
                        factors: factors.iter().map(|&(b, e)| (get(b), e)).collect(),
                    },
                    Node::Pow { base, exp } => Node::Pow {
                        base: get(*base),
                        exp: get(*exp),
                    },
                    Node::Func { func, args } => Node::Func {
                        func: *func,
                        args: args.iter().map(|&a| get(a)).collect(),
                    },
                };
                let id = self.intern(node);
                map.insert(n, id);
            }
            out.push(if root.index() < shared {
                root
            } else {
                map[&root]
            });
        }
        out
    }

    pub(crate) fn intern(&mut self, node: Node) -> Id {
        self.work += 1;
        let hash = fx_hash(&node);
        let nodes = &self.nodes;
        if let Some(&id) = self.memo.find(hash, |&id| nodes[id.index()] == node) {
            return id;
        }
        let id = Id(self.nodes.len() as u32);
        let meta = self.compute_meta(&node, id);
        let is_sym = if let Node::Sym(name) = &node {
            self.sym_latex
                .insert(id, crate::latex::latex_name(name).into_boxed_str());
            true
        } else {
            false
        };
        self.nodes.push(node);
        self.meta.push(meta);
        let nodes = &self.nodes;
        self.memo
            .insert_unique(hash, id, |&i| fx_hash(&nodes[i.index()]));
        if is_sym {
            self.rank_new_symbol(id);
        }
        id
    }

    fn compute_meta(&self, node: &Node, id: Id) -> Meta {
        let mut m = Meta {
            min_sym: NO_SYM,
            mask: 0,
            tree_size: 1,
            trig: match node {
                Node::Func {
                    func: Func::Sin, ..
                } => TRIG_SIN,
                Node::Func {
                    func: Func::Cos, ..
                } => TRIG_COS,
                _ => 0,
            },
        };
        let absorb = |c: Id, m: &mut Meta| {
            let cm = self.meta[c.index()];
            m.mask |= cm.mask;
            m.trig |= cm.trig;
            m.tree_size = m.tree_size.saturating_add(cm.tree_size);
            if cm.min_sym != NO_SYM
                && (m.min_sym == NO_SYM || self.sym_key(cm.min_sym) < self.sym_key(m.min_sym))
            {
                m.min_sym = cm.min_sym;
            }
        };
        match node {
            Node::Num(_) => {}
            Node::Sym(_) => {
                m.min_sym = self.sym_rank.len() as u32;
                m.mask = 1u64 << (id.0 % 64);
            }
            Node::Add { terms, .. } => terms.iter().for_each(|&(t, _)| absorb(t, &mut m)),
            Node::Mul { factors, .. } => factors.iter().for_each(|&(b, _)| absorb(b, &mut m)),
            Node::Pow { base, exp } => {
                absorb(*base, &mut m);
                absorb(*exp, &mut m);
            }
            Node::Func { args, .. } => args.iter().for_each(|&a| absorb(a, &mut m)),
        }
        m
    }

    /// The order key of a main symbol slot: 0 for none (a node without a
    /// symbol sorts first), else one more than the symbol's alphabetical rank.
    #[inline]
    fn sym_key(&self, slot: u32) -> u32 {
        if slot == NO_SYM {
            0
        } else {
            self.sym_rank[slot as usize] + 1
        }
    }

    /// Give the symbol just interned (`id`; its slot is the next one) its
    /// alphabetical rank, and move the ranks of the symbols after it up by one.
    fn rank_new_symbol(&mut self, id: Id) {
        debug_assert_eq!(self.meta[id.index()].min_sym as usize, self.sym_rank.len());
        let name = self.symbol_name(id).unwrap_or("");
        let at = self
            .syms_sorted
            .partition_point(|&s| self.symbol_name(s).unwrap_or("") < name);
        self.syms_sorted.insert(at, id);
        self.sym_rank.push(0);
        for (r, &s) in self.syms_sorted.iter().enumerate().skip(at) {
            self.sym_rank[self.meta[s.index()].min_sym as usize] = r as u32;
        }
    }

    /// Children of a node (terms, bases, arguments), in canonical order.
    pub fn children(&self, id: Id) -> Vec<Id> {
        match self.node(id) {
            Node::Num(_) | Node::Sym(_) => vec![],
            Node::Add { terms, .. } => terms.iter().map(|t| t.0).collect(),
            Node::Mul { factors, .. } => factors.iter().map(|f| f.0).collect(),
            Node::Pow { base, exp } => vec![*base, *exp],
            Node::Func { args, .. } => args.clone(),
        }
    }

    /// Number of distinct nodes reachable from `roots` (the DAG size).
    pub fn dag_size(&self, roots: &[Id]) -> usize {
        let mut seen = FxSet::default();
        let mut stack: Vec<Id> = roots.to_vec();
        while let Some(n) = stack.pop() {
            if seen.insert(n) {
                stack.extend(self.children(n));
            }
        }
        seen.len()
    }

    /// A number in `roots` that is not finite (`inf`, `NaN`: a numeric node,
    /// a sum's constant or coefficient, a product's coefficient), if any; found
    /// without recursion. Finite constants can still combine into one that is
    /// not (`1e300*x*1e300`), so a caller that must not emit `inf` checks here.
    pub fn non_finite(&self, roots: &[Id]) -> Option<Id> {
        let mut seen = FxSet::default();
        let mut stack: Vec<Id> = roots.to_vec();
        while let Some(n) = stack.pop() {
            if !seen.insert(n) {
                continue;
            }
            let bad = |c: &Num| !c.to_f64().is_finite();
            let here = match self.node(n) {
                Node::Num(c) => bad(c),
                Node::Add { constant, terms } => bad(constant) || terms.iter().any(|t| bad(&t.1)),
                Node::Mul { coeff, .. } => bad(coeff),
                _ => false,
            };
            if here {
                return Some(n);
            }
            stack.extend(self.children(n));
        }
        None
    }

    /// Number of nodes of `roots` written out as trees (no sharing); saturates
    /// at `u64::MAX`. Each node's size is computed once, when it is interned.
    pub fn tree_size(&self, roots: &[Id]) -> u64 {
        roots.iter().fold(0u64, |acc, &r| {
            acc.saturating_add(self.meta[r.index()].tree_size)
        })
    }

    // ----- structural order ------------------------------------------------

    fn kind_rank(node: &Node) -> u8 {
        match node {
            Node::Num(_) => 0,
            Node::Func { .. } => 1,
            Node::Sym(_) => 2,
            Node::Pow { .. } => 3,
            Node::Mul { .. } => 4,
            Node::Add { .. } => 5,
        }
    }

    /// Total structural order of nodes used for factors of products: numbers,
    /// then by main (alphabetically first) symbol, then functions before
    /// symbols before powers, products and sums, then structurally.
    pub(crate) fn cmp_base(&self, a: Id, b: Id) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let (na, nb) = (self.node(a), self.node(b));
        match (na, nb) {
            (Node::Num(x), Node::Num(y)) => return x.total_cmp(*y),
            (Node::Num(_), _) => return Ordering::Less,
            (_, Node::Num(_)) => return Ordering::Greater,
            _ => {}
        }
        let sa = self.sym_key(self.meta[a.index()].min_sym);
        let sb = self.sym_key(self.meta[b.index()].min_sym);
        let o = sa
            .cmp(&sb)
            .then(Self::kind_rank(na).cmp(&Self::kind_rank(nb)));
        if o != Ordering::Equal {
            return o;
        }
        match (na, nb) {
            (Node::Sym(x), Node::Sym(y)) => x.cmp(y),
            (Node::Func { func: f, args: x }, Node::Func { func: g, args: y }) => f
                .cmp(g)
                .then_with(|| self.cmp_lists(x.iter().copied(), y.iter().copied())),
            (Node::Pow { base: b1, exp: e1 }, Node::Pow { base: b2, exp: e2 }) => self
                .cmp_base(*b1, *b2)
                .then_with(|| self.cmp_base(*e1, *e2)),
            (
                Node::Mul {
                    coeff: c1,
                    factors: f1,
                },
                Node::Mul {
                    coeff: c2,
                    factors: f2,
                },
            ) => self
                .cmp_factor_lists(f1, f2)
                .then_with(|| c1.total_cmp(*c2)),
            (
                Node::Add {
                    constant: k1,
                    terms: t1,
                },
                Node::Add {
                    constant: k2,
                    terms: t2,
                },
            ) => {
                for (x, y) in t1.iter().zip(t2.iter()) {
                    let o = self.cmp_term(x.0, y.0).then_with(|| x.1.total_cmp(y.1));
                    if o != Ordering::Equal {
                        return o;
                    }
                }
                t1.len().cmp(&t2.len()).then_with(|| k1.total_cmp(*k2))
            }
            _ => Ordering::Equal,
        }
    }

    fn cmp_lists(
        &self,
        mut a: impl Iterator<Item = Id>,
        mut b: impl Iterator<Item = Id>,
    ) -> Ordering {
        loop {
            match (a.next(), b.next()) {
                (None, None) => return Ordering::Equal,
                (None, Some(_)) => return Ordering::Less,
                (Some(_), None) => return Ordering::Greater,
                (Some(x), Some(y)) => {
                    let o = self.cmp_base(x, y);
                    if o != Ordering::Equal {
                        return o;
                    }
                }
            }
        }
    }

    fn cmp_factor_lists(&self, a: &[(Id, Rational)], b: &[(Id, Rational)]) -> Ordering {
        for (x, y) in a.iter().zip(b.iter()) {
            let o = self.cmp_base(x.0, y.0).then(x.1.cmp(&y.1));
            if o != Ordering::Equal {
                return o;
            }
        }
        a.len().cmp(&b.len())
    }

    /// Order of terms in a sum: compare as factor lists (a non-product is the
    /// list `[(t, 1)]`), so `x` comes before `x^2` and before `x*y`.
    pub(crate) fn cmp_term(&self, a: Id, b: Id) -> Ordering {
        if a == b {
            return Ordering::Equal;
        }
        let one = [(a, Rational::ONE)];
        let two = [(b, Rational::ONE)];
        let fa: &[(Id, Rational)] = match self.node(a) {
            Node::Mul { factors, .. } => factors,
            _ => &one,
        };
        let fb: &[(Id, Rational)] = match self.node(b) {
            Node::Mul { factors, .. } => factors,
            _ => &two,
        };
        self.cmp_factor_lists(fa, fb)
            .then_with(|| self.cmp_base(a, b))
    }
}
