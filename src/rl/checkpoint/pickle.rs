//! A small, safe pickle reader: it builds a tree of what the pickle describes (globals, calls,
//! `BUILD` states) without executing anything, so SB3's VecNormalize pickle and serialized
//! policy classes can be read without Python.
//!
//! The input is untrusted (checkpoints come from strangers), so every length is checked
//! against the data left, nesting is bounded by [`MAX_DEPTH`], and the memo holds shared
//! references ([`Rc`]), as Python's does: `GET` costs nothing, however often a value recurs.
//! A memoised container that is changed afterwards is copied once, shallowly (the memo keeps
//! the value it had when memoised), within the budget [`MAX_COPIED`]. The tree is acyclic.

use std::collections::HashMap;
use std::fmt;
use std::rc::Rc;

/// Deepest nesting accepted, counting each container, call and BUILD as a level. The authors'
/// pickles nest 15 levels at most (the six VecNormalize pickles: 15; the serialized values of
/// SB3's `data`: 13–15; torch's `data.pkl`: 5–6). Dropping, comparing or printing a tree
/// recurses once per level, so this also bounds the stack.
pub const MAX_DEPTH: usize = 100;

/// Values copied, in all, when memoised containers are changed afterwards (a real pickle copies
/// a few empty containers; a hostile one could copy a long list once per item).
pub const MAX_COPIED: usize = 1 << 22;

/// A value inside the tree: shared, so memo references are not copies.
pub type Shared = Rc<PickleValue>;

/// A pickled value. Calls and object builds are kept as data, never run.
#[derive(Clone, PartialEq)]
pub enum PickleValue {
    /// `None`.
    None,
    /// `True` / `False`.
    Bool(bool),
    /// An integer that fits i64.
    Int(i64),
    /// A wider integer, as its little-endian two's-complement bytes (e.g. RNG states).
    BigInt(Vec<u8>),
    /// A float.
    Float(f64),
    /// A str.
    Str(String),
    /// bytes.
    Bytes(Vec<u8>),
    /// A list.
    List(Vec<Shared>),
    /// A tuple.
    Tuple(Vec<Shared>),
    /// A dict, in insertion order.
    Dict(Vec<(Shared, Shared)>),
    /// A global `module.name`.
    Global(String, String),
    /// `callable(*args)` (REDUCE or NEWOBJ).
    Call(Shared, Vec<Shared>),
    /// `obj.__setstate__(state)` (BUILD).
    Build(Shared, Shared),
    /// A persistent id (torch storages).
    PersistentId(Shared),
}

/// Nodes printed by `{:?}` before it writes `…`: a tree of shared values can describe far more
/// nodes than its bytes.
const DEBUG_NODES: usize = 200;

impl fmt::Debug for PickleValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut budget = DEBUG_NODES;
        debug_bounded(self, f, &mut budget)
    }
}

fn debug_bounded(v: &PickleValue, f: &mut fmt::Formatter<'_>, budget: &mut usize) -> fmt::Result {
    if *budget == 0 {
        return f.write_str("…");
    }
    *budget -= 1;
    let seq = |f: &mut fmt::Formatter<'_>, items: &[Shared], budget: &mut usize| {
        for (i, x) in items.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            debug_bounded(x, f, budget)?;
        }
        Ok(())
    };
    match v {
        PickleValue::None => f.write_str("None"),
        PickleValue::Bool(b) => write!(f, "{b}"),
        PickleValue::Int(i) => write!(f, "{i}"),
        PickleValue::BigInt(b) => write!(f, "BigInt({} bytes)", b.len()),
        PickleValue::Float(x) => write!(f, "{x:?}"),
        PickleValue::Str(s) if s.len() > 80 => write!(f, "str({} bytes)", s.len()),
        PickleValue::Str(s) => write!(f, "{s:?}"),
        PickleValue::Bytes(b) => write!(f, "bytes({})", b.len()),
        PickleValue::List(items) => {
            f.write_str("[")?;
            seq(f, items, budget)?;
            f.write_str("]")
        }
        PickleValue::Tuple(items) => {
            f.write_str("(")?;
            seq(f, items, budget)?;
            f.write_str(")")
        }
        PickleValue::Dict(items) => {
            f.write_str("{")?;
            for (i, (k, x)) in items.iter().enumerate() {
                if i > 0 {
                    f.write_str(", ")?;
                }
                debug_bounded(k, f, budget)?;
                f.write_str(": ")?;
                debug_bounded(x, f, budget)?;
            }
            f.write_str("}")
        }
        PickleValue::Global(m, n) => write!(f, "{m}.{n}"),
        PickleValue::Call(c, args) => {
            debug_bounded(c, f, budget)?;
            f.write_str("(")?;
            seq(f, args, budget)?;
            f.write_str(")")
        }
        PickleValue::Build(obj, state) => {
            f.write_str("Build(")?;
            debug_bounded(obj, f, budget)?;
            f.write_str(", ")?;
            debug_bounded(state, f, budget)?;
            f.write_str(")")
        }
        PickleValue::PersistentId(p) => {
            f.write_str("PersistentId(")?;
            debug_bounded(p, f, budget)?;
            f.write_str(")")
        }
    }
}

/// Why a pickle could not be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PickleError(pub String);

impl fmt::Display for PickleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "bad pickle: {}", self.0)
    }
}

impl std::error::Error for PickleError {}

impl PickleValue {
    /// The value for `key` of a dict (string keys).
    pub fn get(&self, key: &str) -> Option<&PickleValue> {
        match self {
            PickleValue::Dict(items) => items
                .iter()
                .find(|(k, _)| matches!(k.as_ref(), PickleValue::Str(s) if s == key))
                .map(|(_, v)| v.as_ref()),
            _ => None,
        }
    }

    /// The state of an object built with BUILD (`obj.__dict__` for plain classes).
    pub fn state(&self) -> Option<&PickleValue> {
        match self {
            PickleValue::Build(_, state) => Some(state.as_ref()),
            _ => None,
        }
    }

    /// The class of an object (`Global` of its constructor call).
    pub fn class(&self) -> Option<(&str, &str)> {
        match self {
            PickleValue::Build(obj, _) => obj.class(),
            PickleValue::Call(f, _) => f.class(),
            PickleValue::Global(m, n) => Some((m, n)),
            _ => None,
        }
    }

    /// What kind of value this is, for error messages (never the value itself).
    pub fn kind(&self) -> &'static str {
        match self {
            PickleValue::None => "None",
            PickleValue::Bool(_) => "a bool",
            PickleValue::Int(_) | PickleValue::BigInt(_) => "an int",
            PickleValue::Float(_) => "a float",
            PickleValue::Str(_) => "a str",
            PickleValue::Bytes(_) => "bytes",
            PickleValue::List(_) => "a list",
            PickleValue::Tuple(_) => "a tuple",
            PickleValue::Dict(_) => "a dict",
            PickleValue::Global(..) => "a global",
            PickleValue::Call(..) => "a call",
            PickleValue::Build(..) => "an object",
            PickleValue::PersistentId(_) => "a persistent id",
        }
    }

    /// A float, also from an int.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            PickleValue::Float(x) => Some(*x),
            PickleValue::Int(i) => Some(*i as f64),
            _ => None,
        }
    }

    /// A numpy array pickled by `numpy.core.multiarray._reconstruct` + BUILD, as little-endian
    /// f64 (`<f8`) or f32 (`<f4`) values widened to f64, with its shape.
    pub fn as_ndarray_f64(&self) -> Option<(Vec<usize>, Vec<f64>)> {
        let PickleValue::Build(obj, state) = self else {
            return None;
        };
        let (module, name) = obj.class()?;
        if !module.starts_with("numpy") || name != "_reconstruct" {
            return None;
        }
        // state = (version, shape, dtype, is_fortran, raw bytes)
        let PickleValue::Tuple(items) = state.as_ref() else {
            return None;
        };
        let [_, shape, dtype, fortran, raw] = items.as_slice() else {
            return None;
        };
        let (PickleValue::Tuple(shape), PickleValue::Bool(false), PickleValue::Bytes(raw)) =
            (shape.as_ref(), fortran.as_ref(), raw.as_ref())
        else {
            return None;
        };
        let shape: Vec<usize> = shape
            .iter()
            .map(|d| match d.as_ref() {
                PickleValue::Int(i) => usize::try_from(*i).ok(),
                _ => None,
            })
            .collect::<Option<_>>()?;
        let numel = shape.iter().try_fold(1usize, |n, d| n.checked_mul(*d))?;
        // NOTE: a dtype met again through the memo is the snapshot taken before its BUILD, so
        // both `Build(Call(dtype, ('f8', …)), state)` and the bare `Call` occur.
        let call = match dtype.as_ref() {
            PickleValue::Build(call, _) => call.as_ref(),
            other => other,
        };
        let PickleValue::Call(_, args) = call else {
            return None;
        };
        let PickleValue::Str(kind) = args.first()?.as_ref() else {
            return None;
        };
        let values: Vec<f64> = match kind.as_str() {
            "f8" if raw.len() == numel.checked_mul(8)? => raw
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
                .collect(),
            "f4" if raw.len() == numel.checked_mul(4)? => raw
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().unwrap_or([0; 4])) as f64)
                .collect(),
            _ => return None,
        };
        Some((shape, values))
    }
}

/// Parses a pickle (protocols 0–5 binary opcodes used by SB3 and torch).
///
/// # Errors
/// Truncated data, an opcode this reader does not know, nesting deeper than [`MAX_DEPTH`], or
/// a malformed opcode sequence; one line naming the byte offset.
pub fn parse_pickle(data: &[u8]) -> Result<PickleValue, PickleError> {
    let top = Reader {
        data,
        pos: 0,
        stack: Vec::new(),
        marks: Vec::new(),
        memo: HashMap::new(),
        copied: 0,
    }
    .run()?;
    // The whole tree is dropped with the reader's memo otherwise; hand out an owned root.
    Ok(Rc::unwrap_or_clone(top))
}

/// A stack or memo entry: a value and how deeply it nests (a leaf is 0).
#[derive(Clone)]
struct Item {
    v: Shared,
    depth: usize,
}

impl Item {
    fn leaf(v: PickleValue) -> Self {
        Item {
            v: Rc::new(v),
            depth: 0,
        }
    }
}

struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
    stack: Vec<Item>,
    marks: Vec<usize>,
    memo: HashMap<u32, Item>,
    copied: usize,
}

fn err<T>(msg: impl Into<String>) -> Result<T, PickleError> {
    Err(PickleError(msg.into()))
}

/// The depth of a container holding `items`, checked against [`MAX_DEPTH`].
fn container_depth<'i>(items: impl IntoIterator<Item = &'i Item>) -> Result<usize, PickleError> {
    let depth = 1 + items.into_iter().map(|i| i.depth).max().unwrap_or(0);
    if depth > MAX_DEPTH {
        return err(format!(
            "values nested deeper than {MAX_DEPTH} levels (SB3 pickles nest at most 15)"
        ));
    }
    Ok(depth)
}

fn container(items: Vec<Item>, wrap: fn(Vec<Shared>) -> PickleValue) -> Result<Item, PickleError> {
    let depth = container_depth(&items)?;
    Ok(Item {
        v: Rc::new(wrap(items.into_iter().map(|i| i.v).collect())),
        depth,
    })
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], PickleError> {
        let left = self.data.len() - self.pos;
        if n > left {
            return err(format!(
                "truncated at byte {}: {n} bytes needed, {left} left",
                self.pos
            ));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], PickleError> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, PickleError> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, PickleError> {
        Ok(u16::from_le_bytes(self.array()?))
    }
    fn u32(&mut self) -> Result<u32, PickleError> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn u64(&mut self) -> Result<u64, PickleError> {
        Ok(u64::from_le_bytes(self.array()?))
    }
    /// A length field: `take` then checks it against the bytes left.
    fn length(&mut self, bytes: u8) -> Result<usize, PickleError> {
        let n = match bytes {
            1 => self.u8()? as u64,
            4 => self.u32()? as u64,
            _ => self.u64()?,
        };
        usize::try_from(n).or_else(|_| err(format!("length {n} at byte {}", self.pos)))
    }
    fn line(&mut self) -> Result<String, PickleError> {
        let start = self.pos;
        let Some(n) = self.data[start..].iter().position(|b| *b == b'\n') else {
            return err(format!("no newline after the text at byte {start}"));
        };
        let s = String::from_utf8_lossy(&self.data[start..start + n]).into_owned();
        self.pos = start + n + 1;
        Ok(s)
    }
    fn push(&mut self, v: PickleValue) {
        self.stack.push(Item::leaf(v));
    }
    fn pop(&mut self) -> Result<Item, PickleError> {
        self.stack
            .pop()
            .ok_or_else(|| PickleError(format!("stack underflow at byte {}", self.pos)))
    }
    fn pop_mark(&mut self) -> Result<Vec<Item>, PickleError> {
        let m = self
            .marks
            .pop()
            .ok_or_else(|| PickleError(format!("no mark at byte {}", self.pos)))?;
        if m > self.stack.len() {
            return err(format!("mark beyond the stack at byte {}", self.pos));
        }
        Ok(self.stack.split_off(m))
    }
    fn top(&self) -> Result<&Item, PickleError> {
        self.stack
            .last()
            .ok_or_else(|| PickleError(format!("stack underflow at byte {}", self.pos)))
    }

    /// The top value, made unique to change it: a memoised one is copied (shallowly) first.
    fn top_mut(&mut self, items_depth: usize) -> Result<&mut PickleValue, PickleError> {
        let pos = self.pos;
        let Some(top) = self.stack.last_mut() else {
            return err(format!("stack underflow at byte {pos}"));
        };
        top.depth = top.depth.max(items_depth + 1);
        if top.depth > MAX_DEPTH {
            return err(format!(
                "values nested deeper than {MAX_DEPTH} levels (SB3 pickles nest at most 15)"
            ));
        }
        if Rc::strong_count(&top.v) > 1 {
            self.copied += match top.v.as_ref() {
                PickleValue::List(l) => l.len(),
                PickleValue::Dict(d) => d.len() * 2,
                PickleValue::Call(_, a) => a.len(),
                _ => 0,
            } + 1;
            if self.copied > MAX_COPIED {
                return err(format!(
                    "more than {MAX_COPIED} values copied by changes to memoised containers"
                ));
            }
        }
        Ok(Rc::make_mut(&mut top.v))
    }

    fn set_items(&mut self, items: Vec<Item>) -> Result<(), PickleError> {
        if !items.len().is_multiple_of(2) {
            return err(format!("odd number of dict items at byte {}", self.pos));
        }
        let depth = items.iter().map(|i| i.depth).max().unwrap_or(0);
        let PickleValue::Dict(d) = self.top_mut(depth)? else {
            return err("SETITEMS on a non-dict");
        };
        let mut it = items.into_iter();
        while let (Some(k), Some(v)) = (it.next(), it.next()) {
            d.push((k.v, v.v));
        }
        Ok(())
    }

    fn append(&mut self, items: Vec<Item>) -> Result<(), PickleError> {
        let depth = items.iter().map(|i| i.depth).max().unwrap_or(0);
        let values = items.into_iter().map(|i| i.v);
        match self.top_mut(depth)? {
            PickleValue::List(l) => l.extend(values),
            // deque / set-like objects built with APPENDS: keep the items as call args
            PickleValue::Call(_, args) => args.extend(values),
            _ => return err("APPENDS on a non-list"),
        }
        Ok(())
    }

    fn memo_put(&mut self, i: u32) -> Result<(), PickleError> {
        let v = self.top()?.clone();
        self.memo.insert(i, v);
        Ok(())
    }

    /// The pickle VM: one opcode at a time, each family of opcodes in its own method, until STOP.
    fn run(mut self) -> Result<Shared, PickleError> {
        loop {
            let op = self.u8()?;
            match op {
                0x80 => {
                    self.u8()?;
                } // PROTO
                0x95 => {
                    self.u64()?;
                } // FRAME
                b'.' => return Ok(self.pop()?.v), // STOP
                b'(' => self.marks.push(self.stack.len()),
                b'q' | b'r' | 0x94 | b'h' | b'j' => self.memo_op(op)?,
                b')'
                | b't'
                | 0x85..=0x87
                | b']'
                | b'l'
                | b'a'
                | b'e'
                | b'}'
                | b'd'
                | b's'
                | b'u'
                | 0x8f
                | 0x90
                | 0x91 => self.container_op(op)?,
                b'c' | 0x93 | b'R' | 0x81 | 0x92 | b'b' | b'Q' => self.object_op(op)?,
                0x8b | b'N' | 0x88 | 0x89 | b'J' | b'K' | b'M' | 0x8a | b'G' | 0x8c | b'X'
                | 0x8d | b'C' | b'B' | 0x8e => self.scalar_op(op)?,
                other => {
                    return err(format!(
                        "unsupported opcode 0x{other:02x} at byte {}",
                        self.pos - 1
                    ));
                }
            }
        }
    }

    /// The memo opcodes: PUT, BINPUT, LONG_BINPUT and MEMOIZE store the top of the stack;
    /// GET, BINGET and LONG_BINGET push a stored value again.
    fn memo_op(&mut self, op: u8) -> Result<(), PickleError> {
        match op {
            b'q' => {
                let i = self.u8()? as u32;
                self.memo_put(i)?;
            }
            b'r' => {
                let i = self.u32()?;
                self.memo_put(i)?;
            }
            0x94 => {
                let i = u32::try_from(self.memo.len()).or_else(|_| err("memo full"))?;
                self.memo_put(i)?;
            }
            b'h' | b'j' => {
                let i = if op == b'h' {
                    self.u8()? as u32
                } else {
                    self.u32()?
                };
                let v = self
                    .memo
                    .get(&i)
                    .cloned()
                    .ok_or_else(|| PickleError(format!("memo {i} missing")))?;
                self.stack.push(v);
            }
            _ => unreachable!("invariant: run dispatches only memo opcodes here"),
        }
        Ok(())
    }

    /// The container opcodes: tuples, lists, dicts and sets, built from the stack or from
    /// the items above the last mark.
    fn container_op(&mut self, op: u8) -> Result<(), PickleError> {
        match op {
            b')' => self.push(PickleValue::Tuple(Vec::new())),
            b't' => {
                let items = self.pop_mark()?;
                self.stack.push(container(items, PickleValue::Tuple)?);
            }
            0x85..=0x87 => {
                let n = (op - 0x84) as usize;
                if self.stack.len() < n {
                    return err("TUPLEn underflow");
                }
                let items = self.stack.split_off(self.stack.len() - n);
                self.stack.push(container(items, PickleValue::Tuple)?);
            }
            b']' => self.push(PickleValue::List(Vec::new())),
            b'l' => {
                let items = self.pop_mark()?;
                self.stack.push(container(items, PickleValue::List)?);
            }
            b'a' => {
                let v = self.pop()?;
                self.append(vec![v])?;
            }
            b'e' => {
                let items = self.pop_mark()?;
                self.append(items)?;
            }
            b'}' => self.push(PickleValue::Dict(Vec::new())),
            b'd' => {
                let items = self.pop_mark()?;
                self.push(PickleValue::Dict(Vec::new()));
                self.set_items(items)?;
            }
            b's' => {
                let v = self.pop()?;
                let k = self.pop()?;
                self.set_items(vec![k, v])?;
            }
            b'u' => {
                let items = self.pop_mark()?;
                self.set_items(items)?;
            }
            0x8f => self.push(PickleValue::List(Vec::new())), // EMPTY_SET as a list
            0x90 => {
                let items = self.pop_mark()?;
                self.append(items)?;
            } // ADDITEMS
            0x91 => {
                let items = self.pop_mark()?;
                self.stack.push(container(items, PickleValue::List)?);
            } // FROZENSET
            _ => unreachable!("invariant: run dispatches only container opcodes here"),
        }
        Ok(())
    }

    /// The object opcodes: globals, calls (REDUCE, NEWOBJ, NEWOBJ_EX), BUILD and persistent
    /// ids, kept as a tree and never executed.
    fn object_op(&mut self, op: u8) -> Result<(), PickleError> {
        match op {
            b'c' => {
                let m = self.line()?;
                let n = self.line()?;
                self.push(PickleValue::Global(m, n));
            }
            0x93 => {
                let n = self.pop()?;
                let m = self.pop()?;
                match (m.v.as_ref(), n.v.as_ref()) {
                    (PickleValue::Str(m), PickleValue::Str(n)) => {
                        let g = PickleValue::Global(m.clone(), n.clone());
                        self.push(g)
                    }
                    _ => return err("STACK_GLOBAL needs two strings"),
                }
            }
            // REDUCE, NEWOBJ, NEWOBJ_EX (whose keyword arguments are dropped)
            b'R' | 0x81 | 0x92 => {
                if op == 0x92 {
                    self.pop()?;
                }
                let args = self.pop()?;
                let f = self.pop()?;
                let depth = container_depth([&f, &args])?;
                let args = match args.v.as_ref() {
                    PickleValue::Tuple(a) => a.clone(),
                    _ => vec![args.v],
                };
                self.stack.push(Item {
                    v: Rc::new(PickleValue::Call(f.v, args)),
                    depth,
                });
            }
            b'b' => {
                let state = self.pop()?;
                let obj = self.pop()?;
                let depth = container_depth([&obj, &state])?;
                self.stack.push(Item {
                    v: Rc::new(PickleValue::Build(obj.v, state.v)),
                    depth,
                });
            }
            b'Q' => {
                let pid = self.pop()?;
                let depth = container_depth([&pid])?;
                self.stack.push(Item {
                    v: Rc::new(PickleValue::PersistentId(pid.v)),
                    depth,
                });
            }
            _ => unreachable!("invariant: run dispatches only object opcodes here"),
        }
        Ok(())
    }

    /// The scalar opcodes: None, booleans, integers, floats, strings and bytes.
    fn scalar_op(&mut self, op: u8) -> Result<(), PickleError> {
        match op {
            0x8b => {
                let n = self.length(4)?;
                let b = self.take(n)?.to_vec();
                self.push(PickleValue::BigInt(b));
            } // LONG4
            b'N' => self.push(PickleValue::None),
            0x88 => self.push(PickleValue::Bool(true)),
            0x89 => self.push(PickleValue::Bool(false)),
            b'J' => {
                let v = self.u32()? as i32;
                self.push(PickleValue::Int(v as i64));
            }
            b'K' => {
                let v = self.u8()?;
                self.push(PickleValue::Int(v as i64));
            }
            b'M' => {
                let v = self.u16()?;
                self.push(PickleValue::Int(v as i64));
            }
            0x8a => {
                let n = self.length(1)?;
                let b = self.take(n)?.to_vec();
                if n > 8 {
                    self.push(PickleValue::BigInt(b));
                    return Ok(());
                }
                let mut v: i64 = 0;
                for (i, byte) in b.iter().enumerate() {
                    v |= (*byte as i64) << (8 * i);
                }
                if n > 0 && n < 8 && b[n - 1] & 0x80 != 0 {
                    v -= 1i64 << (8 * n);
                }
                self.push(PickleValue::Int(v));
            }
            b'G' => {
                let v = f64::from_be_bytes(self.array()?);
                self.push(PickleValue::Float(v));
            }
            // SHORT_BINUNICODE, BINUNICODE, BINUNICODE8, SHORT_BINBYTES, BINBYTES, BINBYTES8
            0x8c | b'X' | 0x8d | b'C' | b'B' | 0x8e => {
                let n = match op {
                    0x8c | b'C' => self.length(1)?,
                    b'X' | b'B' => self.length(4)?,
                    _ => self.length(8)?,
                };
                let b = self.take(n)?;
                let v = if matches!(op, 0x8c | b'X' | 0x8d) {
                    PickleValue::Str(String::from_utf8_lossy(b).into_owned())
                } else {
                    PickleValue::Bytes(b.to_vec())
                };
                self.push(v);
            }
            _ => unreachable!("invariant: run dispatches only scalar opcodes here"),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_a_protocol_4_dict_with_globals_and_builds() {
        // pickle.dumps({'a': 1, 'b': [2.5, 'x']}, protocol=4)
        let data = b"\x80\x04\x95 \x00\x00\x00\x00\x00\x00\x00}\x94(\x8c\x01a\x94K\x01\x8c\x01b\x94]\x94(G@\x04\x00\x00\x00\x00\x00\x00\x8c\x01x\x94eu.";
        let v = parse_pickle(data).unwrap();
        assert_eq!(v.get("a"), Some(&PickleValue::Int(1)));
        assert_eq!(
            v.get("b"),
            Some(&PickleValue::List(vec![
                Rc::new(PickleValue::Float(2.5)),
                Rc::new(PickleValue::Str("x".into()))
            ]))
        );
    }

    #[test]
    fn truncated_data_is_an_error_not_a_panic() {
        assert!(parse_pickle(b"\x80\x04\x95\x1b\x00").is_err());
        assert!(parse_pickle(b"\xff").is_err());
    }
}
