//! A small, safe pickle reader: it builds a tree of what the pickle describes (globals, calls,
//! `BUILD` states) without executing anything, so SB3's VecNormalize pickle and serialized
//! policy classes can be read without Python.

use std::collections::HashMap;
use std::fmt;

/// A pickled value. Calls and object builds are kept as data, never run.
#[derive(Clone, Debug, PartialEq)]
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
    List(Vec<PickleValue>),
    /// A tuple.
    Tuple(Vec<PickleValue>),
    /// A dict, in insertion order.
    Dict(Vec<(PickleValue, PickleValue)>),
    /// A global `module.name`.
    Global(String, String),
    /// `callable(*args)` (REDUCE or NEWOBJ).
    Call(Box<PickleValue>, Vec<PickleValue>),
    /// `obj.__setstate__(state)` (BUILD).
    Build(Box<PickleValue>, Box<PickleValue>),
    /// A persistent id (torch storages).
    PersistentId(Box<PickleValue>),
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
                .find(|(k, _)| matches!(k, PickleValue::Str(s) if s == key))
                .map(|(_, v)| v),
            _ => None,
        }
    }

    /// The state of an object built with BUILD (`obj.__dict__` for plain classes).
    pub fn state(&self) -> Option<&PickleValue> {
        match self {
            PickleValue::Build(_, state) => Some(state),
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
        let [
            _,
            PickleValue::Tuple(shape),
            dtype,
            PickleValue::Bool(false),
            PickleValue::Bytes(raw),
        ] = items.as_slice()
        else {
            return None;
        };
        let shape: Vec<usize> = shape
            .iter()
            .map(|d| match d {
                PickleValue::Int(i) => usize::try_from(*i).ok(),
                _ => None,
            })
            .collect::<Option<_>>()?;
        // NOTE: a dtype met again through the memo is the snapshot taken before its BUILD, so
        // both `Build(Call(dtype, ('f8', …)), state)` and the bare `Call` occur.
        let call = match dtype {
            PickleValue::Build(call, _) => call.as_ref(),
            other => other,
        };
        let PickleValue::Call(_, args) = call else {
            return None;
        };
        let Some(PickleValue::Str(kind)) = args.first() else {
            return None;
        };
        let values: Vec<f64> = match kind.as_str() {
            "f8" => raw
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
                .collect(),
            "f4" => raw
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().unwrap_or([0; 4])) as f64)
                .collect(),
            _ => return None,
        };
        (values.len() == shape.iter().product::<usize>()).then_some((shape, values))
    }
}

/// Parses a pickle (protocols 0–5 binary opcodes used by SB3 and torch).
///
/// # Errors
/// Truncated data or an opcode this reader does not know.
pub fn parse_pickle(data: &[u8]) -> Result<PickleValue, PickleError> {
    Reader {
        data,
        pos: 0,
        stack: Vec::new(),
        marks: Vec::new(),
        memo: HashMap::new(),
    }
    .run()
}

struct Reader<'a> {
    data: &'a [u8],
    pos: usize,
    stack: Vec<PickleValue>,
    marks: Vec<usize>,
    memo: HashMap<u32, PickleValue>,
}

fn err<T>(msg: impl Into<String>) -> Result<T, PickleError> {
    Err(PickleError(msg.into()))
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], PickleError> {
        if self.pos + n > self.data.len() {
            return err(format!("truncated at byte {}", self.pos));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, PickleError> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, PickleError> {
        let b = self.take(2)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }
    fn u32(&mut self) -> Result<u32, PickleError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self) -> Result<u64, PickleError> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
    fn line(&mut self) -> Result<String, PickleError> {
        let start = self.pos;
        while self.pos < self.data.len() && self.data[self.pos] != b'\n' {
            self.pos += 1;
        }
        let s = String::from_utf8_lossy(&self.data[start..self.pos]).into_owned();
        self.pos += 1;
        Ok(s)
    }
    fn pop(&mut self) -> Result<PickleValue, PickleError> {
        self.stack
            .pop()
            .ok_or_else(|| PickleError("stack underflow".into()))
    }
    fn pop_mark(&mut self) -> Result<Vec<PickleValue>, PickleError> {
        let m = self
            .marks
            .pop()
            .ok_or_else(|| PickleError("no mark".into()))?;
        if m > self.stack.len() {
            return err("mark beyond stack");
        }
        Ok(self.stack.split_off(m))
    }
    fn top(&mut self) -> Result<&mut PickleValue, PickleError> {
        self.stack
            .last_mut()
            .ok_or_else(|| PickleError("stack underflow".into()))
    }
    fn string(&mut self, n: usize) -> Result<PickleValue, PickleError> {
        let b = self.take(n)?;
        Ok(PickleValue::Str(String::from_utf8_lossy(b).into_owned()))
    }
    fn bytes(&mut self, n: usize) -> Result<PickleValue, PickleError> {
        Ok(PickleValue::Bytes(self.take(n)?.to_vec()))
    }

    fn set_items(&mut self, items: Vec<PickleValue>) -> Result<(), PickleError> {
        let PickleValue::Dict(d) = self.top()? else {
            return err("SETITEMS on a non-dict");
        };
        let mut it = items.into_iter();
        while let (Some(k), Some(v)) = (it.next(), it.next()) {
            d.push((k, v));
        }
        Ok(())
    }

    fn append(&mut self, items: Vec<PickleValue>) -> Result<(), PickleError> {
        match self.top()? {
            PickleValue::List(l) => l.extend(items),
            // deque / set-like objects built with APPENDS: keep the items as call args
            PickleValue::Call(_, args) => args.extend(items),
            _ => return err("APPENDS on a non-list"),
        }
        Ok(())
    }

    fn run(mut self) -> Result<PickleValue, PickleError> {
        loop {
            let op = self.u8()?;
            match op {
                0x80 => {
                    self.u8()?;
                } // PROTO
                0x95 => {
                    self.u64()?;
                } // FRAME
                b'.' => return self.pop(), // STOP
                0x8b => {
                    let n = self.u32()? as usize;
                    let b = self.take(n)?.to_vec();
                    self.stack.push(PickleValue::BigInt(b));
                } // LONG4
                b'(' => self.marks.push(self.stack.len()),
                b'c' => {
                    let m = self.line()?;
                    let n = self.line()?;
                    self.stack.push(PickleValue::Global(m, n));
                }
                0x93 => {
                    let n = self.pop()?;
                    let m = self.pop()?;
                    match (m, n) {
                        (PickleValue::Str(m), PickleValue::Str(n)) => {
                            self.stack.push(PickleValue::Global(m, n))
                        }
                        _ => return err("STACK_GLOBAL needs two strings"),
                    }
                }
                b'q' => {
                    let i = self.u8()? as u32;
                    let v = self.top()?.clone();
                    self.memo.insert(i, v);
                }
                b'r' => {
                    let i = self.u32()?;
                    let v = self.top()?.clone();
                    self.memo.insert(i, v);
                }
                0x94 => {
                    let i = self.memo.len() as u32;
                    let v = self.top()?.clone();
                    self.memo.insert(i, v);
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
                b')' => self.stack.push(PickleValue::Tuple(Vec::new())),
                b't' => {
                    let items = self.pop_mark()?;
                    self.stack.push(PickleValue::Tuple(items));
                }
                0x85..=0x87 => {
                    let n = (op - 0x84) as usize;
                    if self.stack.len() < n {
                        return err("TUPLEn underflow");
                    }
                    let items = self.stack.split_off(self.stack.len() - n);
                    self.stack.push(PickleValue::Tuple(items));
                }
                b']' => self.stack.push(PickleValue::List(Vec::new())),
                b'l' => {
                    let items = self.pop_mark()?;
                    self.stack.push(PickleValue::List(items));
                }
                b'a' => {
                    let v = self.pop()?;
                    self.append(vec![v])?;
                }
                b'e' => {
                    let items = self.pop_mark()?;
                    self.append(items)?;
                }
                b'}' => self.stack.push(PickleValue::Dict(Vec::new())),
                b'd' => {
                    let items = self.pop_mark()?;
                    self.stack.push(PickleValue::Dict(Vec::new()));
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
                0x8f => self.stack.push(PickleValue::List(Vec::new())), // EMPTY_SET as a list
                0x90 => {
                    let items = self.pop_mark()?;
                    self.append(items)?;
                } // ADDITEMS
                0x91 => {
                    let items = self.pop_mark()?;
                    self.stack.push(PickleValue::List(items));
                } // FROZENSET
                // REDUCE, NEWOBJ, NEWOBJ_EX (whose keyword arguments are dropped)
                b'R' | 0x81 | 0x92 => {
                    if op == 0x92 {
                        self.pop()?;
                    }
                    let args = self.pop()?;
                    let f = self.pop()?;
                    let args = match args {
                        PickleValue::Tuple(a) => a,
                        other => vec![other],
                    };
                    self.stack.push(PickleValue::Call(Box::new(f), args));
                }
                b'b' => {
                    let state = self.pop()?;
                    let obj = self.pop()?;
                    self.stack
                        .push(PickleValue::Build(Box::new(obj), Box::new(state)));
                }
                b'Q' => {
                    let pid = self.pop()?;
                    self.stack.push(PickleValue::PersistentId(Box::new(pid)));
                }
                b'N' => self.stack.push(PickleValue::None),
                0x88 => self.stack.push(PickleValue::Bool(true)),
                0x89 => self.stack.push(PickleValue::Bool(false)),
                b'J' => {
                    let v = self.u32()? as i32;
                    self.stack.push(PickleValue::Int(v as i64));
                }
                b'K' => {
                    let v = self.u8()?;
                    self.stack.push(PickleValue::Int(v as i64));
                }
                b'M' => {
                    let v = self.u16()?;
                    self.stack.push(PickleValue::Int(v as i64));
                }
                0x8a => {
                    let n = self.u8()? as usize;
                    let b = self.take(n)?.to_vec();
                    if n > 8 {
                        self.stack.push(PickleValue::BigInt(b));
                        continue;
                    }
                    let mut v: i64 = 0;
                    for (i, byte) in b.iter().enumerate() {
                        v |= (*byte as i64) << (8 * i);
                    }
                    if n > 0 && n < 8 && b[n - 1] & 0x80 != 0 {
                        v -= 1i64 << (8 * n);
                    }
                    self.stack.push(PickleValue::Int(v));
                }
                b'G' => {
                    let b = self.take(8)?;
                    let mut a = [0u8; 8];
                    a.copy_from_slice(b);
                    self.stack.push(PickleValue::Float(f64::from_be_bytes(a)));
                }
                // SHORT_BINUNICODE, BINUNICODE, BINUNICODE8, SHORT_BINBYTES, BINBYTES, BINBYTES8
                0x8c | b'X' | 0x8d | b'C' | b'B' | 0x8e => {
                    let n = match op {
                        0x8c | b'C' => self.u8()? as usize,
                        b'X' | b'B' => self.u32()? as usize,
                        _ => self.u64()? as usize,
                    };
                    let v = if matches!(op, 0x8c | b'X' | 0x8d) {
                        self.string(n)?
                    } else {
                        self.bytes(n)?
                    };
                    self.stack.push(v);
                }
                other => {
                    return err(format!(
                        "unsupported opcode 0x{other:02x} at byte {}",
                        self.pos - 1
                    ));
                }
            }
        }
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
                PickleValue::Float(2.5),
                PickleValue::Str("x".into())
            ]))
        );
    }

    #[test]
    fn truncated_data_is_an_error_not_a_panic() {
        assert!(parse_pickle(b"\x80\x04\x95\x1b\x00").is_err());
        assert!(parse_pickle(b"\xff").is_err());
    }
}
